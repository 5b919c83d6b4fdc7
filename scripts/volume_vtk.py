# VTK's label volume -> smoothed surfaces pipeline, timed in process, for scripts/bench volume:
# vtkNIFTIImageReader -> vtkDiscreteFlyingEdges3D (every label) -> vtkWindowedSincPolyDataFilter.
# usage: volume_vtk.py FILE.nii.gz [ITERATIONS=15]
import sys, time
import vtk
path = sys.argv[1]
iterations = int(sys.argv[2]) if len(sys.argv) > 2 else 15
t0 = time.perf_counter()
reader = vtk.vtkNIFTIImageReader(); reader.SetFileName(path); reader.Update()
t1 = time.perf_counter()
lo, hi = reader.GetOutput().GetScalarRange()
fe = vtk.vtkDiscreteFlyingEdges3D(); fe.SetInputConnection(reader.GetOutputPort())
fe.GenerateValues(int(hi), 1, int(hi)); fe.Update()
t2 = time.perf_counter()
sm = vtk.vtkWindowedSincPolyDataFilter(); sm.SetInputConnection(fe.GetOutputPort())
sm.SetNumberOfIterations(iterations); sm.SetPassBand(0.1); sm.BoundarySmoothingOff(); sm.FeatureEdgeSmoothingOff()
sm.NonManifoldSmoothingOn(); sm.NormalizeCoordinatesOn(); sm.Update()
t3 = time.perf_counter()
print(f"read {t1 - t0:.3f} s, flying edges {t2 - t1:.3f} s, smoothing {t3 - t2:.3f} s, total {t3 - t0:.3f} s, "
      f"{sm.GetOutput().GetNumberOfPolys()} triangles")

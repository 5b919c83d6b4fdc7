# `vena compare` beside VTK's vtkDistancePolyDataFilter (PyPI `vtk`), for scripts/bench compare:
# makes a displaced copy of MODEL (every vertex moved along its normal by a smooth bump pattern of
# up to 2 % of the model's size, and the whole shifted by 0.5 %), measures both directions with
# each tool (signed), times each (median of RUNS; both read and write the same .vtp files), and
# checks that the distances agree at every vertex.
# usage: compare_vtk.py VENA MODEL.vtp [RUNS=3] [WORKDIR]
import json, math, os, statistics, subprocess, sys, tempfile, time
import numpy as np
import vtk
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy

vena, model = sys.argv[1], sys.argv[2]
runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
work = sys.argv[4] if len(sys.argv) > 4 else tempfile.mkdtemp()


def read(path):
    r = vtk.vtkXMLPolyDataReader(); r.SetFileName(path); r.Update()
    return r.GetOutput()


def write(poly, path):
    w = vtk.vtkXMLPolyDataWriter(); w.SetFileName(path); w.SetInputData(poly); w.Write()


# Vena's own copy of the model (as it loads it: triangles, outward), so both tools see one mesh.
a_path, b_path = os.path.join(work, "a.vtp"), os.path.join(work, "b.vtp")
subprocess.run([vena, "convert", model, a_path], check=True, capture_output=True)
a = read(a_path)
normals = vtk.vtkPolyDataNormals(); normals.SetInputData(a); normals.SplittingOff(); normals.Update()
p = vtk_to_numpy(a.GetPoints().GetData()).astype(np.float64)
n = vtk_to_numpy(normals.GetOutput().GetPointData().GetNormals()).astype(np.float64)
size = float(np.linalg.norm(p.max(0) - p.min(0)))
wave = 2 * math.pi / (0.2 * size)
bump = 0.02 * size * np.sin(p[:, 0] * wave) * np.cos(p[:, 1] * wave) * np.sin(p[:, 2] * wave + 0.7)
moved = p + n * bump[:, None] + 0.005 * size * np.array([1.0, -0.5, 0.3])
b = vtk.vtkPolyData(); b.DeepCopy(a)
b.GetPoints().SetData(numpy_to_vtk(moved.astype(np.float32), deep=True))
b.GetPointData().RemoveArray("Normals")
write(b, b_path)
print(f"{model}: {a.GetNumberOfPoints()} vertices, {a.GetNumberOfPolys()} triangles, size {size:.4g}; "
      f"copy displaced by up to {0.02 * size:.4g} and shifted by {0.005 * size * 1.18:.4g}")

out_a, out_b = os.path.join(work, "a_vena.vtp"), os.path.join(work, "b_vena.vtp")
vena_times = []
for _ in range(runs):
    t0 = time.perf_counter()
    r = subprocess.run([vena, "compare", a_path, b_path, "--signed", "--json", "-o", out_a, "--output-b", out_b],
                       check=True, capture_output=True, text=True)
    vena_times.append(time.perf_counter() - t0)
said = json.loads(r.stdout)

vtk_times = []
for _ in range(runs):
    t0 = time.perf_counter()
    fa, fb = read(a_path), read(b_path)
    f = vtk.vtkDistancePolyDataFilter()
    f.SetInputData(0, fa); f.SetInputData(1, fb)
    f.SignedDistanceOn(); f.ComputeSecondDistanceOn(); f.Update()
    write(f.GetOutput(0), os.path.join(work, "a_vtk.vtp")); write(f.GetOutput(1), os.path.join(work, "b_vtk.vtp"))
    vtk_times.append(time.perf_counter() - t0)


def distance(poly, name="Distance"):
    return vtk_to_numpy(poly.GetPointData().GetArray(name)).astype(np.float64)


worst = 0.0
for side, mine, theirs in (("A→B", out_a, f.GetOutput(0)), ("B→A", out_b, f.GetOutput(1))):
    d_vena, d_vtk = distance(read(mine)), distance(theirs)
    off = np.abs(np.abs(d_vena) - np.abs(d_vtk)) / size
    # The sign is compared where the point is clearly off the surface (1e-4 of the size).
    clear = np.abs(d_vtk) > 1e-4 * size
    flips = int(np.sum(np.sign(d_vena[clear]) != np.sign(d_vtk[clear])))
    worst = max(worst, float(off.max()))
    print(f"{side}: |distance| differs by at most {off.max():.2e} of the size (median {np.median(off):.1e}); "
          f"sign differs at {flips} of {int(clear.sum())} vertices off the surface; "
          f"mean |d| Vena {np.mean(np.abs(d_vena)):.5g}, VTK {np.mean(np.abs(d_vtk)):.5g}")
print(f"Vena's Hausdorff {said['hausdorff']:.5g}, VTK's {max(np.abs(distance(f.GetOutput(0))).max(), np.abs(distance(f.GetOutput(1))).max()):.5g}")
v, k = statistics.median(vena_times), statistics.median(vtk_times)
print(f"time (read both, both directions, write both), median of {runs}: vena compare {v:.3f} s, "
      f"vtkDistancePolyDataFilter {k:.3f} s, ratio {v / k:.3f}")
print(f"AGREEMENT {'ok' if worst <= 1e-4 else 'FAILED'}: worst {worst:.2e} of the size (target 1e-4)")

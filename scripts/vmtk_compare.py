#!/usr/bin/env python3
"""Side by side with VMTK: `vena centerline` and vmtkcenterlines on the same surface and ends.

Usage: vmtk_compare.py VENA SURFACE [SURFACE...]   (Python >= 3.12 with `pip install vmtk`)

Both get the same ends: Vena finds them (the barycentres of the open boundary loops) and VMTK is
given them as its `pointlist` seeds, the source first. Prints, per surface, both wall times and the
agreement away from the ends and bifurcations (points farther than twice the local radius from
them): the mean distance from each Vena centreline point to VMTK's centrelines relative to the
local radius, and the median relative difference of the inscribed-sphere radius. VMTK's output is
read through VTK, and so is Vena's .vtp, which checks that VTK reads what Vena writes.
"""
import json
import subprocess
import sys
import tempfile
import time

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy
from vmtk import vmtkscripts


def read_surface(path):
    ext = path.rsplit(".", 1)[-1].lower()
    reader = {"vtp": vtk.vtkXMLPolyDataReader, "stl": vtk.vtkSTLReader, "ply": vtk.vtkPLYReader,
              "obj": vtk.vtkOBJReader, "vtk": vtk.vtkPolyDataReader}[ext]()
    reader.SetFileName(path)
    reader.Update()
    tri = vtk.vtkTriangleFilter()
    tri.SetInputData(reader.GetOutput())
    tri.Update()
    return tri.GetOutput()


def polylines(poly, radius_name):
    pts = vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64)
    radius = vtk_to_numpy(poly.GetPointData().GetArray(radius_name)).astype(np.float64)
    lines = []
    cells = poly.GetLines()
    cells.InitTraversal()
    ids = vtk.vtkIdList()
    while cells.GetNextCell(ids):
        lines.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    return pts, radius, lines


def nearest_on(lines, pts, radius, p):
    """Distance from p to the polylines and the radius interpolated at the nearest point."""
    best = (np.inf, np.nan)
    for line in lines:
        a, b = pts[line[:-1]], pts[line[1:]]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30), 0, 1)
        q = a + ab * t[:, None]
        d = np.linalg.norm(q - p, axis=1)
        k = int(np.argmin(d))
        if d[k] < best[0]:
            ra, rb = radius[line[k]], radius[line[k + 1]]
            best = (d[k], ra + (rb - ra) * t[k])
    return best


def compare(vena, surface_path):
    with tempfile.TemporaryDirectory() as tmp:
        ours_path = f"{tmp}/ours.vtp"
        start = time.perf_counter()
        out = subprocess.run([vena, "centerline", surface_path, "-o", ours_path, "--json"],
                             check=True, capture_output=True, text=True)
        vena_s = time.perf_counter() - start
        summary = json.loads(out.stdout)
        ends = [e["position"] for e in summary["ends"]]
        source = summary["source"]
        targets = [p for i, p in enumerate(ends) if i != source]

        surface = read_surface(surface_path)
        start = time.perf_counter()
        c = vmtkscripts.vmtkCenterlines()
        c.Surface = surface
        c.SeedSelectorName = "pointlist"
        c.SourcePoints = list(ends[source])
        c.TargetPoints = [x for p in targets for x in p]
        c.Execute()
        vmtk_s = time.perf_counter() - start

        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(ours_path)
        reader.Update()
        ours = reader.GetOutput()
        ours_pts, ours_r, ours_lines = polylines(ours, "MaximumInscribedSphereRadius")
        ref_pts, ref_r, ref_lines = polylines(c.Centerlines, "MaximumInscribedSphereRadius")

        avoid = [(np.array(e["position"]), e["radius"]) for e in summary["ends"]]
        avoid += [(np.array(b["position"]), b["radius"]) for b in summary["bifurcations"]]
        rel_dist, rel_radius = [], []
        for p, r in zip(ours_pts, ours_r):
            if any(np.linalg.norm(p - q) < 2 * rq for q, rq in avoid):
                continue
            d, rv = nearest_on(ref_lines, ref_pts, ref_r, p)
            rel_dist.append(d / r)
            rel_radius.append(abs(r - rv) / rv)
        n_tri = surface.GetNumberOfCells()
        print(f"\n{surface_path}: {n_tri} triangles, {len(ends)} ends")
        print(f"  vena centerline {vena_s:8.3f} s   vmtkcenterlines {vmtk_s:8.3f} s   ratio {vena_s / vmtk_s:.4f}")
        if rel_dist:
            print(f"  agreement over {len(rel_dist)} points: mean distance {100 * np.mean(rel_dist):.1f} % of the radius "
                  f"(max {100 * np.max(rel_dist):.1f} %), median radius difference {100 * np.median(rel_radius):.1f} %")
        sys.stdout.flush()


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    for path in sys.argv[2:]:
        compare(sys.argv[1], path)

#!/usr/bin/env python3
"""`vena sections` beside VMTK's vmtkcenterlinesections on the same centrelines.

Usage: vmtk_sections.py VENA SURFACE [SURFACE...]   (Python >= 3.12 with `pip install vmtk`)

Vena writes its centrelines (`vena centerline -o`), VMTK cuts the surface across those same lines
at every point (vmtkcenterlinesections), and each of Vena's sections (`vena sections --json`) that
lies within its statistics' part is matched to the centreline point nearest its centre (within
a tenth of the local radius). Prints the median and 90th percentile of the relative difference of
the areas where both found a closed section, and both wall times.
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


def read(path):
    ext = path.rsplit(".", 1)[-1].lower()
    reader = {"vtp": vtk.vtkXMLPolyDataReader, "stl": vtk.vtkSTLReader, "ply": vtk.vtkPLYReader,
              "obj": vtk.vtkOBJReader, "vtk": vtk.vtkPolyDataReader}[ext]()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


vena = sys.argv[1]
for surface_path in sys.argv[2:]:
    work = tempfile.mkdtemp()
    lines_path = f"{work}/centrelines.vtp"
    subprocess.run([vena, "centerline", surface_path, "-o", lines_path], check=True, capture_output=True)
    t0 = time.perf_counter()
    said = json.loads(subprocess.run([vena, "sections", surface_path, "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    vena_s = time.perf_counter() - t0

    surface, lines = read(surface_path), read(lines_path)
    tri = vtk.vtkTriangleFilter(); tri.SetInputData(surface); tri.Update()
    t0 = time.perf_counter()
    cut = vmtkscripts.vmtkCenterlineSections()
    cut.Surface = tri.GetOutput()
    cut.Centerlines = lines
    cut.Execute()
    vmtk_s = time.perf_counter() - t0
    out = cut.Centerlines
    points = vtk_to_numpy(out.GetPoints().GetData())
    area = vtk_to_numpy(out.GetPointData().GetArray("CenterlineSectionArea"))
    closed = vtk_to_numpy(out.GetPointData().GetArray("CenterlineSectionClosed"))
    radius = vtk_to_numpy(out.GetPointData().GetArray("MaximumInscribedSphereRadius"))

    rel = []
    for b in said["branches"]:
        over = b["over"]
        if over is None:
            continue
        for s in b["sections"]:
            if not (over["from"] <= s["at"] <= over["to"]):
                continue
            c = np.array(s["centre"])
            k = int(np.argmin(np.linalg.norm(points - c, axis=1)))
            if np.linalg.norm(points[k] - c) > 0.1 * radius[k] or not closed[k] or area[k] <= 0:
                continue
            rel.append(abs(s["area"] - area[k]) / area[k])
    rel = np.array(rel)
    if len(rel) == 0:
        print(f"{surface_path}: no section matched")
        continue
    print(f"{surface_path}: {len(rel)} sections matched; area differs from vmtkcenterlinesections' by "
          f"median {100 * np.median(rel):.2f} %, 90th percentile {100 * np.percentile(rel, 90):.2f} % "
          f"(target: median within 5 %); vena sections {vena_s:.2f} s (with its centrelines), "
          f"vmtkcenterlinesections {vmtk_s:.2f} s (given them)")

"""Builds the large benchmark meshes from the Stanford bunny of the npm package `bunny` (1.0.1).

usage: python3 scripts/make_bunny.py OUT_DIR   (needs: npm, and pip packages numpy trimesh)

Writes bunny4.obj (940,544 triangles) and bunny5.obj (3,762,176 triangles): Loop-subdivided 4 and 5
times with trimesh, with area-weighted vertex normals as `vn` and faces as `f v//vn`.
"""
import json, os, re, subprocess, sys, tarfile, tempfile

import numpy as np
import trimesh


def bunny():
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(["npm", "pack", "bunny@1.0.1", "--silent"], cwd=d, check=True, stdout=subprocess.DEVNULL)
        with tarfile.open(os.path.join(d, "bunny-1.0.1.tgz")) as t:
            src = t.extractfile("package/index.js").read().decode()
    positions = json.loads(re.search(r"exports.positions\s*=\s*(\[.*?\]\])", src, re.S).group(1))
    cells = json.loads(re.search(r"exports.cells\s*=\s*(\[.*?\]\])", src, re.S).group(1))
    return np.array(positions, dtype=np.float64), np.array(cells, dtype=np.int64)


def write_obj(path, v, f):
    # Area-weighted vertex normals (SPEC §2.1), written once per vertex.
    tri = v[f]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    vn = np.zeros_like(v)
    for k in range(3):
        np.add.at(vn, f[:, k], fn)
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-30)
    with open(path, "w") as out:
        out.write(f"# Stanford bunny (npm bunny@1.0.1), Loop-subdivided; {len(v)} vertices, {len(f)} triangles\n")
        np.savetxt(out, v, fmt="v %.6f %.6f %.6f")
        np.savetxt(out, vn, fmt="vn %.6f %.6f %.6f")
        g = f + 1
        np.savetxt(out, np.stack([g[:, 0], g[:, 0], g[:, 1], g[:, 1], g[:, 2], g[:, 2]], 1), fmt="f %d//%d %d//%d %d//%d")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "bench-data"
    os.makedirs(out, exist_ok=True)
    v, f = bunny()
    for level in range(1, 6):
        v, f = trimesh.remesh.subdivide_loop(v, f, iterations=1)
        if level >= 4:
            path = os.path.join(out, f"bunny{level}.obj")
            write_obj(path, v, f)
            print(f"{path}: {len(v)} vertices, {len(f)} triangles, {os.path.getsize(path) / 1e6:.0f} MB")


main()

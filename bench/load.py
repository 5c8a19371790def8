"""Mesh file loading: glint against trimesh, same files, same run.

    python bench/load.py                 # ~10 MB and ~100 MB binary PLY and STL
    python bench/load.py --sizes 10      # only the ~10 MB files
    python bench/load.py --rounds 5

The files are made from the Stanford bunny (crates/glint/tests/data/real,
69451 triangles) by placing copies of it side by side, each copy shifted so
that no vertex repeats, until the file reaches the size asked for; they are
written by plyfile (binary little-endian PLY: float x y z, faces as
`list uchar int`) and numpy-stl (binary STL), into bench/out/load/.

Timing: `glint.Mesh.load(path)` (the mesh complete: normals generated for
the PLY, which has none; flat facet normals for the STL) against
`trimesh.load(path)` with its defaults (which merges the STL's duplicate
vertices, as glint does not unless asked to smooth). Each is run `--rounds`
times, alternating, in this process after one untimed warm-up load each (so
both read from the page cache); the best time is reported. Peak memory: each
loader once more in a fresh Python process, its peak resident set size
(`VmHWM`, Linux) less that of the same process before the load; the bound
compared is twice the file size plus the mesh glint returns (its arrays'
bytes). glint must be built optimized (`maturin develop --release`).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BUNNY = ROOT / "crates/glint/tests/data/real/bun_zipper.ply"
OUT = ROOT / "bench/out/load"


def bunny():
    import plyfile

    data = plyfile.PlyData.read(str(BUNNY))
    v = data["vertex"]
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float32)
    faces = np.stack(data["face"]["vertex_indices"]).astype(np.int32)
    return xyz, faces


def replicate(xyz, faces, copies):
    """`copies` bunnies on a grid, none touching another."""
    step = (xyz.max(axis=0) - xyz.min(axis=0)) * 1.1
    side = int(np.ceil(np.sqrt(copies)))
    all_xyz, all_faces = [], []
    for k in range(copies):
        shift = np.array([k % side, k // side, 0], dtype=np.float32) * step
        all_xyz.append(xyz + shift)
        all_faces.append(faces + k * len(xyz))
    return np.concatenate(all_xyz), np.concatenate(all_faces)


def write_ply(path, xyz, faces):
    import plyfile

    vertex = np.empty(len(xyz), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4")])
    vertex["x"], vertex["y"], vertex["z"] = xyz.T
    face = np.empty(len(faces), dtype=[("vertex_indices", "<i4", (3,))])
    face["vertex_indices"] = faces
    elements = [plyfile.PlyElement.describe(vertex, "vertex"),
                plyfile.PlyElement.describe(face, "face", len_types={"vertex_indices": "u1"})]
    plyfile.PlyData(elements, text=False, byte_order="<").write(str(path))


def write_stl(path, xyz, faces):
    from stl import mesh as stl_mesh

    m = stl_mesh.Mesh(np.zeros(len(faces), dtype=stl_mesh.Mesh.dtype))
    m.vectors[:] = xyz[faces]
    m.update_normals()
    m.save(str(path))


def make_files(sizes_mb):
    OUT.mkdir(parents=True, exist_ok=True)
    xyz, faces = bunny()
    ply_bytes = 12 * len(xyz) + 13 * len(faces)
    stl_bytes = 50 * len(faces)
    files = []
    for mb in sizes_mb:
        for kind, per_copy, writer in (("ply", ply_bytes, write_ply), ("stl", stl_bytes, write_stl)):
            copies = max(1, round(mb * 1e6 / per_copy))
            path = OUT / f"bunny_x{copies}.{kind}"
            if not path.exists():
                writer(path, *replicate(xyz, faces, copies))
            files.append(path)
    return files


def glint_load(path):
    import glint

    return glint.Mesh.load(path)


def trimesh_load(path):
    import trimesh

    return trimesh.load(path)


def mesh_bytes(path):
    import glint

    m = glint.Mesh.load(path)
    return m.vertex_count * 2 * 12 + m.triangle_count * 12, m.vertex_count, m.triangle_count


PEAK = """
import sys
which, path = sys.argv[1], sys.argv[2]
if which == "glint":
    import glint
    load = glint.Mesh.load
else:
    import trimesh
    load = trimesh.load
import numpy


def hwm():
    # The peak resident set of this process image (VmHWM, fresh at exec;
    # ru_maxrss is not: it starts from the parent's peak at the fork).
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024


before = hwm()
mesh = load(path)
print(hwm() - before)
"""


def peak(which, path):
    out = subprocess.run([sys.executable, "-c", PEAK, which, str(path)], check=True, capture_output=True, text=True)
    return int(out.stdout.strip())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=float, nargs="+", default=[10, 100], help="file sizes in MB")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()
    files = make_files(args.sizes)
    rows = []
    for path in files:
        glint_load(path)
        trimesh_load(path)
        times = {"glint": [], "trimesh": []}
        for _ in range(args.rounds):
            for name, load in (("glint", glint_load), ("trimesh", trimesh_load)):
                start = time.perf_counter()
                load(path)
                times[name].append(time.perf_counter() - start)
        size = os.path.getsize(path)
        mesh, vertices, triangles = mesh_bytes(path)
        row = {
            "file": path.name,
            "bytes": size,
            "vertices": vertices,
            "triangles": triangles,
            "glint_s": min(times["glint"]),
            "trimesh_s": min(times["trimesh"]),
            "glint_peak": peak("glint", path),
            "trimesh_peak": peak("trimesh", path),
            "bound_peak": 2 * size + mesh,
        }
        row["ratio"] = row["glint_s"] / row["trimesh_s"]
        rows.append(row)
        print(f"{row['file']:>18}  {size / 1e6:6.1f} MB  {triangles:>9} tri  glint {row['glint_s'] * 1e3:8.1f} ms  "
              f"trimesh {row['trimesh_s'] * 1e3:8.1f} ms  ratio {row['ratio']:.2f}  "
              f"peak glint {row['glint_peak'] / 1e6:6.1f} MB (bound {row['bound_peak'] / 1e6:6.1f} MB)  "
              f"trimesh {row['trimesh_peak'] / 1e6:6.1f} MB", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()

"""The conformance meshes: generated in NumPy, written as OBJ with explicit normals.

glint and Mesa must be given the same triangles, so the suite writes every mesh
it uses to an OBJ file (positions and `vn` normals printed with 9 significant
digits, which round-trips float32 exactly) and both renderers read that file:
glint through its own OBJ loader, Mesa through `read_obj` here.

Conventions (glint's): right-handed, y up, triangles counter-clockwise seen from
the front, outward unit normals. Shapes are centred at the origin.

Faceted meshes: OpenGL's GL_FLAT lights the triangle's last (provoking) vertex,
glint's flat mode the face normal. `unshared` gives every triangle its own three
vertices carrying the face normal, so that the two agree (under directional
lights and the infinite viewer, where the position does not matter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class Mesh:
    """An indexed triangle mesh: float32 positions and unit normals (N x 3),
    uint32 triangles (M x 3)."""

    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    has_mtl: bool = False

    def __post_init__(self) -> None:
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32)
        self.triangles = np.ascontiguousarray(self.triangles, dtype=np.uint32)
        if self.positions.shape != self.normals.shape or self.positions.ndim != 2 or self.positions.shape[1] != 3:
            raise ValueError(
                f"mesh: positions {self.positions.shape} and normals {self.normals.shape} must both be N x 3"
            )
        if self.triangles.ndim != 2 or self.triangles.shape[1] != 3:
            raise ValueError(f"mesh: triangles must be M x 3, got {self.triangles.shape}")
        if self.triangles.size and int(self.triangles.max()) >= len(self.positions):
            raise ValueError("mesh: a triangle index is out of range")

    @property
    def triangle_count(self) -> int:
        return len(self.triangles)


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _grid_triangles(rows: int, cols: int, wrap_cols: bool) -> np.ndarray:
    """Two triangles per cell of a (rows+1) x cols (or cols+1) vertex grid,
    vertex (i, j) at index i * stride + j, counter-clockwise when i grows
    downwards on the surface and j to the right."""
    stride = cols if wrap_cols else cols + 1
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = i * stride + j
    b = (i + 1) * stride + j
    jn = (j + 1) % cols if wrap_cols else j + 1
    c = (i + 1) * stride + jn
    d = i * stride + jn
    tris = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2)
    return tris.reshape(-1, 3)


def uv_sphere(radius: float = 1.0, segments: int = 64, rings: int = 32) -> Mesh:
    """A UV sphere: `segments` around the y axis, `rings` bands from the north
    pole (+y) to the south pole; analytic normals (position / radius).

    The poles are split into one vertex per segment so that no triangle is
    degenerate: 2 * segments * (rings - 1) triangles.
    """
    if segments < 3 or rings < 2:
        raise ValueError("uv_sphere: segments >= 3 and rings >= 2")
    theta = np.linspace(0.0, math.pi, rings + 1)  # polar angle from +y
    phi = np.arange(segments + 1) * (2.0 * math.pi / segments)  # duplicated seam column
    phi[-1] = 0.0
    t, p = np.meshgrid(theta, phi, indexing="ij")
    # phi increases counter-clockwise seen from +y (x towards -z).
    n = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], axis=-1)
    n[0, :] = (0.0, 1.0, 0.0)
    n[-1, :] = (0.0, -1.0, 0.0)
    normals = n.reshape(-1, 3)
    tris = _grid_triangles(rings, segments, wrap_cols=False)
    # Drop the degenerate halves of the polar cells: in the top band (a, c, d)
    # has a and d at the pole; in the bottom band (a, b, c) has b and c there.
    top = np.arange(2 * segments).reshape(segments, 2)
    keep = np.ones(len(tris), dtype=bool)
    keep[top[:, 1]] = False
    bottom = (rings - 1) * 2 * segments + np.arange(2 * segments).reshape(segments, 2)
    keep[bottom[:, 0]] = False
    # Seen from outside, theta grows down the surface and phi to the right,
    # so the grid's winding is already counter-clockwise.
    return Mesh(radius * normals, normals, tris[keep])


def torus(
    major_radius: float = 1.0, minor_radius: float = 0.25, major_segments: int = 64, minor_segments: int = 32
) -> Mesh:
    """A torus around the y axis, its ring in the XZ plane; analytic normals.
    2 * major_segments * minor_segments triangles, shared vertices."""
    if not 0.0 < minor_radius < major_radius or major_segments < 3 or minor_segments < 3:
        raise ValueError("torus: 0 < minor < major, segments >= 3")
    u = np.arange(major_segments) * (2.0 * math.pi / major_segments)
    v = np.arange(minor_segments) * (2.0 * math.pi / minor_segments)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = np.stack([np.cos(uu), np.zeros_like(uu), -np.sin(uu)], axis=-1)
    normal = np.cos(vv)[..., None] * ring + np.sin(vv)[..., None] * np.array([0.0, 1.0, 0.0])
    pos = major_radius * ring + minor_radius * normal
    tris = _grid_triangles(major_segments, minor_segments, wrap_cols=True)
    # Wrap the major direction too. Seen from outside, u grows down and v to
    # the right, so the winding is counter-clockwise.
    tris = tris % (major_segments * minor_segments)
    return Mesh(pos.reshape(-1, 3), normal.reshape(-1, 3), tris)


def plane(size: float = 2.0, subdivisions: int = 1) -> Mesh:
    """A square of side `size` in the XZ plane (y = 0), normal +y,
    `subdivisions` cells per side, 2 * subdivisions^2 triangles."""
    if subdivisions < 1:
        raise ValueError("plane: subdivisions >= 1")
    s = np.linspace(-0.5 * size, 0.5 * size, subdivisions + 1)
    z, x = np.meshgrid(s, s, indexing="ij")  # row i: z from -size/2 (far) to +size/2 (near)
    pos = np.stack([x, np.zeros_like(x), z], axis=-1).reshape(-1, 3)
    normals = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    # Seen from +y with -z up the page, rows grow downwards and columns to the
    # right: the grid's (a, b, c) winding is counter-clockwise.
    return Mesh(pos, normals, _grid_triangles(subdivisions, subdivisions, wrap_cols=False))


def face_normals(mesh: Mesh) -> np.ndarray:
    """Unit geometric normals of the triangles (counter-clockwise winding), float64."""
    p = mesh.positions.astype(np.float64)[mesh.triangles]
    return _normalize(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))


def unshared(mesh: Mesh) -> Mesh:
    """The same triangles, each with its own three vertices carrying its face
    normal (for flat shading)."""
    fn = face_normals(mesh)
    positions = mesh.positions[mesh.triangles].reshape(-1, 3)
    normals = np.repeat(fn, 3, axis=0)
    return Mesh(positions, normals, np.arange(len(positions)).reshape(-1, 3))


# ---------------------------------------------------------------------------
# OBJ


def write_obj(path: str | Path, mesh: Mesh, comment: str = "") -> None:
    """Write `mesh` as OBJ: `v` and `vn` lines (9 significant digits: float32
    round-trips exactly) and `f a//a b//b c//c` faces (1-based)."""
    lines = [f"# {line}" for line in comment.splitlines()]
    lines.append(
        f"# {len(mesh.positions)} vertices, {len(mesh.triangles)} triangles, written by glint conformance/meshes.py"
    )
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.positions.tolist()]
    lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.normals.tolist()]
    lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in (mesh.triangles.astype(np.int64) + 1).tolist()]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(str(path) + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def read_obj(path: str | Path) -> Mesh:
    """Read an OBJ with `vn` normals: polygons are fan-triangulated, each
    distinct (position, normal) pair becomes one vertex, normals are
    renormalized in float32 (as glint's loader does). Faces without normals
    are an error: the conformance meshes always carry them."""
    path = Path(path)
    vs: list[list[float]] = []
    vns: list[list[float]] = []
    corners: list[tuple[int, int]] = []  # (v, vn) per triangle corner, 0-based
    has_mtl = False
    with open(path) as f:
        for lineno, raw in enumerate(f, 1):
            parts = raw.split("#", 1)[0].split()
            if not parts:
                continue
            tag = parts[0]
            try:
                if tag == "v":
                    vs.append([float(x) for x in parts[1:4]])
                elif tag == "vn":
                    vns.append([float(x) for x in parts[1:4]])
                elif tag == "f":
                    face = []
                    for item in parts[1:]:
                        fields = item.split("/")
                        if len(fields) != 3 or not fields[2]:
                            raise ValueError(f"face corner {item!r} has no normal index")
                        vi, ni = int(fields[0]), int(fields[2])
                        vi = vi - 1 if vi > 0 else len(vs) + vi
                        ni = ni - 1 if ni > 0 else len(vns) + ni
                        if not (0 <= vi < len(vs) and 0 <= ni < len(vns)):
                            raise ValueError(f"face corner {item!r} out of range")
                        face.append((vi, ni))
                    if len(face) < 3:
                        raise ValueError("face with fewer than 3 corners")
                    for k in range(1, len(face) - 1):
                        corners += [face[0], face[k], face[k + 1]]
                elif tag in ("mtllib", "usemtl"):
                    has_mtl = True
            except ValueError as err:
                raise ValueError(f"{path}:{lineno}: {err}") from None
    if not corners:
        raise ValueError(f"{path}: no triangles")
    pairs = np.asarray(corners, dtype=np.int64)
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    positions = np.asarray(vs, dtype=np.float32)[unique[:, 0]]
    normals = np.asarray(vns, dtype=np.float32)[unique[:, 1]]
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return Mesh(positions, normals, inverse.reshape(-1, 3), has_mtl=has_mtl)


# ---------------------------------------------------------------------------
# The suite's mesh files

#: File name (under conformance/meshes/) -> (description, generator). The
#: description goes into the OBJ's first line; a file whose first line differs
#: is rewritten, so changing a generator's parameters regenerates its file.
SUITE_MESHES = {
    "sphere.obj": ("UV sphere r=1, 64 segments, 32 rings, smooth", lambda: uv_sphere(1.0, 64, 32)),
    "sphere_fine.obj": ("UV sphere r=1, 256 segments, 128 rings, smooth", lambda: uv_sphere(1.0, 256, 128)),
    "sphere_faceted.obj": (
        "UV sphere r=1, 24 segments, 12 rings, unshared face normals",
        lambda: unshared(uv_sphere(1.0, 24, 12)),
    ),
    "torus.obj": ("torus R=1 r=0.35, 96 x 48 segments, smooth", lambda: torus(1.0, 0.35, 96, 48)),
    "torus_faceted.obj": (
        "torus R=1 r=0.35, 32 x 16 segments, unshared face normals",
        lambda: unshared(torus(1.0, 0.35, 32, 16)),
    ),
    "plane.obj": ("plane 4 x 4 in XZ, 32 x 32 cells, normal +y", lambda: plane(4.0, 32)),
}

MESH_DIR = Path(__file__).resolve().parent / "meshes"


def ensure_suite_meshes(directory: str | Path = MESH_DIR) -> list[Path]:
    """Write the suite's OBJ files that are missing or out of date; returns
    the paths written."""
    directory = Path(directory)
    written = []
    for name, (description, make) in SUITE_MESHES.items():
        path = directory / name
        if path.exists():
            with open(path) as f:
                if f.readline().rstrip("\n") == f"# {description}":
                    continue
        write_obj(path, make(), description)
        written.append(path)
    return written


if __name__ == "__main__":
    for p in ensure_suite_meshes():
        print(f"wrote {p}")

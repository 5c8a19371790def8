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


def ground(size: float = 6.0, height: float = -1.0) -> Mesh:
    """A square of side `size` in the plane y = `height`, normal +y, two
    triangles: the floor under the unit sphere (which touches it at its
    south pole when `height` = -1)."""
    mesh = plane(size, 1)
    mesh.positions[:, 1] = height
    return mesh


def open_cap(radius: float = 1.0, segments: int = 64, rings: int = 24, theta_max_deg: float = 100.0) -> Mesh:
    """An open mesh: the part of a UV sphere from the north pole (+y) down to
    the polar angle `theta_max_deg`, without a bottom (a bowl upside down).
    Outward analytic normals, counter-clockwise seen from outside; the pole is
    split as in `uv_sphere`. 2 * segments * rings - segments triangles."""
    if segments < 3 or rings < 1 or not 0.0 < theta_max_deg < 180.0:
        raise ValueError("open_cap: segments >= 3, rings >= 1, 0 < theta_max < 180")
    theta = np.linspace(0.0, math.radians(theta_max_deg), rings + 1)
    phi = np.arange(segments + 1) * (2.0 * math.pi / segments)
    phi[-1] = 0.0
    t, p = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], axis=-1)
    n[0, :] = (0.0, 1.0, 0.0)
    normals = n.reshape(-1, 3)
    tris = _grid_triangles(rings, segments, wrap_cols=False)
    keep = np.ones(len(tris), dtype=bool)
    keep[np.arange(2 * segments).reshape(segments, 2)[:, 1]] = False  # the pole's degenerate halves
    return Mesh(radius * normals, normals, tris[keep])


def triangle(a, b, c, normal=None) -> Mesh:
    """One triangle (counter-clockwise a, b, c), all three vertices carrying
    `normal` (default: its face normal)."""
    pos = np.array([a, b, c], dtype=np.float64)
    if normal is None:
        normal = np.cross(pos[1] - pos[0], pos[2] - pos[0])
    n = np.tile(np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal), (3, 1))
    return Mesh(pos, n, np.array([[0, 1, 2]]))


def face_normals(mesh: Mesh) -> np.ndarray:
    """Unit geometric normals of the triangles (counter-clockwise winding), float64."""
    p = mesh.positions.astype(np.float64)[mesh.triangles]
    return _normalize(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))


def sheets(mesh: Mesh) -> np.ndarray:
    """A label per triangle: its connected sheet, two triangles being
    connected when they share an edge (vertex positions compared, so that
    vertices differing only in their normal are one). Separate sheets of one
    mesh, such as the teapot's spout and body, may pass through each other:
    the curve where they intersect is an occlusion outline that no depth jump
    reveals."""
    count = mesh.triangle_count
    if count == 0:
        return np.zeros(0, dtype=np.int64)
    _, welded = np.unique(mesh.positions, axis=0, return_inverse=True)
    corners = welded.reshape(-1)[mesh.triangles].astype(np.int64)
    edges = np.concatenate([corners[:, [0, 1]], corners[:, [1, 2]], corners[:, [2, 0]]])
    edges.sort(axis=1)
    key = edges[:, 0] * (int(corners.max()) + 1) + edges[:, 1]
    owner = np.tile(np.arange(count), 3)
    order = np.argsort(key, kind="stable")
    key, owner = key[order], owner[order]
    same = key[1:] == key[:-1]
    a, b = owner[:-1][same], owner[1:][same]  # triangles sharing an edge
    parent = np.arange(count)
    while True:
        # Hook each pair's two roots onto the smaller one, then shortcut.
        ra, rb = parent[a], parent[b]
        low = np.minimum(ra, rb)
        before = parent.copy()
        np.minimum.at(parent, ra, low)
        np.minimum.at(parent, rb, low)
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped
        if np.array_equal(parent, before):
            break
    return np.unique(parent, return_inverse=True)[1].reshape(-1)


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


def _read_regular_obj(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The fast path of `read_obj` for files laid out as `write_obj` and
    `glint mesh` write them: comment lines, then a block of `v x y z` lines,
    a block of `vn x y z` lines and a block of triangles `f a//b c//d e//f`
    (positive indices). Returns positions, normals (float64) and the (v, vn)
    corner pairs (0-based, int64, K x 2), or None for any other file, which
    the general reader then handles."""
    text = Path(path).read_text()
    body_start = 0
    while text.startswith("#", body_start):  # leading comment lines
        body_start = text.find("\n", body_start) + 1
        if body_start == 0:
            return None
    body = "\n" + text[body_start:]
    vn_at, f_at = body.find("\nvn "), body.find("\nf ")
    if not body.startswith("\nv ") or not 0 < vn_at < f_at:
        return None
    blocks = {"v ": body[:vn_at], "vn ": body[vn_at:f_at], "f ": body[f_at:]}
    arrays = {}
    for tag, block in blocks.items():
        block = block.rstrip("\n")
        lines = block.count("\n")
        # Every line of the block starts with the tag and has nothing else.
        if block.count("\n" + tag) != lines or "#" in block or "/" in block.replace("//", ""):
            return None
        numbers = block.replace("\n" + tag, " ").replace("//", " ").split()
        per_line = 6 if tag == "f " else 3
        if len(numbers) != per_line * lines:
            return None
        try:
            arrays[tag] = np.array(numbers, dtype=np.int64 if tag == "f " else np.float64).reshape(lines, per_line)
        except ValueError:
            return None
    vs, vns = arrays["v "], arrays["vn "]
    pairs = arrays["f "].reshape(-1, 2) - 1
    if pairs.min() < 0 or pairs[:, 0].max() >= len(vs) or pairs[:, 1].max() >= len(vns):
        return None  # the general reader names the bad line
    return vs, vns, pairs


def read_obj(path: str | Path) -> Mesh:
    """Read an OBJ with `vn` normals: polygons are fan-triangulated, each
    distinct (position, normal) pair becomes one vertex, normals are
    renormalized in float32 (as glint's loader does). Faces without normals
    are an error: the conformance meshes always carry them."""
    path = Path(path)
    regular = _read_regular_obj(path)
    if regular is not None:
        vs, vns, pairs = regular
        return _indexed_mesh(vs, vns, pairs, has_mtl=False)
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
    return _indexed_mesh(vs, vns, np.asarray(corners, dtype=np.int64), has_mtl=has_mtl)


def _indexed_mesh(vs, vns, pairs: np.ndarray, has_mtl: bool) -> Mesh:
    """One vertex per distinct (position index, normal index) pair of the
    triangle corners `pairs` (K x 2, 0-based), normals renormalized in float32."""
    key = pairs[:, 0] * max(len(vns), 1) + pairs[:, 1]
    unique, inverse = np.unique(key, return_inverse=True)
    positions = np.asarray(vs, dtype=np.float32).reshape(-1, 3)[unique // max(len(vns), 1)]
    normals = np.asarray(vns, dtype=np.float32).reshape(-1, 3)[unique % max(len(vns), 1)]
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return Mesh(positions, normals, inverse.reshape(-1, 3), has_mtl=has_mtl)


# ---------------------------------------------------------------------------
# The suite's mesh files

#: File name (under conformance/meshes/) -> (description, generator). The
#: description goes into the OBJ's first line; a file whose first line differs
#: is rewritten, so changing a generator's parameters regenerates its file.
SUITE_MESHES = {
    "sphere.obj": ("UV sphere r=1, 64 segments, 32 rings, smooth", lambda: uv_sphere(1.0, 64, 32)),
    "sphere_coarse.obj": ("UV sphere r=1, 16 segments, 8 rings, smooth", lambda: uv_sphere(1.0, 16, 8)),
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
    "plane_fine.obj": ("plane 4 x 4 in XZ, 96 x 96 cells, normal +y", lambda: plane(4.0, 96)),
    "plane_one.obj": ("plane 4 x 4 in XZ, 1 cell (2 triangles), normal +y", lambda: plane(4.0, 1)),
    "ground.obj": ("plane 6 x 6 in XZ at y = -1, 1 cell (2 triangles), normal +y", lambda: ground(6.0, -1.0)),
    "floor.obj": ("plane 24 x 24 in XZ, 6 x 6 cells, normal +y", lambda: plane(24.0, 6)),
    "bowl.obj": (
        "open sphere cap r=1 from the pole to 110 degrees, 64 segments, 24 rings, smooth",
        lambda: open_cap(1.0, 64, 24, 110.0),
    ),
    "bowl_faceted.obj": (
        "open sphere cap r=1 from the pole to 110 degrees, 24 segments, 8 rings, unshared face normals",
        lambda: unshared(open_cap(1.0, 24, 8, 110.0)),
    ),
    "near_triangle.obj": (
        "one triangle (-3,-1,-6) (0,-0.6,4) (3,-1,-6), face normal",
        lambda: triangle((-3.0, -1.0, -6.0), (0.0, -0.6, 4.0), (3.0, -1.0, -6.0)),
    ),
}

#: Meshes made by glint itself (`glint mesh ARGS -o FILE`), so that Mesa draws
#: glint's own triangles: file name -> (description, arguments). The
#: description is put first in the file; a file older than the glint binary
#: is made again.
GLINT_MESHES = {
    "teapot_10k.obj": ("glint's teapot, 13 subdivisions: 10,712 triangles", ["teapot", "--subdivisions", "13"]),
    "teapot_100k.obj": ("glint's teapot, 40 subdivisions: 102,080 triangles", ["teapot", "--subdivisions", "40"]),
    "teapot_1m.obj": ("glint's teapot, 125 subdivisions: 999,000 triangles", ["teapot", "--subdivisions", "125"]),
    "sphere_1m.obj": (
        "glint's UV sphere r=1, 1000 segments, 501 rings: 1,000,000 triangles",
        ["sphere", "--segments", "1000", "--rings", "501"],
    ),
}

#: Meshes derived from another suite mesh: file name -> (description, source
#: file, function of the source Mesh). Made again when the source is newer.
DERIVED_MESHES = {
    "teapot_faceted.obj": (
        "glint's 10k teapot with unshared face normals",
        "teapot_10k.obj",
        unshared,
    ),
}

MESH_DIR = Path(__file__).resolve().parent / "meshes"


def _is_current(path: Path, description: str, newer_than: Path | None = None) -> bool:
    if not path.exists():
        return False
    if newer_than is not None and newer_than.exists() and newer_than.stat().st_mtime > path.stat().st_mtime:
        return False
    with open(path) as f:
        return f.readline().rstrip("\n") == f"# {description}"


def _glint_mesh(glint: Path, arguments: list[str], path: Path, description: str) -> None:
    """`glint mesh ARGUMENTS`, with `# description` put in front."""
    import shutil
    import subprocess

    raw = path.with_name(path.name + ".glint.obj")
    done = subprocess.run([str(glint), "mesh", *arguments, "-o", str(raw)], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"glint mesh {' '.join(arguments)} failed: {done.stderr.strip()}")
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as out, open(raw) as src:
        out.write(f"# {description}\n")
        shutil.copyfileobj(src, out, 1 << 20)
    raw.unlink()
    tmp.replace(path)


def ensure_suite_meshes(
    directory: str | Path = MESH_DIR, glint: str | Path | None = None, only: set[str] | None = None
) -> list[Path]:
    """Write the suite's OBJ files that are missing or out of date; returns
    the paths written. The meshes made by glint (GLINT_MESHES, and what
    derives from them) need the `glint` binary; without it, the files already
    there are kept and missing ones stay missing (the scenes that use them
    then fail to load, naming the file). `only`: the file names wanted
    (default: all of them)."""
    directory = Path(directory)
    written = []
    if only is not None:
        only = set(only) | {DERIVED_MESHES[name][1] for name in only if name in DERIVED_MESHES}
    wanted = lambda name: only is None or name in only  # noqa: E731
    for name, (description, make) in SUITE_MESHES.items():
        path = directory / name
        if wanted(name) and not _is_current(path, description):
            write_obj(path, make(), description)
            written.append(path)
    binary = Path(glint) if glint is not None else None
    for name, (description, arguments) in GLINT_MESHES.items():
        path = directory / name
        if wanted(name) and binary is not None and not _is_current(path, description, binary):
            path.parent.mkdir(parents=True, exist_ok=True)
            _glint_mesh(binary, arguments, path, description)
            written.append(path)
    for name, (description, source, derive) in DERIVED_MESHES.items():
        path, source_path = directory / name, directory / source
        if wanted(name) and source_path.exists() and not _is_current(path, description, source_path):
            write_obj(path, derive(read_obj(source_path)), description)
            written.append(path)
    return written


if __name__ == "__main__":
    import sys

    for p in ensure_suite_meshes(glint=sys.argv[1] if len(sys.argv) > 1 else None):
        print(f"wrote {p}")

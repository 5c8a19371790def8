"""PLY and STL files read by glint agree with independent readers.

The reference values come from plyfile (PLY), numpy-stl (STL) and trimesh
(both), on real files written by others (crates/glint/tests/data/real, see
its README) and on binary PLY versions of the Stanford bunny that plyfile
writes. Each test skips when its reader is not installed; CI installs them
(python/run_tests.sh).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import glint

from conftest import ROOT

REAL = ROOT / "crates/glint/tests/data/real"
BUNNY = REAL / "bun_zipper.ply"
STLS = sorted(REAL.glob("*.stl"))


def glint_corners(mesh: glint.Mesh) -> np.ndarray:
    """The (n, 3, 3) corner positions of the mesh's triangles."""
    return mesh.vertices[mesh.faces]


def test_the_bunny_matches_plyfile_in_every_encoding(tmp_path):
    plyfile = pytest.importorskip("plyfile")
    data = plyfile.PlyData.read(str(BUNNY))
    v = data["vertex"]
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float32)
    faces = np.stack(data["face"]["vertex_indices"]).astype(np.int64)
    mesh = glint.Mesh.load(BUNNY)
    assert mesh.vertex_count == len(xyz) == 35947
    assert mesh.triangle_count == len(faces) == 69451
    # Text to float32: both round the decimal once (within an ulp if not).
    np.testing.assert_allclose(mesh.vertices, xyz, rtol=0, atol=1e-7)
    assert np.array_equal(mesh.faces, faces)

    # plyfile writes the bunny binary (both byte orders), with uchar vertex
    # colours and float normals added and the extra properties kept: glint
    # must read the same numbers bit for bit.
    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 256, size=(len(xyz), 3), dtype=np.uint8)
    normals = rng.normal(size=(len(xyz), 3)).astype(np.float32)
    fields = [(n, "f4") for n in ("x", "y", "z", "confidence", "intensity")]
    fields += [("nx", "f4"), ("ny", "f4"), ("nz", "f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1")]
    vertex = np.empty(len(xyz), dtype=fields)
    for name in ("x", "y", "z", "confidence", "intensity"):
        vertex[name] = v[name]
    for k, name in enumerate(("nx", "ny", "nz")):
        vertex[name] = normals[:, k]
    for k, name in enumerate(("red", "green", "blue")):
        vertex[name] = rgb[:, k]
    face = np.empty(len(faces), dtype=[("vertex_indices", "i4", (3,))])
    face["vertex_indices"] = faces
    for order in ("<", ">"):
        path = tmp_path / f"bunny{order == '<' and '_le' or '_be'}.ply"
        elements = [plyfile.PlyElement.describe(vertex, "vertex"),
                    plyfile.PlyElement.describe(face, "face", len_types={"vertex_indices": "u1"})]
        plyfile.PlyData(elements, text=False, byte_order=order).write(str(path))
        binary = glint.Mesh.load(path)
        assert np.array_equal(binary.vertices, xyz), order
        assert np.array_equal(binary.faces, faces), order
        np.testing.assert_array_equal(binary.colors, rgb.astype(np.float32) / np.float32(255))
        unit = normals / np.linalg.norm(normals, axis=1, keepdims=True)
        np.testing.assert_allclose(binary.normals, unit, atol=2e-7)


def test_the_bunny_matches_trimesh():
    trimesh = pytest.importorskip("trimesh")
    reference = trimesh.load(BUNNY, process=False)
    mesh = glint.Mesh.load(BUNNY)
    assert mesh.triangle_count == len(reference.faces)
    np.testing.assert_allclose(np.array(mesh.bounds()), reference.bounds, rtol=0, atol=1e-7)
    np.testing.assert_allclose(glint_corners(mesh)[:5], reference.vertices[reference.faces[:5]], atol=1e-7)


@pytest.mark.parametrize("path", STLS, ids=lambda p: p.name)
def test_stl_files_match_numpy_stl(path):
    stl_mesh = pytest.importorskip("stl.mesh")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        glint_mesh = glint.Mesh.load(path)
    ascii = path.read_bytes()[:5].lower() == b"solid" and b"facet" in path.read_bytes()[:1000]
    if ascii:
        # numpy-stl reads one solid per call; from_multi_file walks them all.
        blocks = list(stl_mesh.Mesh.from_multi_file(str(path)))
        vectors = np.concatenate([b.vectors for b in blocks])
    else:
        vectors = stl_mesh.Mesh.from_file(str(path)).vectors
    corners = glint_corners(glint_mesh)
    assert corners.shape == vectors.shape
    if ascii:
        np.testing.assert_allclose(corners, vectors, rtol=1e-6, atol=1e-7)
    else:
        assert np.array_equal(corners, vectors)
    # Flat shading: every corner of a triangle has the same normal.
    n = glint_mesh.normals[glint_mesh.faces]
    assert np.array_equal(n[:, 0], n[:, 1]) and np.array_equal(n[:, 0], n[:, 2])


# trimesh takes a binary STL that starts with `solid` and has one byte more
# than 84 + 50 n for ascii, and fails on it (numpy-stl and glint read it).
TRIMESH_STLS = [
    pytest.param(p, marks=pytest.mark.xfail(reason="trimesh reads this binary STL as ascii"))
    if p.name == "numpy-stl_binary_HalfDonut.stl" else p
    for p in STLS
]


@pytest.mark.parametrize("path", TRIMESH_STLS, ids=lambda p: p.name)
def test_stl_files_match_trimesh(path):
    trimesh = pytest.importorskip("trimesh")
    reference = trimesh.load(path, process=False, force="mesh")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = glint.Mesh.load(path)
    assert mesh.triangle_count == len(reference.faces)
    np.testing.assert_allclose(np.array(mesh.bounds()), reference.bounds, rtol=1e-6, atol=1e-7)
    first = reference.vertices[reference.faces[0]]
    np.testing.assert_allclose(glint_corners(mesh)[0], first, rtol=1e-6, atol=1e-7)
    # Smoothing welds corners by position: as many vertices as trimesh's
    # exact merge of the same corners.
    smooth = glint.Mesh.load(path, smooth=True)
    distinct = np.unique(glint_corners(mesh).reshape(-1, 3), axis=0)
    assert smooth.vertex_count == len(distinct)
    assert smooth.triangle_count == mesh.triangle_count


def test_header_defects_warn_and_lies_raise(tmp_path):
    text = BUNNY.read_bytes()
    crlf = tmp_path / "crlf.ply"
    head, body = text.split(b"end_header\n", 1)
    crlf.write_bytes(head.replace(b"\n", b"\r\n") + b"end_header\r\n" + body)
    with pytest.warns(UserWarning, match=r"crlf\.ply: the header's lines end in \\r\\n"):
        mesh = glint.Mesh.load(crlf)
    assert mesh.triangle_count == 69451

    lying = tmp_path / "lying.ply"
    lying.write_bytes(text.replace(b"element face 69451", b"element face 69452"))
    with pytest.raises(glint.SceneError, match=r"lying\.ply: ply: face 69451: the file ends at line"):
        glint.Mesh.load(lying)
    empty = tmp_path / "empty.stl"
    empty.write_bytes(b" " * 80 + bytes(4))
    with pytest.raises(glint.SceneError, match=r"empty\.stl: stl: no triangles"):
        glint.Mesh.load(empty)
    other = tmp_path / "model.glb"
    other.write_bytes(b"glTF")
    # A truncated GLB: the header alone is 12 bytes.
    with pytest.raises(glint.SceneError, match=r"model\.glb: GLB: the file has 4 bytes, fewer than the 12 of a GLB header"):
        glint.Mesh.load(other)
    with pytest.raises(ValueError, match="crease angle"):
        glint.Mesh.load(BUNNY, smooth=200)

"""glTF files read by glint agree with pygltflib and a node walk written here.

The reference is pygltflib's parse of the JSON and the GLB container, with
the accessors decoded and the node hierarchy walked below (matrix or TRS,
parent times child), on the Khronos sample models vendored in
crates/glint/tests/data/gltf (see its README). trimesh is checked where it
is right, and where it is known to be wrong the test says so. Skips when
pygltflib is not installed; CI installs it (python/run_tests.sh).
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import glint

from conftest import ROOT

DATA = ROOT / "crates/glint/tests/data/gltf"
FILES = [
    "BoxTextured/BoxTextured-Embedded.gltf",
    "BoxTextured/glTF/BoxTextured.gltf",
    "BoxTextured/glTF-Binary/BoxTextured.glb",
    "BoxWithSpaces/Box With Spaces.gltf",
    "Cameras/Cameras.gltf",
    "BoxVertexColors/BoxVertexColors.gltf",
]

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
DTYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}


def buffer_bytes(g, path, i):
    import base64
    import urllib.parse

    uri = g.buffers[i].uri
    if uri is None:
        return g.binary_blob()
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    return (path.parent / urllib.parse.unquote(uri)).read_bytes()


def accessor(g, path, i):
    a = g.accessors[i]
    view = g.bufferViews[a.bufferView]
    data = buffer_bytes(g, path, view.buffer)
    dtype = np.dtype(DTYPES[a.componentType]).newbyteorder("<")
    k = COMPONENTS[a.type]
    element = dtype.itemsize * k
    stride = view.byteStride or element
    start = (view.byteOffset or 0) + (a.byteOffset or 0)
    rows = [np.frombuffer(data, dtype, k, start + n * stride) for n in range(a.count)]
    return np.array(rows).reshape(a.count, k)


def local_matrix(node):
    if node.matrix:
        return np.array(node.matrix, dtype=np.float64).reshape(4, 4).T  # column-major
    t = np.eye(4)
    t[:3, 3] = node.translation or [0, 0, 0]
    x, y, z, w = node.rotation or [0, 0, 0, 1]
    r = np.eye(4)
    r[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    s = np.diag(list(node.scale or [1, 1, 1]) + [1])
    return t @ r @ s


def reference(path):
    """(triangle count, world bounds, first triangle's world corners) by our own walk."""
    pygltflib = pytest.importorskip("pygltflib")
    g = pygltflib.GLTF2().load(str(path))
    scene = g.scenes[g.scene or 0]
    corners = []
    stack = [(n, np.eye(4)) for n in scene.nodes]
    while stack:
        n, parent = stack.pop(0)
        node = g.nodes[n]
        world = parent @ local_matrix(node)
        if node.mesh is not None:
            for p in g.meshes[node.mesh].primitives:
                assert p.mode in (None, 4), "the vendored files hold triangle lists"
                pos = accessor(g, path, p.attributes.POSITION).astype(np.float64)
                pos = (world[:3, :3] @ pos.T).T + world[:3, 3]
                idx = accessor(g, path, p.indices).ravel() if p.indices is not None else np.arange(len(pos))
                tris = idx.reshape(-1, 3)
                if np.linalg.det(world[:3, :3]) < 0:
                    tris = tris[:, [0, 2, 1]]
                corners.append(pos[tris])
        stack += [(c, world) for c in (node.children or [])]
    corners = np.concatenate(corners)
    flat = corners.reshape(-1, 3)
    return len(corners), flat.min(axis=0), flat.max(axis=0), corners[0]


def info(cli, path):
    out = subprocess.run([str(cli), "info", str(path), "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("name", FILES)
def test_counts_bounds_and_first_triangle_match_an_independent_walk(cli, name):
    path = DATA / name
    count, lo, hi, first = reference(path)
    d = info(cli, path)
    assert d["triangles"] == count
    (obj,) = d["objects"]
    assert obj["triangles"] == count
    np.testing.assert_allclose(obj["world_bounds"]["min"], lo, atol=1e-6)
    np.testing.assert_allclose(obj["world_bounds"]["max"], hi, atol=1e-6)
    mesh = glint.Mesh.load(path)
    assert mesh.triangle_count == count
    np.testing.assert_allclose(mesh.vertices[mesh.faces[0]], first, atol=1e-6)


def test_cameras_are_placed_by_their_nodes(cli):
    d = info(cli, DATA / "Cameras/Cameras.gltf")
    # Both cameras' nodes translate by (0.5, 0.5, 3) and look down -z.
    assert [c["projection"]["kind"] for c in d["cameras"]] == ["perspective", "orthographic"]
    for c in d["cameras"]:
        assert c["eye"] == [0.5, 0.5, 3.0] and c["target"] == [0.5, 0.5, 2.0]
    assert d["cameras"][0]["projection"]["fov_y_deg"] == pytest.approx(np.degrees(0.7), rel=1e-6)


def test_where_trimesh_agrees_and_where_it_does_not():
    trimesh = pytest.importorskip("trimesh")
    count, lo, hi, _ = reference(DATA / "BoxTextured/glTF-Binary/BoxTextured.glb")
    t = trimesh.load(DATA / "BoxTextured/glTF-Binary/BoxTextured.glb", force="mesh")
    assert len(t.faces) == count
    np.testing.assert_allclose(t.bounds, [lo, hi], atol=1e-6)
    # trimesh does not percent-decode buffer URIs: "Box%20With%20Spaces.bin"
    # is looked up under that literal name (the observation); glint
    # reads it (test above). Recorded, not required of trimesh.
    try:
        spaced = trimesh.load(DATA / "BoxWithSpaces/Box With Spaces.gltf", force="mesh")
        assert len(spaced.faces) in (0, count)
    except Exception:
        pass

"""Input validation: shapes, dtypes, NaN, index ranges, with messages naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

import glint

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=np.float32)
F = np.array([[0, 1, 2], [2, 1, 3]], dtype=np.int64)


def bad(message, *args, **kwargs):
    with pytest.raises(ValueError) as info:
        glint.Mesh(*args, **kwargs)
    assert message in str(info.value), str(info.value)
    # The same checks apply through Scene.add_mesh, and nothing is added.
    scene = glint.Scene()
    with pytest.raises(ValueError) as info:
        scene.add_mesh(*args, **kwargs)
    assert message in str(info.value), str(info.value)
    assert len(scene) == 0


def test_a_good_mesh():
    mesh = glint.Mesh(V, F)
    assert (mesh.vertex_count, mesh.triangle_count) == (4, 2)
    assert mesh.vertices.dtype == np.float32 and np.array_equal(mesh.vertices, V)
    assert mesh.faces.dtype == np.uint32 and np.array_equal(mesh.faces, F)
    assert np.allclose(mesh.normals, [0, 0, 1])
    assert mesh.colors is None and mesh.face_materials is None and mesh.material_names == []
    assert mesh.bounds() == ((0, 0, 0), (1, 1, 0))
    assert "4 vertices, 2 triangles" in repr(mesh)


def test_shapes():
    bad("vertices: must have shape (N, 3), got (4, 2)", V[:, :2], F)
    bad("vertices: must have shape (N, 3), got (12,)", V.ravel(), F)
    bad("faces: must have shape (M, 3) (triangles only), got (1, 4)", V, [[0, 1, 2, 3]])
    bad("normals: 2 rows for 4 vertices", V, F, normals=np.ones((2, 3)))
    bad("normals: must have shape (N, 3), got (4, 2)", V, F, normals=np.ones((4, 2)))
    bad("colors: 3 rows for 4 vertices", V, F, colors=np.ones((3, 3)))
    bad("colors: must have shape (N, 3) or (N, 4), got (4, 2)", V, F, colors=np.ones((4, 2)))


def test_dtypes():
    bad("faces: must be an array of integer vertex indices, got dtype float64", V, F.astype(np.float64))
    bad("vertices: must be an array of numbers, got dtype complex128", V.astype(complex), F)
    bad("vertices: must be an array of numbers, got dtype bool", V.astype(bool), F)
    bad("vertices: must be an array of numbers, got dtype ", [["a", "b", "c"]], [[0, 0, 0]])
    bad("vertices: must be an array of numbers, got dtype object", np.array([[0, 0, None]], dtype=object), [[0, 0, 0]])


def test_non_finite_values_name_the_element():
    v = V.copy()
    v[2, 1] = np.nan
    bad("vertices[2, 1]: NaN is not finite", v, F)
    v = V.astype(np.float64)
    v[3, 0] = 1e300
    bad("vertices[3, 0]: 1e300 is outside the float32 range", v, F)
    n = np.ones((4, 3))
    n[1, 2] = np.inf
    bad("normals[1, 2]: inf is not finite", V, F, normals=n)
    c = np.ones((4, 3))
    c[0, 0] = np.nan
    bad("colors[0, 0]: NaN is not finite", V, F, colors=c)
    bad("normals[3]: has zero length", V, F, normals=np.array([[0, 0, 1]] * 3 + [[0, 0, 0]]))


def test_index_ranges():
    bad("faces[1, 2]: vertex index 4 is out of range (4 vertices)", V, [[0, 1, 2], [2, 1, 4]])
    bad("faces[0, 0]: vertex index -1 is out of range (4 vertices)", V, [[-1, 1, 2]])
    bad("faces[0, 1]: vertex index 4294967296 is out of range", V, np.array([[0, 2**32, 1]], dtype=np.uint64))


def test_faces_are_required_with_arrays():
    with pytest.raises(ValueError, match="faces: required when mesh is an array of vertices"):
        glint.Scene().add_mesh(V)
    with pytest.raises(ValueError, match="not allowed with a mesh object"):
        glint.Scene().add_mesh(glint.Mesh(V, F), F)


def test_empty_meshes_are_allowed():
    mesh = glint.Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))
    assert mesh.vertex_count == 0 and mesh.bounds() is None
    scene = glint.Scene(width=4, height=4)
    scene.add_mesh(mesh)
    assert glint.render(scene).stats["triangles"] == 0


def test_colors_uint8_and_rgba():
    c8 = np.array([[255, 0, 0, 255], [0, 255, 0, 128], [0, 0, 255, 0], [255, 255, 255, 255]], dtype=np.uint8)
    mesh = glint.Mesh(V, F, colors=c8)
    assert mesh.colors.dtype == np.float32
    assert np.allclose(mesh.colors, c8[:, :3] / 255.0)
    mesh = glint.Mesh(V, F, colors=c8[:, :3].astype(np.float64) / 255)
    assert np.allclose(mesh.colors, c8[:, :3] / 255.0)


def test_integer_colors_are_8_bit_whatever_the_dtype():
    c8 = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [51, 102, 204]], dtype=np.uint8)
    # 51 / 255 = 0.2, 102 / 255 = 0.4, 204 / 255 = 0.8, as float32.
    expected = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.2, 0.4, 0.8]], dtype=np.float32)
    for dtype in (np.uint8, np.uint16, np.uint32, np.uint64, np.int8, np.int16, np.int32, np.int64):
        if np.iinfo(dtype).max < 255:
            continue
        mesh = glint.Mesh(V, F, colors=c8.astype(dtype))
        assert np.array_equal(mesh.colors, expected), dtype
    # A Python list of ints is int64: 0..255 too.
    assert np.array_equal(glint.Mesh(V, F, colors=c8.tolist()).colors, expected)
    # Outside 0..255: refused, naming the element and the dtype.
    wide = c8.astype(np.int64)
    wide[2, 1] = 256
    bad("colors[2, 1]: 256 is outside 0..255; integer colours (int64) are 8-bit values", V, F, colors=wide)
    wide[2, 1] = -1
    bad("colors[2, 1]: -1 is outside 0..255; integer colours (int64) are 8-bit values", V, F, colors=wide)
    bad("(uint32) are 8-bit values", V, F, colors=np.full((4, 3), 2**31, dtype=np.uint32))
    # Floats are linear values, whatever their size.
    assert np.array_equal(glint.Mesh(V, F, colors=np.full((4, 3), 2.5)).colors, np.full((4, 3), 2.5, np.float32))


def test_material_arguments():
    scene = glint.Scene()
    with pytest.raises(ValueError, match="unknown material preset \"unobtainium\"; the presets are: emerald"):
        scene.add_mesh(V, F, material="unobtainium")
    with pytest.raises(ValueError, match="material: must be a glint.Material or a preset name, got int"):
        scene.add_mesh(V, F, material=3)
    scene.add_mesh(V, F, material=["gold", glint.Material()])
    assert len(scene) == 1


def test_vectors_and_colours():
    with pytest.raises(ValueError, match=r"direction: must have shape \(3,\), got \(2,\)"):
        glint.DirectionalLight((1, 0))
    with pytest.raises(ValueError, match="direction: must be a non-zero vector"):
        glint.DirectionalLight((0, 0, 0))
    with pytest.raises(ValueError, match="position: element 2 .* not finite"):
        glint.PointLight((0, 0, float("inf")))
    with pytest.raises(ValueError, match="color: must be an array of numbers, got dtype"):
        glint.AmbientLight("white")
    assert glint.DirectionalLight(np.array([0.0, -2.0, 0.0])).direction == (0, -1, 0)

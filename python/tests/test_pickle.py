"""Pickling: Mesh, Scene and Frame round-trip bit for bit."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import glint

from conftest import ROOT, small_scene

ALL = ("depth", "normal", "alpha", "object_id", "emission", "ambient", "diffuse", "specular")


def round_trip(value):
    return pickle.loads(pickle.dumps(value))


def assert_same_mesh(a: glint.Mesh, b: glint.Mesh) -> None:
    for name in ("vertices", "normals", "faces"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), name
    for name in ("colors", "face_materials"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None and y is None) or x.tobytes() == y.tobytes(), name
    assert a.material_names == b.material_names
    assert repr(a) == repr(b)


def assert_same_frame(a: glint.Frame, b: glint.Frame) -> None:
    assert (a.width, a.height, a.aov_names, a.stats) == (b.width, b.height, b.aov_names, b.stats)
    assert a.rgba.dtype == b.rgba.dtype and a.rgba.tobytes() == b.rgba.tobytes()
    for name in a.aov_names:
        x, y = a.aov(name), b.aov(name)
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), name


def test_meshes_pickle():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.5]], dtype=np.float32)
    f = np.array([[0, 1, 2], [2, 1, 3]])
    colors = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.2, 0.4, 0.8]])
    meshes = [
        glint.Mesh.teapot(4),
        glint.Mesh.sphere(0.5, 12, 6),
        glint.Mesh(v, f, colors=colors),
        glint.Mesh(v, f, normals=np.tile([0.0, 0.6, 0.8], (4, 1))),
    ]
    obj = ROOT / "crates" / "glint" / "tests" / "data" / "obj" / "quad_materials.obj"
    meshes.append(glint.Mesh.load_obj(obj))
    assert meshes[-1].material_names and meshes[-1].face_materials is not None
    for mesh in meshes:
        assert_same_mesh(round_trip(mesh), mesh)


def test_scenes_pickle_and_render_the_same():
    scene = small_scene()
    # A shared mesh, a multi-material OBJ, vertex colours, a matrices camera.
    sphere = glint.Mesh.sphere(0.3, 16, 8)
    scene.add_mesh(sphere, transform=glint.transform(translate=(0, 2, 0)), name="first")
    scene.add_mesh(sphere, material="gold", transform=glint.transform(translate=(1, 2, 0), scale=(1, 2, 1)))
    obj = ROOT / "crates" / "glint" / "tests" / "data" / "obj" / "quad_materials.obj"
    scene.add_mesh(glint.Mesh.load_obj(obj), transform=glint.transform(translate=(-1, 1, 1)))
    scene.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], colors=[[255, 0, 0], [0, 255, 0], [0, 0, 255]])
    scene.interpolation, scene.model, scene.samples, scene.cull = "gouraud", "phong", 2, "none"
    scene.background, scene.output, scene.two_sided, scene.local_viewer = (0.3, 0.1, 0.2), "srgb", True, False
    back = round_trip(scene)
    for name in ("object_names", "width", "height", "background", "samples", "output", "transparent",
                 "interpolation", "model", "local_viewer", "two_sided", "cull", "camera", "lights",
                 "triangle_count"):
        assert getattr(back, name) == getattr(scene, name), name
    assert back.bounds() == scene.bounds()
    for i in range(len(scene)):
        assert_same_mesh(back.mesh(i), scene.mesh(i))
    assert_same_frame(glint.render(back, aovs="all"), glint.render(scene, aovs="all"))
    # Another camera, and the file scene's own camera.
    eye = glint.Camera.from_opengl(*scene.camera.to_opengl(64, 48))
    assert_same_frame(glint.render(back, eye, aovs="all"), glint.render(scene, eye, aovs="all"))
    demo = glint.Scene.demo()
    demo.width, demo.height = 64, 48
    assert_same_frame(glint.render(round_trip(demo)), glint.render(demo))
    # The copy is independent of the original.
    back.add_shape("cube")
    assert len(back) == len(scene) + 1


def test_frames_pickle_with_their_aovs(scene):
    for aovs in (None, "all", ("depth", "object_id")):
        frame = glint.render(scene, aovs=aovs)
        back = round_trip(frame)
        assert_same_frame(back, frame)
        assert not np.shares_memory(back.rgba, frame.rgba)
    # The unpickled frame is a frame: it saves, quantizes and views like one.
    full = glint.render(scene, aovs="all")
    back = round_trip(full)
    assert np.array_equal(back.rgba8(), full.rgba8()) and np.shares_memory(back.color, back.rgba)
    assert np.array_equal(back.object_id, full.object_id) and back.object_id.dtype == np.int32



def test_damaged_states_are_value_errors():
    mesh = glint.Mesh.sphere(0.5, 8, 4)
    rebuild, args = mesh.__reduce__()
    with pytest.raises(ValueError, match="not a glint pickle: bad mesh positions"):
        rebuild(args[0], args[1][:-1], *args[2:])
    with pytest.raises(ValueError, match="out of range"):
        # args: name, positions, normals, colours, texture coordinates, triangles, ...
        rebuild(*args[:5], args[5][:-12] + bytes([255] * 12), *args[6:])
    with pytest.raises(ValueError, match="not a glint pickle: bad mesh texcoords"):
        rebuild(*args[:4], args[4][:-4], *args[5:])
    frame = glint.render(small_scene(), aovs="depth")
    rebuild, args = frame.__reduce__()
    with pytest.raises(ValueError, match="not a glint pickle: bad frame AOV"):
        rebuild(args[0], args[1], args[2], [("depth", np.zeros((2, 2)))], args[4])
    with pytest.raises(ValueError, match="unknown AOV"):
        rebuild(args[0], args[1], args[2], [("height", args[3][0][1])], args[4])

"""Scenes: from files and text, built in code, their settings and their errors."""

from __future__ import annotations

import pickle
import re

import numpy as np
import pytest

import glint
from conftest import ROOT


def test_empty_scene_renders_the_background():
    scene = glint.Scene(width=8, height=4, background=(0.25, 0.5, 0.75))
    frame = glint.render(scene)
    assert frame.rgba.shape == (4, 8, 4)
    assert np.all(frame.color == np.float32([0.25, 0.5, 0.75]))
    assert np.all(frame.rgba[..., 3] == 1)
    assert len(scene) == 0 and scene.triangle_count == 0 and scene.bounds() is None


def test_settings_are_properties_with_the_scene_format_defaults():
    scene = glint.Scene()
    assert (scene.width, scene.height, scene.samples) == (800, 600, 1)
    assert (scene.output, scene.transparent) == ("none", False)
    assert (scene.interpolation, scene.model, scene.cull) == ("phong", "blinn-phong", "back")
    assert (scene.local_viewer, scene.two_sided) == (True, False)
    scene.width, scene.height, scene.samples = 20, 10, 2
    scene.interpolation, scene.model, scene.cull, scene.output = "gouraud", "lambert", "none", "srgb"
    scene.background = 0.5
    assert scene.background == (0.5, 0.5, 0.5)
    assert (scene.interpolation, scene.model, scene.cull, scene.output) == ("gouraud", "lambert", "none", "srgb")
    assert glint.render(scene).rgba.shape == (10, 20, 4)
    scene.model = "Blinn_Phong"
    assert scene.model == "blinn-phong"


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"width": 0}, "width: must be in 1..=16384, got 0"),
        ({"height": 20000}, "height: must be in 1..=16384"),
        ({"samples": 3}, "samples: must be 1, 2 or 4"),
        ({"interpolation": "smooth"}, 'interpolation: must be one of "flat", "gouraud", "phong", got "smooth"'),
        ({"model": "pbr"}, "model: must be one of"),
        ({"cull": "both"}, "cull: must be one of"),
        ({"output": "gamma"}, "output: must be one of"),
        ({"background": (1, 2)}, "background: must have shape (3,), got (2,)"),
        ({"background": (0, float("nan"), 0)}, "background: element 1 (NaN) is not finite"),
    ],
)
def test_bad_settings_are_value_errors_naming_the_argument(kwargs, message):
    with pytest.raises(ValueError) as info:
        glint.Scene(**kwargs)
    assert message in str(info.value)


def test_load_toml_and_json(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text(
        '[image]\nwidth = 16\nheight = 12\n[[lights]]\ntype = "directional"\n'
        '[[objects]]\nshape = "sphere"\nmaterial = "jade"\n'
    )
    scene = glint.Scene.load(toml)
    assert (scene.width, scene.height, len(scene), len(scene.lights)) == (16, 12, 1, 1)
    assert scene.object_names == ["sphere"]
    assert isinstance(scene.lights[0], glint.DirectionalLight)
    json = tmp_path / "s.json"
    json.write_text('{"image": {"width": 16, "height": 12}, "lights": [{"type": "directional"}],'
                    ' "objects": [{"shape": "sphere", "material": "jade"}]}')
    same = glint.Scene.load(str(json))
    assert np.array_equal(glint.render(scene).rgba, glint.render(same).rgba)
    text = glint.Scene.from_toml(toml.read_text())
    assert np.array_equal(glint.render(scene).rgba, glint.render(text).rgba)
    from_json = glint.Scene.from_json(json.read_text())
    assert np.array_equal(glint.render(scene).rgba, glint.render(from_json).rgba)


def test_save_writes_a_scene_file_that_reads_back_the_same(tmp_path):
    scene = glint.Scene(width=24, height=16, model="phong")
    scene.add_light(glint.DirectionalLight(direction=(-1, -1, -1)))
    scene.add_shape("torus", major_radius=1.5, material="gold", transform=glint.transform(rotate=(30, 0, 0)))
    scene.add_mesh(glint.Mesh.load_obj(ROOT / "crates/glint/tests/data/obj/tetra_no_normals.obj"), material="jade")
    for name in ("saved.toml", "saved.json"):
        scene.save(tmp_path / name)
        back = glint.Scene.load(tmp_path / name)
        assert back.object_names == scene.object_names
        assert np.array_equal(glint.render(back).rgba, glint.render(scene).rgba)
    assert "[[objects]]" in (tmp_path / "saved.toml").read_text()
    arrays = glint.Scene()
    arrays.add_mesh(np.float32([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), faces=[[0, 1, 2]])
    with pytest.raises(glint.SceneError, match=r"objects\[0\]\.mesh: .* built in code"):
        arrays.save(tmp_path / "arrays.toml")
    assert not (tmp_path / "arrays.toml").exists()


def test_scene_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError) as info:
        glint.Scene.load(tmp_path / "missing.toml")
    assert "missing.toml: no such file" in str(info.value)
    bad = tmp_path / "bad.toml"
    bad.write_text("[image]\nwidth = 10\n\n[[lights]]\ntype = \"spot\"\ncutoff = 95.0\n")
    with pytest.raises(glint.SceneError) as info:
        glint.Scene.load(bad)
    assert "bad.toml:6: lights[0].cutoff: must be in (0, 90]" in str(info.value)
    assert isinstance(info.value, ValueError)
    with pytest.raises(glint.SceneError, match="unknown field `colour`"):
        glint.Scene.from_toml("[image]\ncolour = [1, 0, 0]\n")
    with pytest.raises(glint.SceneError, match="<json>:1"):
        glint.Scene.from_json("{\"image\": {\"width\": -3}}")
    missing_mesh = tmp_path / "m.toml"
    missing_mesh.write_text('[[objects]]\nmesh = "nope.obj"\n')
    # A missing mesh that a scene file names is an error in the scene file's field.
    with pytest.raises(glint.SceneError, match=r"m.toml: objects\[0\].mesh: .*nope.obj: not found"):
        glint.Scene.load(missing_mesh)
    with pytest.raises(FileNotFoundError, match="nope.obj: no such file"):
        glint.Mesh.load_obj(tmp_path / "nope.obj")
    with pytest.raises(glint.SceneError, match="scene.yaml: not a scene file: the name must end in .toml or .json"):
        glint.Scene.load(tmp_path / "scene.yaml")
    bad_obj = tmp_path / "bad.obj"
    bad_obj.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
    with pytest.raises(glint.SceneError, match="bad.obj:3"):
        glint.Mesh.load_obj(bad_obj)


def test_demo_scene_matches_its_file():
    demo = glint.Scene.demo()
    assert len(demo) > 0 and len(demo.lights) == 4
    from_file = glint.Scene.load(ROOT / "crates" / "glint" / "src" / "scene" / "demo.toml")
    a = glint.render(demo, width=80, height=60, samples=1)
    b = glint.render(from_file, width=80, height=60, samples=1)
    assert np.array_equal(a.rgba, b.rgba)


def test_add_mesh_from_arrays_all_dtypes():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)
    f = np.array([[0, 1, 2]])
    results = []
    for vdtype in (np.float32, np.float64, np.int32):
        for fdtype in (np.int32, np.int64, np.uint32, np.uint16):
            scene = glint.Scene(width=16, height=16)
            scene.add_light(glint.DirectionalLight((0, 0, -1)))
            index = scene.add_mesh(v.astype(vdtype), f.astype(fdtype), material="planet")
            assert index == 0
            scene.camera = glint.Camera.look_at((0.3, 0.3, 3), (0.3, 0.3, 0))
            results.append(glint.render(scene).rgba)
    assert all(np.array_equal(results[0], r) for r in results)
    assert results[0][..., 0].max() > 0.5
    # Python lists work too.
    scene = glint.Scene(width=4, height=4)
    scene.add_mesh(v.tolist(), f.tolist())


def test_add_mesh_returns_object_ids_and_shares_meshes(scene):
    sphere = glint.Mesh.sphere(0.3, 16, 8)
    first = scene.add_mesh(sphere, material=glint.Material(diffuse=(0, 1, 0)),
                           transform=glint.transform(translate=(0, 2, 0)), name="green")
    second = scene.add_mesh(sphere, transform=glint.transform(translate=(1, 2, 0)))
    assert (first, second) == (3, 4)
    assert scene.object_names[3:] == ["green", "sphere"]
    assert scene.mesh(3).vertex_count == sphere.vertex_count
    # Negative indices count from the end, as for a list.
    assert scene.mesh(-1).vertex_count == sphere.vertex_count
    assert scene.mesh(-5).triangle_count == scene.mesh(0).triangle_count
    for index in (5, 9, -6, 2**62):
        with pytest.raises(IndexError, match=rf"mesh index {index} out of range \(5 objects\)"):
            scene.mesh(index)


def test_add_shape_every_shape_and_bad_parameters():
    scene = glint.Scene(width=8, height=8)
    for shape, params in [
        ("sphere", {"radius": 0.5, "segments": 8, "rings": 4}),
        ("icosphere", {"subdivisions": 1}),
        ("cube", {"size": 2}),
        ("plane", {"size": 3, "subdivisions": 2}),
        ("torus", {"major_radius": 1, "minor_radius": 0.2, "major_segments": 8, "minor_segments": 6}),
        ("cylinder", {"radius": 0.3, "height": 2, "segments": 8}),
        ("teapot", {"subdivisions": 2}),
    ]:
        scene.add_shape(shape, **params)
    assert scene.object_names == ["sphere", "icosphere", "cube", "plane", "torus", "cylinder", "teapot"]
    assert scene.triangle_count > 0
    with pytest.raises(ValueError, match="shape: must be one of"):
        scene.add_shape("cone")
    with pytest.raises(ValueError, match="radius: must be a finite number > 0, got -1"):
        scene.add_shape("sphere", radius=-1)
    with pytest.raises(ValueError, match="segments: must be in 3..=2048, got 2"):
        scene.add_shape("sphere", segments=2)
    with pytest.raises(ValueError, match="minor_radius: must be less than major_radius"):
        scene.add_shape("torus", major_radius=1, minor_radius=1)
    with pytest.raises(ValueError, match="subdivisions: must be in 0..=8"):
        glint.Mesh.icosphere(subdivisions=9)
    with pytest.raises(TypeError):
        scene.add_shape("cube", radius=1)


def test_transform_matches_the_scene_format(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('[[objects]]\nshape = "cube"\ntranslate = [1, 2, 3]\nrotate = [10, 20, 30]\nscale = [1, 2, 0.5]\n'
                    '[[objects]]\nshape = "cube"\nscale = 2\n')
    loaded = glint.Scene.load(path)
    built = glint.Scene()
    built.add_shape("cube", transform=glint.transform((1, 2, 3), (10, 20, 30), (1, 2, 0.5)))
    built.add_shape("cube", transform=glint.transform(scale=2))
    assert loaded.bounds() == built.bounds()
    assert np.allclose(glint.transform(translate=(5, 6, 7))[:3, 3], [5, 6, 7])
    with pytest.raises(ValueError, match="scale: no factor may be 0"):
        glint.transform(scale=(1, 0, 1))


def test_bad_transforms():
    scene = glint.Scene()
    with pytest.raises(ValueError, match=r"transform: must have shape \(4, 4\), got \(3, 3\)"):
        scene.add_shape("cube", transform=np.eye(3))
    m = np.eye(4)
    m[3, 0] = 1
    with pytest.raises(ValueError, match="transform: must be affine"):
        scene.add_shape("cube", transform=m)
    with pytest.raises(ValueError, match="transform: must be finite and invertible"):
        scene.add_shape("cube", transform=np.diag([1.0, 0.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="transform: element 0 .* not finite"):
        scene.add_shape("cube", transform=np.full((4, 4), np.inf))
    assert len(scene) == 0


def test_lights_round_trip_and_clear(scene):
    kinds = [type(light) for light in scene.lights]
    assert kinds == [glint.AmbientLight, glint.DirectionalLight, glint.PointLight, glint.SpotLight]
    assert scene.add_light(glint.PointLight()) == 4
    with pytest.raises(ValueError, match="light: must be a glint.AmbientLight"):
        scene.add_light("sun")
    before = glint.render(scene).rgba
    scene.clear_lights()
    assert scene.lights == []
    after = glint.render(scene).rgba
    assert after[..., :3].sum() < before[..., :3].sum()


def test_changes_after_a_render_are_seen(scene):
    a = glint.render(scene).rgba
    scene.add_shape("sphere", radius=0.3, material="emerald", transform=glint.transform(translate=(0, 1.8, 0)))
    b = glint.render(scene).rgba
    assert not np.array_equal(a, b)
    scene.add_light(glint.AmbientLight(0.5))
    c = glint.render(scene).rgba
    assert c[..., :3].sum() > b[..., :3].sum()


def test_copy_is_independent(scene):
    copy = scene.copy()
    copy.add_shape("cube")
    copy.width = 10
    assert len(copy) == len(scene) + 1 and scene.width == 48
    assert np.array_equal(glint.render(scene).rgba, glint.render(scene.copy()).rgba)


def test_scene_camera_and_repr(scene):
    assert "3 objects" in repr(scene)
    camera = glint.Camera.look_at((0, 0, 5), (0, 0, 0), width=20, height=10)
    scene.camera = camera
    assert scene.camera == camera
    # The camera's size wins over the scene's; an argument wins over both.
    assert glint.render(scene).rgba.shape == (10, 20, 4)
    assert glint.render(scene, width=6, height=4).rgba.shape == (4, 6, 4)


def test_core_validation_errors_are_scene_errors():
    scene = glint.Scene(width=8, height=8)
    scene.add_shape("cube")
    # An object must have at least one material: an empty list is refused here...
    with pytest.raises(ValueError, match="material: an empty list"):
        scene.add_shape("cube", material=[])
    # ...and values only the core checks come back as SceneError.
    with pytest.raises(ValueError, match="shininess"):
        glint.Material(shininess=-1)


def test_pickling_small_values():
    for value in [
        glint.Material.preset("gold"),
        glint.AmbientLight(0.2),
        glint.DirectionalLight((1, -1, 0), 0.5, ambient=0.1),
        glint.PointLight((1, 2, 3), (1, 0, 0), attenuation=(1, 0.1, 0.01)),
        glint.SpotLight((0, 4, 0), (0, -1, 0), 30, 2, specular=0),
        glint.Camera.look_at((1, 2, 3), (0, 0, 0), fov_y=30, width=64, height=32),
        glint.Camera.orthographic((0, 5, 0), (0, 0, 0), (0, 0, -1), view_height=3),
        glint.Camera.from_opencv(np.diag([50.0, 50.0, 1.0]) + [[0, 0, 31.5], [0, 0, 23.5], [0, 0, 0]],
                                 np.eye(3), [0, 0, 5], 64, 48),
    ]:
        assert pickle.loads(pickle.dumps(value)) == value


def test_mesh_texcoords_round_trip_and_are_checked():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    f = np.array([[0, 1, 2]])
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    mesh = glint.Mesh(v, f, texcoords=uv)
    assert mesh.texcoords.dtype == np.float32 and mesh.texcoords.shape == (3, 2)
    assert np.array_equal(mesh.texcoords, uv)
    assert glint.Mesh(v, f).texcoords is None
    # The built-in sphere: t = 1 at the north pole, 0 at the south pole.
    sphere = glint.Mesh.sphere(segments=8, rings=4)
    t = sphere.texcoords[:, 1]
    assert np.all(t[sphere.vertices[:, 1] > 0.999] == 1.0)
    assert np.all(t[sphere.vertices[:, 1] < -0.999] == 0.0)
    with pytest.raises(ValueError, match=r"texcoords: must have shape \(N, 2\)"):
        glint.Mesh(v, f, texcoords=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="texcoords: 2 rows for 3 vertices"):
        glint.Mesh(v, f, texcoords=uv[:2])
    assert np.array_equal(pickle.loads(pickle.dumps(mesh)).texcoords, uv)


def test_scene_outline_keyword_and_property():
    scene = glint.Scene(width=8, height=8, outline={"width": 2, "color": (1, 0, 0)})
    assert scene.outline == {"width": 2, "color": (1.0, 0.0, 0.0)}
    scene.outline = {}
    assert scene.outline == {"width": 1, "color": (0.0, 0.0, 0.0)}
    scene.outline = None
    assert scene.outline is None
    for bad, words in [
        ({"width": 0}, "outline.width: must be in 1..=32 pixels, got 0"),
        ({"width": -3}, "got -3"),
        ({"color": (0, -1, 0)}, "outline.color: must be finite and >= 0"),
        ({"colour": (0, 0, 0)}, "unknown key"),
        (3, "expected None or a dict"),
    ]:
        with pytest.raises(ValueError, match=re.escape(words)):
            glint.Scene(outline=bad)


def test_tangent_keyword_is_held_to_the_scene_files_rule(tmp_path):
    scene = glint.Scene()
    scene.add_shape("sphere", segments=8, rings=4, tangent=(0, 1, 0))
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    with pytest.raises(ValueError, match=re.escape("tangent: must be finite and not zero")):
        scene.add_mesh(v, [[0, 1, 2]], tangent=(0, 0, 0))
    with pytest.raises(ValueError, match="tangent"):
        scene.add_shape("cube", tangent=(float("nan"), 0, 0))
    assert len(scene) == 1
    path = tmp_path / "s.toml"
    scene.save(path)
    line = re.compile(r"tangent = \[0(\.0)?, 1(\.0)?, 0(\.0)?\]")
    assert line.search(path.read_text())
    # Pickled, the tangent stays (the objects' states end with it).
    again = pickle.loads(pickle.dumps(scene))
    assert again.__reduce__()[1][6][0][4] == np.float32([0, 1, 0]).tobytes()


def test_without_a_tangent_the_texture_coordinates_give_it(tmp_path):
    # A built-in sphere has texture coordinates, u around its pole axis:
    # its dp/du turns with the azimuth, so no single tangent gives the
    # same anisotropic highlight; saving and pickling keep "none given".
    metal = glint.Material(diffuse=(0.1, 0.1, 0.1), model="cook-torrance", alpha=[0.05, 0.4], conductor="Ag")

    def scene_with(**tangent):
        scene = glint.Scene(width=48, height=48)
        scene.add_light(glint.PointLight(position=(1.5, 1.0, 3.0)))
        scene.add_shape("sphere", segments=48, rings=24, material=metal, **tangent)
        return scene

    scene = scene_with()
    from_uv = glint.render(scene).rgba
    for tangent in [(1, 0, 0), (0, 1, 0), (0, 0, 1)]:
        assert not np.array_equal(glint.render(scene_with(tangent=tangent)).rgba, from_uv)
    again = pickle.loads(pickle.dumps(scene))
    assert np.array_equal(glint.render(again).rgba, from_uv)
    path = tmp_path / "s.toml"
    scene.save(path)
    assert "tangent" not in path.read_text()
    assert np.array_equal(glint.render(glint.Scene.load(path)).rgba, from_uv)

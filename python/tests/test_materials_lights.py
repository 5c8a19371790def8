"""Materials and the six kinds of light."""

from __future__ import annotations

import numpy as np
import pytest

import glint


def test_default_material_is_opengls():
    m = glint.Material()
    assert (m.ambient, m.diffuse, m.specular, m.emission) == ((0.2,) * 3, (0.8,) * 3, (0,) * 3, (0,) * 3)
    assert (m.shininess, m.opacity) == (0, 1)


def test_presets():
    names = glint.Material.presets()
    assert len(names) == 27 and names[0] == "emerald" and "red plastic" in names and "planet" in names
    brass = glint.Material.preset("brass")
    assert brass.shininess == pytest.approx(27.8974)
    assert glint.Material.preset("Red_Plastic") == glint.Material.preset("red plastic")
    shiny = glint.Material.preset("brass", shininess=90, specular=1)
    assert shiny.shininess == 90 and shiny.specular == (1, 1, 1) and shiny.diffuse == brass.diffuse
    assert brass.replace(opacity=0.5).opacity == 0.5
    with pytest.raises(ValueError, match="unknown material preset"):
        glint.Material.preset("vibranium")
    assert "glint.Material(diffuse=" in repr(brass)


def test_bad_material_values():
    with pytest.raises(ValueError, match="shininess: must be finite and >= 0"):
        glint.Material(shininess=-1)
    with pytest.raises(ValueError, match="opacity: must be in \\[0, 1\\]"):
        glint.Material(opacity=2)
    with pytest.raises(ValueError, match="diffuse: element 0 .* not finite"):
        glint.Material(diffuse=(float("nan"), 0, 0))


def test_emission_and_opacity_render():
    scene = glint.Scene(width=16, height=16)
    glow = glint.Material(diffuse=0, ambient=0, emission=(0.25, 0.5, 1), opacity=0.5)
    scene.add_shape("cube", size=1.5, material=glow)
    scene.camera = glint.Camera.look_at((0, 0, 4), (0, 0, 0))
    frame = glint.render(scene, aovs=("alpha", "emission"))
    assert np.allclose(frame.color[8, 8], [0.25, 0.5, 1])
    assert frame.alpha[8, 8] == 0.5
    assert np.allclose(frame.emission[8, 8], [0.25, 0.5, 1])


def lit(light, **shading):
    scene = glint.Scene(width=24, height=24, **shading)
    scene.add_shape("plane", size=4, material=glint.Material(ambient=1, diffuse=1, specular=0))
    scene.add_light(light)
    scene.camera = glint.Camera.look_at((0, 3, 0.001), (0, 0, 0), fov_y=60)
    return glint.render(scene).color


def test_every_light_type_lights_the_plane():
    ambient = lit(glint.AmbientLight((0.3, 0.2, 0.1)))
    assert np.allclose(ambient, [0.3, 0.2, 0.1])
    directional = lit(glint.DirectionalLight((0, -1, 0), (0.5, 0.5, 0.5)))
    assert np.allclose(directional, 0.5, atol=1e-6)
    point = lit(glint.PointLight((0, 1, 0), 1, attenuation=(0, 0, 1)))
    assert point[12, 12, 0] > point[1, 1, 0]  # brighter under the light, falls off with distance
    spot = lit(glint.SpotLight((0, 2, 0), (0, -1, 0), cutoff=20, exponent=0))
    assert spot[12, 12, 0] > 0.9 and spot[0, 0, 0] == 0  # a pool of light with a hard edge
    ambient_part = lit(glint.DirectionalLight((0, -1, 0), 0, ambient=(0.2, 0, 0)))
    assert np.allclose(ambient_part, [0.2, 0, 0])


def test_light_attributes():
    spot = glint.SpotLight(
        (1, 2, 3), (0, -2, 0), cutoff=30, exponent=5, color=(1, 0.5, 0.25), specular=0, attenuation=(1, 0.1, 0.01)
    )
    assert spot.position == (1, 2, 3) and spot.direction == (0, -1, 0)
    assert (spot.cutoff, spot.exponent) == (30, 5)
    assert spot.diffuse == (1, 0.5, 0.25) and spot.specular == (0, 0, 0) and spot.ambient == (0, 0, 0)
    assert spot.attenuation == pytest.approx((1, 0.1, 0.01))
    assert glint.DirectionalLight().direction == (0, 0, -1)
    assert glint.PointLight().position == (0, 0, 0)
    assert "glint.SpotLight(position=(1, 2, 3)" in repr(spot)
    assert glint.AmbientLight(0.5).color == (0.5, 0.5, 0.5)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: glint.SpotLight(cutoff=95), "cutoff: must be in (0, 90] degrees, got 95"),
        (lambda: glint.SpotLight(cutoff=0), "cutoff: must be in (0, 90]"),
        (lambda: glint.SpotLight(exponent=200), "exponent: must be in [0, 128]"),
        (lambda: glint.PointLight(attenuation=(0, 0, 0)), "attenuation: each of (constant, linear, quadratic)"),
        (lambda: glint.PointLight(attenuation=(1, -1, 0)), "attenuation: each of"),
        (lambda: glint.DirectionalLight(color=(1, 1, float("inf"))), "color: element 2 (inf) is not finite"),
    ],
)
def test_bad_lights(make, message):
    with pytest.raises(ValueError) as info:
        make()
    assert message in str(info.value)


def test_shadows_keyword_on_each_light_class_and_the_shadow_aov():
    # A plane seen from above, lit straight down, with a small cube above
    # its centre: the cube's top is lit, and the plane around it too; the
    # plane under the cube is in its shadow (hidden by the cube itself), so
    # light the plane at 45 degrees and look beside the cube instead.
    for make in (
        lambda s: glint.DirectionalLight((1, -1, 0), 1, shadows=s),
        lambda s: glint.PointLight((-3, 3.5, 0), 1, shadows=s),
        lambda s: glint.SpotLight((-3, 3.5, 0), (1, -1, 0), cutoff=60, shadows=s),
    ):
        assert make(True).shadows and not make(False).shadows
        assert "shadows=True" in repr(make(True)) and "shadows" not in repr(make(False))
        frames = []
        for shadows in (False, True):
            scene = glint.Scene(width=32, height=32)
            scene.add_shape("plane", size=4, material=glint.Material(ambient=0, diffuse=1, specular=0))
            scene.add_shape(
                "cube",
                size=0.5,
                material=glint.Material(ambient=0, diffuse=1, specular=0),
                transform=glint.transform(translate=(0, 0.5, 0)),
            )
            scene.add_light(make(shadows))
            scene.camera = glint.Camera.look_at((0, 6, 0.001), (0, 0, 0), fov_y=40)
            frames.append(glint.render(scene, aovs=("shadow",)))
        unshadowed, shadowed = frames
        assert (unshadowed.shadow == 1).all()
        dark = shadowed.shadow == 0
        # The shadow falls to +x of the cube (the light comes from -x), on
        # the plane, where the unshadowed picture is lit and this one black.
        assert dark.any()
        cols = np.nonzero(dark)[1]
        assert cols.min() >= 16, cols.min()
        assert (shadowed.color[dark][:, :3] == 0).all()
        assert (unshadowed.color[dark][:, :3] > 0.1).all()
        assert (shadowed.color[~dark] == unshadowed.color[~dark]).all()


def test_shadows_survive_pickling():
    import pickle

    light = glint.SpotLight((0, 2, 0), (0, -1, 0), cutoff=30, shadows=True)
    assert pickle.loads(pickle.dumps(light)).shadows
    scene = glint.Scene()
    scene.add_light(light)
    scene.add_light(glint.PointLight((1, 1, 1)))
    again = pickle.loads(pickle.dumps(scene))
    assert [l.shadows for l in again.lights] == [True, False]


def test_rect_and_disk_lights_light_the_plane_by_their_form_factor():
    # A 1 x 1 rect light 1 above the plane's centre, facing down (u x v =
    # x x z = -y): the centre's form factor is 4 times the corner rectangle's
    # (Howell B-3, a = b = 0.5, c = 1): F = 0.2395; the plane's k_d is 1.
    x = 0.5 / (1 + 0.25) ** 0.5
    corner = 2 * x * np.arctan(x) / (2 * np.pi)
    rect = glint.RectLight((0, 1, 0), (1, 0, 0), (0, 0, 1), 1.0)
    assert rect.u == (1, 0, 0) and rect.shadow_samples == 64 and not rect.two_sided
    color = lit(rect)
    assert color[12, 12, 0] == pytest.approx(4 * corner, abs=0.01)
    assert color[0, 0, 0] < color[12, 12, 0]
    # A disk of radius 0.5 at height 1 on its axis: F = 0.25 / 1.25.
    disk = glint.DiskLight((0, 1, 0), (0, -1, 0), 0.5, 1.0, shadow_samples=16)
    assert disk.radius == 0.5 and disk.direction == (0, -1, 0)
    assert lit(disk)[12, 12, 0] == pytest.approx(0.2, abs=0.01)
    # Facing away: nothing; two-sided: lit again.
    assert lit(glint.RectLight((0, 1, 0), (1, 0, 0), (0, 0, -1)))[..., 0].max() == 0
    assert lit(glint.RectLight((0, 1, 0), (1, 0, 0), (0, 0, -1), two_sided=True))[12, 12, 0] > 0.2


def test_area_light_values_are_checked_and_survive_pickling():
    import pickle

    with pytest.raises(ValueError, match="v: must not be parallel to u"):
        glint.RectLight((0, 1, 0), (1, 0, 0), (2, 0, 0))
    with pytest.raises(ValueError, match="shadow_samples: must be in \\[1, 4096\\]"):
        glint.RectLight((0, 1, 0), (1, 0, 0), (0, 0, 1), shadow_samples=0)
    with pytest.raises(ValueError, match="radius: must be finite and > 0"):
        glint.DiskLight((0, 1, 0), (0, -1, 0), 0.0)
    rect = glint.RectLight((0, 1, 0), (1, 0, 0), (0, 0, 1), (2, 3, 4), two_sided=True, shadows=True, shadow_samples=9)
    disk = glint.DiskLight((0, 1, 0), (0, -1, 0), 0.5, shadows=True)
    for light in (rect, disk):
        assert pickle.loads(pickle.dumps(light)) == light
    scene = glint.Scene()
    scene.add_light(rect)
    scene.add_light(disk)
    assert pickle.loads(pickle.dumps(scene)).lights == [rect, disk]
    assert "glint.RectLight(position=(0, 1, 0)" in repr(rect) and "shadows=True" in repr(rect)


def test_a_rect_light_casts_a_soft_shadow():
    scene = glint.Scene(width=32, height=32)
    scene.add_shape("plane", size=4, material=glint.Material(ambient=0, diffuse=1, specular=0))
    scene.add_shape(
        "cube",
        size=0.5,
        material=glint.Material(ambient=0, diffuse=1, specular=0),
        transform=glint.transform(translate=(0, 0.5, 0)),
    )
    scene.add_light(glint.RectLight((-1.5, 2, 0), (1, 0, 0), (0, 0, 1), 3.0, shadows=True, shadow_samples=16))
    scene.camera = glint.Camera.look_at((0, 6, 0.001), (0, 0, 0), fov_y=40)
    shadow = glint.render(scene, aovs=("shadow",)).shadow
    # Dark, partly lit and lit ground: the penumbra's values lie between.
    assert shadow.min() == 0 and shadow.max() == 1
    assert ((shadow > 0.05) & (shadow < 0.95)).sum() > 10


def test_gltf_spot_edge_and_range():
    # glTF's smooth cone edge and range window (KHR_lights_punctual), checked
    # against the extension's formulas at pixel centres, in float64.
    size = 24
    spot = glint.SpotLight(
        (0, 2, 0), (0, -1, 0), cutoff=40, attenuation=(0, 0, 1), inner_cutoff=15, range=3.0, diffuse=4, specular=0
    )
    assert (spot.inner_cutoff, spot.range) == (15, 3)
    assert "inner_cutoff=15, range=3" in repr(spot)
    scene = glint.Scene(width=size, height=size)
    scene.add_shape("plane", size=8, material=glint.Material(ambient=0, diffuse=1, specular=0))
    scene.add_light(spot)
    # Straight down, orthographic, image up = world -z: pixel (row i, column
    # j) sees the floor point x = (j + 1/2 - 12) / 6, z = (i + 1/2 - 12) / 6.
    scene.camera = glint.Camera.orthographic((0, 3, 0), (0, 0, 0), up=(0, 0, -1), view_height=4)
    frame = glint.render(scene)
    k = (np.arange(size) + 0.5 - size / 2) * 4 / size
    p = np.stack(np.broadcast_arrays(k[None, :], 0.0, k[:, None]), axis=-1)
    to_light = np.array([0.0, 2.0, 0.0]) - p
    r = np.linalg.norm(to_light, axis=-1)
    cd = to_light[..., 1] / r  # -L . S with S = -y
    cos_in, cos_out = np.cos(np.radians(15)), np.cos(np.radians(40))
    edge = np.clip((cd - cos_out) / (cos_in - cos_out), 0, 1) ** 2
    window = np.clip(1 - (r / 3.0) ** 4, 0, 1)
    want = np.clip(4.0 * cd / r**2 * edge * window * (cd >= cos_out), 0, 1)  # N.L = cd on the floor
    assert np.abs(frame.color[..., 0] - want).max() < 2e-5
    assert ((edge > 0) & (edge < 1)).any() and (window < 0.99).any()  # both the edge and the window show
    for bad, match in [(dict(inner_cutoff=40), "inner_cutoff"), (dict(range=0), "range")]:
        with pytest.raises(ValueError, match=match):
            glint.SpotLight(cutoff=40, **bad)
    with pytest.raises(ValueError, match="range"):
        glint.PointLight(range=-1.0)
    import pickle

    assert pickle.loads(pickle.dumps(spot)) == spot
    lamp = glint.PointLight((0, 1, 0), range=2.5)
    assert pickle.loads(pickle.dumps(lamp)).range == 2.5 and glint.PointLight().range is None

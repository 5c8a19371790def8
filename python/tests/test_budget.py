"""Limits: the memory budget (`max_memory=`, `MemoryError`) and the depth-precision warning."""

from __future__ import annotations

import warnings

import pytest

import glint


def test_a_render_over_max_memory_raises_memory_error(scene):
    # 16384 x 16384 pixels of RGBA float32 are 16384^2 * 16 bytes = 4 GiB;
    # the depth AOV adds 16384^2 * 4 bytes = 1 GiB.
    with pytest.raises(MemoryError) as info:
        glint.render(scene, width=16384, height=16384, aovs="depth", max_memory="1G")
    message = str(info.value)
    assert message.startswith("the render needs 5 GiB (colour 4 GiB for 16384x16384, AOVs 1 GiB for depth")
    assert "but the budget is 1 GiB;" in message and "max_memory=" in message
    # The same budget as an int of bytes, and through render_views.
    with pytest.raises(MemoryError):
        glint.render_views(scene, [scene.camera], width=16384, height=16384, max_memory=1 << 30)
    # A budget the render fits in.
    frame = glint.render(scene, max_memory="64M")
    assert frame.stats["covered_pixels"] > 0


def test_a_scene_over_max_memory_raises_memory_error():
    # 2 * 512 * 511 = 523264 triangles and 513^2 vertices: some 12 MiB as a
    # mesh, more in world space, over a 4 MiB budget.
    scene = glint.Scene(width=32, height=24)
    scene.add_shape("sphere", segments=512, rings=512)
    with pytest.raises(MemoryError, match=r"the scene needs .* to prepare .*523264 triangles.*budget is 4 MiB"):
        glint.render(scene, max_memory="4M")
    assert glint.render(scene, max_memory="1G").stats["triangles"] == 523264


@pytest.mark.parametrize("bad", ["4X", "", "0", 0, -5, 1.5, True, "-1G"])
def test_a_bad_max_memory_is_a_value_error(scene, bad):
    with pytest.raises(ValueError, match="max_memory"):
        glint.render(scene, max_memory=bad)


def test_a_far_near_ratio_past_depth_precision_warns_once(scene):
    scene.camera = glint.Camera.look_at((0, 1.5, 4), (0, 0.4, 0), fov_y=40, near=1e-30, far=100)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        glint.render_views(scene, [scene.camera] * 3)
    depth = [w for w in caught if "far/near" in str(w.message)]
    assert len(depth) == 1 and issubclass(depth[0].category, RuntimeWarning)
    assert "unbounded" in str(depth[0].message)
    scene.camera = glint.Camera.look_at((0, 1.5, 4), (0, 0.4, 0), fov_y=40, near=0.01, far=100)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        glint.render(scene)

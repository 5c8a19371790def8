"""Rendering: the Frame object, AOVs, saving, notebooks, many views, overrides."""

from __future__ import annotations

import numpy as np
import pytest

import glint

ALL = ("depth", "normal", "alpha", "object_id", "emission", "ambient", "diffuse", "specular", "shadow")


def test_frame_arrays_are_views_of_the_render(scene):
    frame = glint.render(scene)
    rgba = frame.rgba
    assert rgba.shape == (36, 48, 4) and rgba.dtype == np.float32 and rgba.flags.c_contiguous
    # The same buffer every time, and color is a view of it (no copies).
    assert frame.rgba is rgba or np.shares_memory(frame.rgba, rgba)
    color = frame.color
    assert color.shape == (36, 48, 3) and np.shares_memory(color, rgba)
    assert frame.aov_names == []
    assert (frame.width, frame.height) == (48, 36)
    assert frame.stats["triangles"] == scene.triangle_count
    assert frame.stats["covered_pixels"] > 0
    assert "48x36" in repr(frame)


def test_every_aov(scene):
    frame = glint.render(scene, aovs=ALL)
    assert frame.aov_names == list(ALL)
    assert frame.depth.shape == (36, 48) and frame.depth.dtype == np.float32
    assert frame.alpha.shape == (36, 48)
    assert frame.object_id.shape == (36, 48) and frame.object_id.dtype == np.int32
    # No light casts shadows: visibility 1 everywhere.
    assert frame.shadow.shape == (36, 48) and (frame.shadow == 1).all()
    for name in ("normal", "emission", "ambient", "diffuse", "specular"):
        assert frame.aov(name).shape == (36, 48, 3)
        assert np.shares_memory(frame.aov(name), getattr(frame, name))
    ids = frame.object_id
    assert set(np.unique(ids)) <= {-1, 0, 1, 2} and {0, 1, 2} <= set(np.unique(ids))
    empty = ids == -1
    assert np.all(np.isinf(frame.depth[empty])) and np.all(np.isfinite(frame.depth[~empty]))
    assert np.allclose(np.linalg.norm(frame.normal[~empty], axis=-1), 1, atol=1e-4)
    # The terms add up to the colour where it did not clamp (black background needed).
    scene.background = 0
    frame = glint.render(scene, aovs=ALL)
    total = frame.emission + frame.ambient + frame.diffuse + frame.specular
    ok = (frame.alpha == 1) & (total.max(axis=-1) < 1)
    assert ok.sum() > 100
    assert np.allclose(total[ok], frame.color[ok], atol=1e-5)
    assert glint.render(scene, aovs="all").aov_names == list(ALL)
    assert glint.render(scene, aovs="depth,alpha").aov_names == ["depth", "alpha"]


def test_missing_and_unknown_aovs(scene):
    frame = glint.render(scene, aovs=["depth"])
    with pytest.raises(KeyError, match=r"the normal AOV was not rendered \(rendered: depth\)"):
        _ = frame.normal
    with pytest.raises(ValueError, match='unknown AOV "z"'):
        frame.aov("z")
    with pytest.raises(ValueError, match='aovs: unknown AOV "colour"'):
        glint.render(scene, aovs=("colour",))
    with pytest.raises(ValueError, match="aovs: names must be strings"):
        glint.render(scene, aovs=[1])


def test_rgba8_rounds_to_nearest(scene):
    frame = glint.render(scene)
    expected = (np.clip(frame.rgba, 0, 1) * np.float32(255) + np.float32(0.5)).astype(np.uint8)
    assert np.array_equal(frame.rgba8(), expected)
    assert frame.rgba8().dtype == np.uint8


def test_save_png_exr_npy(scene, tmp_path):
    frame = glint.render(scene, aovs=("depth", "normal", "object_id"))
    frame.save(tmp_path / "x.npy", aovs=True)
    assert np.array_equal(np.load(tmp_path / "x.npy"), frame.rgba)
    assert np.array_equal(np.load(tmp_path / "depth.aov.npy")[..., 0], frame.depth)
    assert np.array_equal(np.load(tmp_path / "object_id.aov.npy")[..., 0], frame.object_id)
    frame.save(str(tmp_path / "x.png"))
    png = (tmp_path / "x.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    frame.save(tmp_path / "x.exr")
    assert (tmp_path / "x.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01"
    frame.save_aov("normal", tmp_path / "n.png")
    assert (tmp_path / "n.png").exists()
    with pytest.raises(glint.SceneError, match=r"unknown extension `.bmp`"):
        frame.save(tmp_path / "x.bmp")
    with pytest.raises(OSError, match="does not exist"):
        frame.save(tmp_path / "missing" / "x.png")
    with pytest.raises(KeyError):
        frame.save_aov("specular", tmp_path / "s.png")


def test_save_writes_what_the_arrays_hold(scene, tmp_path):
    frame = glint.render(scene)
    frame.rgba[0, 0] = [1, 0, 1, 1]
    frame.save(tmp_path / "edited.npy")
    assert np.array_equal(np.load(tmp_path / "edited.npy")[0, 0], [1, 0, 1, 1])


def test_repr_png_decodes_to_rgba8(scene):
    frame = glint.render(scene)
    data = frame._repr_png_()
    assert isinstance(data, bytes) and data[:8] == b"\x89PNG\r\n\x1a\n"
    import zlib

    # Decode the PNG by hand (8-bit RGBA, one IDAT stream, filter type per row).
    pos, idat = 8, b""
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        if kind == b"IDAT":
            idat += data[pos + 8:pos + 8 + length]
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = frame.width * 4
    rows = []
    previous = bytearray(stride)
    for y in range(frame.height):
        line = raw[y * (stride + 1):(y + 1) * (stride + 1)]
        f, row = line[0], bytearray(line[1:])
        for i in range(stride):
            a = row[i - 4] if i >= 4 else 0
            b = previous[i]
            c = previous[i - 4] if i >= 4 else 0
            if f == 1:
                row[i] = (row[i] + a) & 255
            elif f == 2:
                row[i] = (row[i] + b) & 255
            elif f == 3:
                row[i] = (row[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(row))
        previous = row
    decoded = np.frombuffer(b"".join(rows), dtype=np.uint8).reshape(frame.height, frame.width, 4)
    assert np.array_equal(decoded, frame.rgba8())


def test_overrides_apply_to_one_render_only(scene):
    base = glint.render(scene).rgba
    for kwargs in [
        {"interpolation": "flat"},
        {"interpolation": "gouraud"},
        {"model": "phong"},
        {"model": "lambert"},
        {"samples": 2},
        {"background": (1, 0, 0)},
        {"output": "srgb"},
        {"transparent": True},
        {"local_viewer": False},
        {"cull": "front"},
    ]:
        assert not np.array_equal(glint.render(scene, **kwargs).rgba, base), kwargs
    assert np.array_equal(glint.render(scene).rgba, base)
    below = glint.Camera.look_at((0, -2, 3), (0, 0, 0))
    one_sided = glint.render(scene, below, cull="none").rgba
    assert not np.array_equal(glint.render(scene, below, cull="none", two_sided=True).rgba, one_sided)
    transparent = glint.render(scene, transparent=True, aovs="alpha")
    assert np.array_equal(transparent.rgba[..., 3], transparent.alpha)
    with pytest.raises(ValueError, match="samples: must be 1, 2 or 4"):
        glint.render(scene, samples=8)
    with pytest.raises(ValueError, match="width: must be in 1..=16384, got -1"):
        glint.render(scene, width=-1)
    with pytest.raises(TypeError):
        glint.render(scene, colour=1)


def test_render_views_shares_the_scene_and_matches_render(scene):
    cameras = glint.orbit_cameras((0, 0.4, 0), 4.0, 5, elevation=25)
    frames = glint.render_views(scene, cameras, aovs=("depth",))
    assert len(frames) == 5
    for camera, frame in zip(cameras, frames):
        single = glint.render(scene, camera, aovs=("depth",))
        assert np.array_equal(frame.rgba, single.rgba)
        assert np.array_equal(frame.depth, single.depth)
    assert not np.array_equal(frames[0].rgba, frames[1].rgba)
    assert glint.render_views(scene, []) == []
    with pytest.raises(ValueError, match="cameras\\[1\\]: must be a glint.Camera, got str"):
        glint.render_views(scene, [cameras[0], "front"])
    # Cameras with their own sizes give frames of those sizes.
    sized = [cameras[0].with_size(10, 8), cameras[1].with_size(12, 6)]
    assert [f.rgba.shape[:2] for f in glint.render_views(scene, sized)] == [(8, 10), (6, 12)]


def test_vertex_colours_replace_ambient_and_diffuse():
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float32)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    colors = np.array([[1, 0, 0], [1, 0, 0], [0, 0, 1], [0, 0, 1]], dtype=np.float32)
    scene = glint.Scene(width=32, height=32)
    scene.add_light(glint.DirectionalLight((0, 0, -1)))
    scene.add_mesh(v, f, colors=colors, material=glint.Material(diffuse=(0, 1, 0), specular=0))
    scene.camera = glint.Camera.look_at((0, 0, 3), (0, 0, 0), fov_y=60)
    frame = glint.render(scene)
    top, bottom = frame.color[8, 16], frame.color[23, 16]
    # The material's green is replaced; red at the bottom edge, blue at the top.
    assert top[1] == 0 and bottom[1] == 0
    assert top[2] > 0.7 and top[0] < 0.3 and bottom[0] > 0.7 and bottom[2] < 0.3
    # uint8 colours are the same colours / 255.
    scene8 = glint.Scene(width=32, height=32)
    scene8.add_light(glint.DirectionalLight((0, 0, -1)))
    scene8.add_mesh(v, f, colors=(colors * 255).astype(np.uint8), material=glint.Material(diffuse=(0, 1, 0)))
    scene8.camera = scene.camera
    assert np.array_equal(glint.render(scene8).rgba, frame.rgba)


def test_thread_count():
    assert glint.thread_count() >= 1


def test_threads_argument_and_set_threads(scene):
    default = glint.thread_count()
    reference = glint.render(scene, aovs="all")
    try:
        for threads in (1, 3):
            # Per call...
            frame = glint.render(scene, aovs="all", threads=threads)
            assert np.array_equal(frame.rgba, reference.rgba)
            assert all(np.array_equal(frame.aov(n), reference.aov(n)) for n in ALL)
            views = glint.render_views(scene, [scene.camera, scene.camera], threads=threads)
            assert all(np.array_equal(v.rgba, reference.rgba) for v in views)
            # ...and as the default of calls that give none.
            glint.set_threads(threads)
            assert glint.thread_count() == threads
            assert np.array_equal(glint.render(scene).rgba, reference.rgba)
        for wrong in (-1, 1025):
            with pytest.raises(ValueError, match=rf"threads: must be from 1 to 1024 .*got {wrong}"):
                glint.render(scene, threads=wrong)
            with pytest.raises(ValueError, match="threads: must be from 1 to 1024"):
                glint.set_threads(wrong)
        assert glint.thread_count() == 3
    finally:
        glint.set_threads(None)
    assert glint.thread_count() == default
    glint.set_threads(2)
    glint.set_threads(0)
    assert glint.thread_count() == default


def test_asarray_gives_the_rgba_array(scene):
    frame = glint.render(scene)
    array = np.asarray(frame)
    assert array.shape == (36, 48, 4) and array.dtype == np.float32
    assert np.shares_memory(array, frame.rgba)
    assert np.array_equal(np.array(frame), frame.rgba) and not np.shares_memory(np.array(frame), frame.rgba)
    wide = np.asarray(frame, dtype=np.float64)
    assert wide.dtype == np.float64 and np.array_equal(wide, frame.rgba)
    if int(np.__version__.split(".")[0]) >= 2:
        with pytest.raises(ValueError):
            np.asarray(frame, dtype=np.float64, copy=False)

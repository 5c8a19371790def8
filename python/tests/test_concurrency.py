"""Threads, the GIL, multiprocessing (fork and spawn), and memory over many renders."""

from __future__ import annotations

import multiprocessing
import sys
import threading
import time

import numpy as np
import pytest

import glint
from conftest import rss_bytes, small_scene

import _mp_workers


def views(count):
    return glint.orbit_cameras((0, 0.4, 0), 4.0, count, elevation=20)


def test_four_threads_give_the_same_images_as_one(scene):
    cameras = views(8)
    expected = [glint.render(scene, c, aovs=("depth", "object_id")) for c in cameras]
    results = {}
    errors = []
    barrier = threading.Barrier(4)

    def worker(k):
        try:
            barrier.wait()
            for round_ in range(3):
                for i, camera in enumerate(cameras):
                    frame = glint.render(scene, camera, aovs=("depth", "object_id"))
                    results[(k, round_, i)] = frame
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(results) == 4 * 3 * len(cameras)
    for (k, round_, i), frame in results.items():
        assert np.array_equal(frame.rgba, expected[i].rgba), (k, round_, i)
        assert np.array_equal(frame.depth, expected[i].depth)
        assert np.array_equal(frame.object_id, expected[i].object_id)


def test_threads_may_build_scenes_while_others_render():
    base = small_scene(32, 24)
    expected = glint.render(base).rgba
    errors = []

    def renderer():
        try:
            for _ in range(20):
                assert np.array_equal(glint.render(base).rgba, expected)
        except Exception as e:  # pragma: no cover
            errors.append(e)

    def builder():
        try:
            for i in range(20):
                s = small_scene(16, 16)
                s.add_shape("sphere", radius=0.1 + i * 0.01)
                glint.render(s)
        except Exception as e:  # pragma: no cover
            errors.append(e)

    threads = [threading.Thread(target=renderer) for _ in range(2)]
    threads += [threading.Thread(target=builder) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors


def test_mutating_a_scene_while_another_thread_renders_it_is_safe():
    scene = small_scene(64, 48)
    stop = threading.Event()
    errors = []

    def renderer():
        try:
            while not stop.is_set():
                glint.render(scene)
        except Exception as e:  # pragma: no cover
            errors.append(e)

    t = threading.Thread(target=renderer)
    t.start()
    for i in range(30):
        scene.add_shape("cube", size=0.1, transform=glint.transform(translate=(0, 2 + 0.1 * i, 0)))
        scene.add_light(glint.AmbientLight(0.001))
    stop.set()
    t.join()
    assert not errors
    assert len(scene) == 33


def test_the_gil_is_released_while_rendering():
    scene = glint.Scene(samples=4)
    scene.add_shape("sphere", segments=256, rings=128)
    scene.add_light(glint.DirectionalLight((-1, -1, -1)))
    scene.prepare()
    # A render long enough to measure, on any build and machine.
    width, height = 320, 240
    while True:
        start = time.perf_counter()
        glint.render(scene, width=width, height=height)
        alone = time.perf_counter() - start
        if alone > 0.05 or width >= 4096:
            break
        width, height = width * 2, height * 2
    done = threading.Event()
    ticks = 0

    def render():
        glint.render(scene, width=width, height=height)
        done.set()

    t = threading.Thread(target=render)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    # Had the render held the GIL, this thread would not have run during it.
    assert ticks >= 5, (ticks, alone)


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_multiprocessing_workers(scene, method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"{method} is not available here")
    azimuths = [0.0, 90.0, 180.0, 270.0]
    expected = [_mp_workers.render_view(a) for a in azimuths]  # also starts this process's pool before a fork
    context = multiprocessing.get_context(method)
    with context.Pool(2) as pool:
        results = pool.map(_mp_workers.render_view, azimuths, chunksize=1)
    for got, want in zip(results, expected):
        assert np.array_equal(got, want)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_memory_is_flat_over_10000_renders():
    scene = glint.Scene(width=32, height=24)
    scene.add_shape("sphere", radius=0.8, segments=16, rings=8, material="gold")
    scene.add_light(glint.DirectionalLight((-1, -1, -1)))
    camera = glint.Camera.look_at((0, 0, 3), (0, 0, 0))
    for _ in range(500):
        glint.render(scene, camera, aovs=("depth", "normal")).rgba8()
    before = rss_bytes()
    start = time.perf_counter()
    for i in range(10_000):
        frame = glint.render(scene, camera, aovs=("depth", "normal"))
        if i % 1000 == 0:
            frame.rgba8()
            frame._repr_png_()
    elapsed = time.perf_counter() - start
    growth = rss_bytes() - before
    print(f"\n10,000 renders of 32x24: {elapsed / 10_000 * 1e6:.0f} us each, RSS growth {growth / 1e6:.2f} MB")
    # Each frame is ~25 KB; a leak of even one frame per render would be 250 MB.
    assert growth < 8e6, growth

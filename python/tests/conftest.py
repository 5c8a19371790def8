"""Shared fixtures of glint's Python tests."""

from __future__ import annotations

import os
import pathlib
import subprocess

import numpy as np
import pytest

import glint

ROOT = pathlib.Path(__file__).resolve().parents[2]


def small_scene(width: int = 48, height: int = 36) -> glint.Scene:
    """A sphere and a cube on a plane under all four kinds of light."""
    scene = glint.Scene(width=width, height=height, background=(0.1, 0.1, 0.15))
    scene.add_shape("sphere", radius=0.6, segments=24, rings=12, material="red plastic",
                    transform=glint.transform(translate=(-0.6, 0.6, 0)))
    scene.add_shape("cube", size=0.8, material="brass",
                    transform=glint.transform(translate=(0.7, 0.4, 0), rotate=(0, 30, 0)))
    scene.add_shape("plane", size=4, material="white plastic")
    scene.add_light(glint.AmbientLight((0.1, 0.1, 0.1)))
    scene.add_light(glint.DirectionalLight((-1, -1, -1), (0.6, 0.6, 0.7)))
    scene.add_light(glint.PointLight((2, 2, 2), (0.5, 0.4, 0.3), attenuation=(1, 0, 0.05)))
    scene.add_light(glint.SpotLight((0, 3, 0), (0, -1, 0), cutoff=25, exponent=4))
    scene.camera = glint.Camera.look_at((0, 1.5, 4), (0, 0.4, 0), fov_y=40)
    return scene


@pytest.fixture
def scene() -> glint.Scene:
    return small_scene()


def cli_path() -> pathlib.Path:
    """The glint binary: $GLINT_CLI, else target/debug or target/release (built if missing)."""
    env = os.environ.get("GLINT_CLI")
    if env and pathlib.Path(env).exists():
        return pathlib.Path(env)
    for profile in ("debug", "release"):
        candidate = ROOT / "target" / profile / "glint"
        if candidate.exists():
            return candidate
    subprocess.run(["cargo", "build", "--quiet", "-p", "glint-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "glint"


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    return cli_path()


def rss_bytes() -> int:
    """The resident set size of this process (Linux)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE")


def covered_centroid(frame: glint.Frame) -> np.ndarray:
    """(x, y) centroid, in glint pixel coordinates, of the covered pixels."""
    alpha = frame.alpha
    ys, xs = np.nonzero(alpha > 0)
    assert len(xs) > 0, "nothing was drawn"
    w = alpha[ys, xs]
    return np.array([np.sum((xs + 0.5) * w) / w.sum(), np.sum((ys + 0.5) * w) / w.sum()])

"""Worker functions for the multiprocessing tests (importable by spawned children)."""

from __future__ import annotations

import numpy as np

import glint
from conftest import small_scene


def render_view(azimuth: float) -> np.ndarray:
    scene = small_scene(32, 24)
    camera = glint.orbit_cameras((0, 0.4, 0), 4.0, 1, elevation=20, start=azimuth)[0]
    return glint.render(scene, camera, aovs=("depth",)).rgba.copy()

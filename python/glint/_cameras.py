"""Camera helpers written in Python on top of ``glint.Camera``."""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from ._glint import Camera, Mesh, Scene

Vector = Sequence[float]
Bounds = Tuple[Vector, Vector]


def _bounds_of(what: Union[Scene, Mesh, Bounds]) -> Tuple[np.ndarray, np.ndarray]:
    bounds: Optional[Bounds]
    if isinstance(what, (Scene, Mesh)):
        bounds = what.bounds()
        if bounds is None:
            raise ValueError("fit_camera: the scene has no vertices to frame")
    else:
        bounds = what
    lo, hi = (np.asarray(b, dtype=np.float64).reshape(3) for b in bounds)
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise ValueError("fit_camera: the bounds are not finite")
    return lo, hi


def _unit(v: Vector, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n == 0.0:
        raise ValueError(f"{name}: must be a finite, non-zero vector")
    return a / n


def fit_camera(
    what: Union[Scene, Mesh, Bounds],
    direction: Vector = (0.0, 0.35, 1.0),
    up: Vector = (0.0, 1.0, 0.0),
    fov_y: float = 45.0,
    margin: float = 1.1,
    width: Optional[int] = None,
    height: Optional[int] = None,
) -> Camera:
    """A perspective look-at camera that frames a scene, a mesh or bounds.

    The camera looks at the centre of the bounding box from ``direction``
    (from the centre towards the eye) and is just far enough away that the
    box's bounding sphere, enlarged by ``margin``, fits the view vertically
    and horizontally. ``width``/``height`` (default: the scene's) set the
    aspect ratio used for the fit; near and far hug the sphere.
    """
    lo, hi = _bounds_of(what)
    centre = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-6) * margin
    if width is None and height is None and isinstance(what, Scene):
        width, height = what.width, what.height
    half = math.radians(fov_y) / 2.0
    if width and height and width < height:
        half = math.atan(math.tan(half) * width / height)
    distance = radius / math.sin(half)
    d = _unit(direction, "direction")
    eye = centre + d * distance
    u = _unit(up, "up")
    if np.linalg.norm(np.cross(u, d)) < 1e-6:
        u = np.array([0.0, 0.0, -1.0]) if abs(d[1]) > 0.5 else np.array([0.0, 1.0, 0.0])
    near = max(distance - 1.05 * radius, distance * 1e-3)
    far = distance + 1.05 * radius
    return Camera.look_at(tuple(eye), tuple(centre), tuple(u), fov_y=fov_y, near=near, far=far)


def orbit_cameras(
    target: Vector,
    radius: float,
    count: int,
    elevation: float = 20.0,
    fov_y: float = 45.0,
    up: Vector = (0.0, 1.0, 0.0),
    start: float = 0.0,
    near: Optional[float] = None,
    far: Optional[float] = None,
    width: Optional[int] = None,
    height: Optional[int] = None,
) -> List[Camera]:
    """``count`` look-at cameras evenly spaced on a circle around ``target``.

    The circle is at ``elevation`` degrees above the plane perpendicular to
    ``up`` (+y by default), at distance ``radius``; the first camera is at
    azimuth ``start`` degrees, measured from +z towards +x. Near and far
    default to ``radius / 100`` and ``radius * 10``.
    """
    if count < 1:
        raise ValueError(f"count: must be at least 1, got {count}")
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius: must be a finite number > 0, got {radius}")
    centre = np.asarray(target, dtype=np.float64).reshape(3)
    u = _unit(up, "up")
    # An orthonormal frame (a, u, b) with a, b spanning the orbit's plane.
    helper = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    a = np.cross(u, helper)
    a /= np.linalg.norm(a)
    b = np.cross(a, u)
    el = math.radians(elevation)
    cameras = []
    for i in range(count):
        az = math.radians(start) + 2.0 * math.pi * i / count
        offset = radius * (math.cos(el) * (math.cos(az) * b + math.sin(az) * a) + math.sin(el) * u)
        cameras.append(
            Camera.look_at(
                tuple(centre + offset),
                tuple(centre),
                tuple(u),
                fov_y=fov_y,
                near=near if near is not None else radius / 100.0,
                far=far if far is not None else radius * 10.0,
                width=width,
                height=height,
            )
        )
    return cameras

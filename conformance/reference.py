"""The OpenGL 2.1 section 2.14.1 lighting equation in float64 NumPy.

Written independently of the GLSL in mesa.py (it shares no code with it), so that
check_shader.py can validate the reference shader against it:

    I = k_e + k_a A_global
        + sum_j att_j spot_j [ k_a A_j + B_j ( k_d D_j (N.L_j) + k_s S_j (N.H_j)+^n_s ) ]

evaluated per colour channel in eye space, then clamped to [0, 1]:

- directional light (w = 0): L = normalize(position.xyz), att = spot = 1;
- point light: L = normalize(P_light - P), att = 1 / (a + b r + c r^2);
- spot light: as point, spot = (-L . S)^e when -L . S >= cos(cutoff), else the
  whole light (its ambient term included) is dropped;
- B_j = 1 when N.L_j > 0, else 0;
- H_j = normalize(L_j + V), V = normalize(-P) (local viewer) or (0, 0, 1);
  the Phong model uses (R.V) with R = 2 (N.L) N - L instead of (N.H);
- two-sided lighting reverses N on back faces; x^0 = 1 (also for x = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scene import Material, Scene, SceneError


@dataclass(frozen=True)
class EyeLight:
    """A light with its position and spot axis in eye space (float64)."""

    position: np.ndarray  # (4,), w = 0 directional
    ambient: np.ndarray
    diffuse: np.ndarray
    specular: np.ndarray
    spot_direction: np.ndarray  # unit
    spot_cutoff: float  # degrees; 180: not a spot
    spot_exponent: float
    attenuation: np.ndarray  # constant, linear, quadratic


def eye_lights(scene: Scene) -> list[EyeLight]:
    """The scene's lights moved from world to eye space by the view matrix
    (what OpenGL does to glLightfv positions under the view modelview)."""
    view = scene.view_from_world()
    out = []
    for light in scene.lights:
        if light.is_area:
            raise SceneError(f"a {light.kind} light: OpenGL has no area lights (the Mitsuba suite compares them)")
        axis = view[:3, :3] @ np.asarray(light.spot_direction, dtype=np.float64)
        out.append(
            EyeLight(
                position=view @ np.asarray(light.position, dtype=np.float64),
                ambient=np.asarray(light.ambient, dtype=np.float64),
                diffuse=np.asarray(light.diffuse, dtype=np.float64),
                specular=np.asarray(light.specular, dtype=np.float64),
                spot_direction=axis / np.linalg.norm(axis),
                spot_cutoff=float(light.spot_cutoff),
                spot_exponent=float(light.spot_exponent),
                attenuation=np.asarray(light.attenuation, dtype=np.float64),
            )
        )
    return out


def _power(x: np.ndarray, n: float) -> np.ndarray:
    """x^n for x >= 0, with 0^0 = 1."""
    if n == 0.0:
        return np.ones_like(x)
    return np.power(np.maximum(x, 0.0), n)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def shade(
    position: np.ndarray,
    normal: np.ndarray,
    front_facing: np.ndarray,
    material: Material,
    lights: list[EyeLight],
    global_ambient,
    *,
    model: str = "blinn-phong",
    local_viewer: bool = True,
    two_sided: bool = False,
    clamp: bool = True,
) -> np.ndarray:
    """The colour (K x 3, float64) at K eye-space points with normals `normal`
    (need not be unit) on front- or back-facing triangles."""
    p = np.asarray(position, dtype=np.float64).reshape(-1, 3)
    n = _unit(np.asarray(normal, dtype=np.float64).reshape(-1, 3))
    front = np.asarray(front_facing, dtype=bool).reshape(-1)
    if two_sided:
        n = np.where(front[:, None], n, -n)
    v = _unit(-p) if local_viewer else np.broadcast_to([0.0, 0.0, 1.0], p.shape)
    ke, ka, kd, ks = (
        np.asarray(x, dtype=np.float64)
        for x in (material.emission, material.ambient, material.diffuse, material.specular)
    )
    if model == "lambert":
        ks = np.zeros(3)
    color = np.broadcast_to(ke + ka * np.asarray(global_ambient, dtype=np.float64), p.shape).copy()
    for light in lights:
        w = light.position[3]
        if w == 0.0:
            to_light = np.broadcast_to(light.position[:3] / np.linalg.norm(light.position[:3]), p.shape)
            factor = np.ones(len(p))
        else:
            d = light.position[:3] / w - p
            r = np.linalg.norm(d, axis=1)
            to_light = d / r[:, None]
            a, b, c = light.attenuation
            factor = 1.0 / (a + b * r + c * r * r)
            if light.spot_cutoff != 180.0:
                cos_angle = -(to_light @ light.spot_direction)
                inside = cos_angle >= np.cos(np.radians(light.spot_cutoff))
                factor = np.where(inside, factor * _power(cos_angle, light.spot_exponent), 0.0)
        n_dot_l = np.sum(n * to_light, axis=1)
        lit = n_dot_l > 0.0  # B_j
        if model == "phong":
            reflected = 2.0 * n_dot_l[:, None] * n - to_light
            s = np.sum(reflected * v, axis=1)
        else:
            h = to_light + v
            length = np.linalg.norm(h, axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                s = np.where(length > 0.0, np.sum(n * h, axis=1) / length, 0.0)
        spec = _power(np.maximum(s, 0.0), material.shininess)
        term = ka * light.ambient + np.where(
            lit[:, None], kd * light.diffuse * n_dot_l[:, None] + ks * light.specular * spec[:, None], 0.0
        )
        color += factor[:, None] * term
    return np.clip(color, 0.0, 1.0) if clamp else color

"""Validate the reference Phong shader (mesa.py) against float64 NumPy.

    python conformance/check_shader.py

For each case a scene is rendered with the GLSL per-pixel path and, at a few
hundred pixels, the colour is compared with `reference.shade` evaluated in
float64 at

1. the analytic surface point: the pixel centre's eye ray intersected in
   float64 with the analytic sphere or plane (the sphere is tessellated finely
   enough, about a million triangles, that the interpolated normal is within
   about 1e-5 rad of the true one), and
2. the shader's own interpolated eye-space position and normal (written to
   extra float targets), which isolates the equation from the tessellation.

Both must agree with Mesa to better than 1e-3 on every channel.

Then the fixed-function set-up (light positions and spot axes given under the
view matrix, attenuation, cutoffs, global ambient, viewer, two-sided) is
checked against the validated shader: the same scenes drawn with Gouraud
shading of the same fine meshes must agree with the per-pixel result to within
the interpolation error (FF_TOLERANCE) at the sampled pixels. Pixels within
a hair of a discontinuity of the equation (B's N.L = 0, a spot cone's edge) or
near the silhouette are not sampled: there a 1e-6 difference in position
legitimately flips the result.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from mesa import context, render_mesa  # noqa: E402
from meshes import face_normals, plane, unshared, uv_sphere  # noqa: E402
from reference import eye_lights, shade  # noqa: E402
from scene import SceneError, parse_scene  # noqa: E402

TOLERANCE = 1e-3
FF_TOLERANCE = 1e-3
SAMPLES = 300
SIZE = 256

MATERIAL = {
    "emission": [0.02, 0.01, 0.0],
    "ambient": [0.3, 0.2, 0.25],
    "diffuse": [0.6, 0.5, 0.4],
    "specular": [0.7, 0.6, 0.8],
    "shininess": 40.0,
}

LIGHTS = [
    {"type": "ambient", "color": [0.08, 0.08, 0.1]},
    {
        "type": "directional",
        "direction": [-1.0, -0.4, -0.6],
        "ambient": [0.05, 0.02, 0.0],
        "diffuse": [0.6, 0.6, 0.5],
        "specular": [0.5, 0.5, 0.5],
    },
    {
        "type": "point",
        "position": [2.0, 1.5, 2.0],
        "attenuation": [1.0, 0.1, 0.05],
        "ambient": [0.02, 0.05, 0.02],
        "color": [0.9, 0.7, 0.4],
    },
    {
        "type": "spot",
        "position": [-0.3, 3.0, 1.5],
        "direction": [0.1, -1.0, -0.5],
        "cutoff": 18.0,
        "exponent": 6.0,
        "attenuation": [0.8, 0.05, 0.0],
        "ambient": [0.1, 0.0, 0.1],
        "color": [0.3, 0.6, 1.0],
    },
]

TWELVE_LIGHTS = [{"type": "ambient", "color": [0.05, 0.05, 0.05]}] + [
    {
        "type": "point",
        "position": [2.5 * math.cos(k * math.pi / 6), 1.0 + 0.8 * math.sin(k), 2.5 * math.sin(k * math.pi / 6)],
        "attenuation": [1.0, 0.0, 0.08],
        "color": [0.2 + 0.15 * (k % 3), 0.2 + 0.1 * (k % 4), 0.5 - 0.03 * k],
        "ambient": [0.01, 0.01, 0.01],
    }
    for k in range(12)
]


def scene_doc(shading: dict, lights: list, camera: dict, obj: dict) -> dict:
    return {
        "image": {"width": SIZE, "height": SIZE, "background": [0.0, 0.0, 0.0]},
        "shading": {"interpolation": "phong", **shading},
        "camera": {"fov_y": 40.0, "near": 0.5, "far": 20.0, **camera},
        "lights": lights,
        "materials": {"probe": MATERIAL},
        "objects": [{"material": "probe", **obj}],
    }


SPHERE_CENTRE = np.array([0.2, -0.1, 0.0])
PLANE_ROTATE = [70.0, 20.0, 10.0]

CASES = [
    (
        "sphere, Blinn, local viewer, directional + point + spot",
        scene_doc(
            {"model": "blinn-phong", "local_viewer": True},
            LIGHTS,
            {"eye": [0.5, 0.8, 3.5]},
            {"mesh": "sphere", "translate": SPHERE_CENTRE.tolist()},
        ),
        "sphere",
    ),
    (
        "sphere, Phong (R.V), infinite viewer",
        scene_doc(
            {"model": "phong", "local_viewer": False},
            LIGHTS,
            {"eye": [-0.8, 0.4, 3.4]},
            {"mesh": "sphere", "translate": SPHERE_CENTRE.tolist()},
        ),
        "sphere",
    ),
    (
        "sphere, 12 point lights (more than GL_MAX_LIGHTS)",
        scene_doc(
            {"model": "blinn-phong", "local_viewer": True},
            TWELVE_LIGHTS,
            {"eye": [0.3, 1.2, 3.3]},
            {"mesh": "sphere", "translate": SPHERE_CENTRE.tolist()},
        ),
        "sphere",
    ),
    (
        "plane seen from behind, two-sided, no culling",
        scene_doc(
            {"model": "blinn-phong", "local_viewer": True, "two_sided": True, "cull": "none"},
            LIGHTS[:1]
            + [
                {
                    "type": "point",
                    "position": [0.5, -1.0, -1.5],
                    "color": [1.0, 0.9, 0.8],
                    "attenuation": [1.0, 0.0, 0.1],
                },
                LIGHTS[3],
            ],
            {"eye": [0.3, -0.6, -3.0]},
            {"mesh": "plane", "rotate": PLANE_ROTATE},
        ),
        "plane",
    ),
]


def pixel_rays(sc) -> np.ndarray:
    """Unnormalized eye-space directions through the pixel centres, row 0 at
    the top (glint's layout), for a perspective camera."""
    h, w = sc.height, sc.width
    t = math.tan(math.radians(sc.fov_y) / 2.0)
    x = (2.0 * (np.arange(w) + 0.5) / w - 1.0) * t * (w / h)
    y = (2.0 * ((h - 1 - np.arange(h)) + 0.5) / h - 1.0) * t
    xx, yy = np.meshgrid(x, y)
    return np.stack([xx, yy, -np.ones_like(xx)], axis=-1)


def analytic_surface(sc, kind: str):
    """Eye-space hit point, unit normal and a validity mask per pixel."""
    rays = pixel_rays(sc)
    view = sc.view_from_world()
    if kind == "sphere":
        c = (view @ np.append(SPHERE_CENTRE, 1.0))[:3]
        a = np.sum(rays * rays, axis=-1)
        b = np.sum(rays * c, axis=-1)
        disc = b * b - a * (c @ c - 1.0)
        t = (b - np.sqrt(np.maximum(disc, 0.0))) / a
        p = rays * t[..., None]
        n = p - c
        ok = disc > 0.0
    else:
        m = sc.objects[0].world_from_object
        n_world = np.linalg.inv(m[:3, :3]).T @ np.array([0.0, 1.0, 0.0])
        n = np.broadcast_to(view[:3, :3] @ (n_world / np.linalg.norm(n_world)), rays.shape)
        p0 = (view @ m @ np.array([0.0, 0.0, 0.0, 1.0]))[:3]
        t = (n[0, 0] @ p0) / np.sum(rays * n, axis=-1)
        p = rays * t[..., None]
        ok = t > 0.0
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return p, n, ok


def away_from_discontinuities(sc, lights, p, n, front, margin=2e-3) -> np.ndarray:
    """Pixels where no light's N.L or spot test is within `margin` of its threshold."""
    nn = np.where((front[..., None] | (not sc.two_sided)), n, -n)
    ok = np.ones(p.shape[:-1], dtype=bool)
    for light in lights:
        if light.position[3] == 0.0:
            to_light = light.position[:3] / np.linalg.norm(light.position[:3])
            ok &= np.abs(nn @ to_light) > margin
        else:
            d = light.position[:3] - p
            to_light = d / np.linalg.norm(d, axis=-1, keepdims=True)
            ok &= np.abs(np.sum(nn * to_light, axis=-1)) > margin
            if light.spot_cutoff != 180.0:
                ok &= np.abs(-(to_light @ light.spot_direction) - math.cos(math.radians(light.spot_cutoff))) > margin
    return ok


_MESHES: dict = {}


def mesh(kind: str, fine: bool = False):
    """The sphere (about a million triangles) or the plane (2 triangles, or
    2 x 256^2 for Gouraud)."""
    key = (kind, fine)
    if key not in _MESHES:
        _MESHES[key] = uv_sphere(1.0, 1024, 512) if kind == "sphere" else plane(4.0, 256 if fine else 1)
    return _MESHES[key]


def sample_pixels(sc, out, kind, rng, margin=2e-3, below_clamp=None):
    """Up to SAMPLES pixel indices (ys, xs) safe to compare, and the analytic
    eye-space geometry (p, n, front) of the whole picture. With `below_clamp`,
    only pixels whose unclamped colour stays below it on every channel."""
    lights = eye_lights(sc)
    p, n, hit = analytic_surface(sc, kind)
    v = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    facing = np.sum(n * v, axis=-1)
    front = facing > 0.0
    candidates = out["covered"] & hit & (np.abs(facing) > 0.25)
    candidates &= away_from_discontinuities(sc, lights, p, n, front, margin)
    if below_clamp is not None:
        ys, xs = np.nonzero(candidates)
        unclamped = shade(
            p[ys, xs],
            n[ys, xs],
            front[ys, xs],
            sc.objects[0].material,
            lights,
            sc.global_ambient,
            model=sc.model,
            local_viewer=sc.local_viewer,
            two_sided=sc.two_sided,
            clamp=False,
        )
        candidates[ys, xs] = unclamped.max(axis=1) < below_clamp
    if "eye_position" in out:  # the same margin around the shader's own geometry
        candidates &= away_from_discontinuities(sc, lights, out["eye_position"], out["eye_normal"], out["front_facing"])
    ys, xs = np.nonzero(candidates)
    pick = rng.choice(len(ys), size=min(SAMPLES, len(ys)), replace=False)
    return ys[pick], xs[pick], p, n, front


def run_fixed_function(title: str, doc: dict, kind: str, rng: np.random.Generator) -> bool:
    """Gouraud (fixed function) against the shader on a fine mesh. Both are
    smooth away from the equation's discontinuities and from the clamp (OpenGL
    clamps vertex colours before interpolating them, a kink that Gouraud
    smears over a triangle), so the sample keeps clear of both."""
    doc = {**doc, "shading": {**doc["shading"], "interpolation": "gouraud", "model": "blinn-phong"}}
    phong_doc = {**doc, "shading": {**doc["shading"], "interpolation": "phong"}}
    fine = {kind: mesh(kind, fine=True)}
    sc, sc_phong = parse_scene(doc, fine), parse_scene(phong_doc, fine)
    gouraud, phong = render_mesa(sc), render_mesa(sc_phong)
    ys, xs, *_ = sample_pixels(sc, phong, kind, rng, margin=1e-2, below_clamp=0.95)
    err = float(np.abs(gouraud["color"][ys, xs, :3] - phong["color"][ys, xs, :3]).max())
    both = gouraud["covered"] & phong["covered"]
    union = gouraud["covered"] | phong["covered"]
    ok = err < FF_TOLERANCE and len(ys) >= SAMPLES // 2 and int(both.sum()) == int(union.sum())
    print(
        f"{'PASS' if ok else 'FAIL'}  fixed function = shader: {title} "
        f"(as Gouraud and Blinn, {sc.objects[0].mesh.triangle_count} triangles)"
    )
    print(
        f"      max |Gouraud - Phong| at {len(ys)} pixels = {err:.2e} (tolerance {FF_TOLERANCE:g}); "
        f"coverage identical: {int(both.sum()) == int(union.sum())}"
    )
    return ok


def run_flat(rng: np.random.Generator) -> bool:
    """GL_FLAT on a sphere of unshared vertices carrying face normals, under
    directional lights and the infinite viewer: each pixel must have the
    f64 colour of its triangle's face normal (the position does not matter)."""
    lights = [LIGHTS[0], LIGHTS[1], {"type": "directional", "direction": [0.8, -0.2, -0.5], "color": [0.4, 0.3, 0.6]}]
    doc = scene_doc(
        {"model": "blinn-phong", "local_viewer": False, "interpolation": "flat"},
        lights,
        {"eye": [0.5, 0.8, 3.5]},
        {"mesh": "sphere", "translate": SPHERE_CENTRE.tolist(), "rotate": [10, 20, 30]},
    )
    faceted = unshared(uv_sphere(1.0, 48, 24))
    sc = parse_scene(doc, {"sphere": faceted})
    out = render_mesa(sc)
    ys, xs = np.nonzero(out["covered"])
    pick = rng.choice(len(ys), size=min(SAMPLES, len(ys)), replace=False)
    ys, xs = ys[pick], xs[pick]
    tri = out["triangle_id"][ys, xs]
    m = sc.view_from_world() @ sc.objects[0].world_from_object
    normal_eye = (np.linalg.inv(m[:3, :3]).T @ face_normals(faceted)[tri].T).T
    want = shade(
        np.zeros((len(tri), 3)),
        normal_eye,
        np.ones(len(tri), dtype=bool),
        sc.objects[0].material,
        eye_lights(sc),
        sc.global_ambient,
        model="blinn-phong",
        local_viewer=False,
    )
    err = float(np.abs(out["color"][ys, xs, :3] - want).max())
    ok = err < TOLERANCE and bool(np.all(tri >= 0))
    print(f"{'PASS' if ok else 'FAIL'}  GL_FLAT = f64 face-normal colour ({faceted.triangle_count} unshared triangles)")
    print(f"      max |Mesa - f64(face normal)| at {len(ys)} pixels = {err:.2e} (tolerance {TOLERANCE:g})")
    return ok


def run_shininess_zero() -> bool:
    """Shininess 0, where x^0 = 1 (also for x = 0, as OpenGL's LIT defines).

    A plane seen from below (its back face, one-sided, culling off) under a
    grazing directional light from above, the infinite viewer: N.L > 0 and
    N.H < 0 everywhere, so the specular term is k_s S (N.H)+^0 = k_s S. The
    colour is the same at every pixel; fixed function (Gouraud) and the shader
    must both give the float64 value. Then the case the reference refuses:
    fixed function with shininess 0 and an attenuated light (Mesa's shortcut
    for shininess 0 computes k_s S (N.L)^(N.L) there).
    """
    doc = {
        "image": {"width": 64, "height": 48},
        "shading": {"local_viewer": False, "cull": "none"},
        "camera": {"eye": [0.0, -2.0, 3.0], "fov_y": 30.0, "near": 0.5, "far": 20.0},
        "lights": [
            {"type": "ambient", "color": [0.1, 0.1, 0.1]},
            {"type": "directional", "direction": [0.0, -0.2, -1.0], "diffuse": [0.3, 0.3, 0.3], "specular": [0.5] * 3},
        ],
        "objects": [
            {
                "mesh": "plane",
                "material": {"ambient": [0.3] * 3, "diffuse": [0.5] * 3, "specular": [0.9, 0.8, 0.7], "shininess": 0},
            }
        ],
    }
    ok = True
    for interpolation in ("gouraud", "phong"):
        case = {**doc, "shading": {**doc["shading"], "interpolation": interpolation}}
        sc = parse_scene(case, {"plane": mesh("plane")})
        out = render_mesa(sc)
        covered = out["covered"]
        n_eye = sc.view_from_world()[:3, :3] @ np.array([0.0, 1.0, 0.0])
        ys, xs = np.nonzero(covered)
        want = shade(
            out["surface_position"][ys, xs],
            np.broadcast_to(n_eye, (len(ys), 3)),
            np.zeros(len(ys), dtype=bool),
            sc.objects[0].material,
            eye_lights(sc),
            sc.global_ambient,
            local_viewer=False,
        )
        err = float(np.abs(out["color"][ys, xs, :3] - want).max())
        passed = err < TOLERANCE and len(ys) > 1000 and float(want[:, 0].min()) > 0.5
        ok &= passed
        verdict = "PASS" if passed else "FAIL"
        print(f"{verdict}  shininess 0 where N.H < 0 < N.L ({interpolation}): k_s S (N.H)+^0 = k_s S")
        print(f"      max |Mesa - f64| at {len(ys)} pixels = {err:.2e} (tolerance {TOLERANCE:g})")
    attenuated = {
        **doc,
        "shading": {**doc["shading"], "interpolation": "gouraud"},
        "lights": [{"type": "point", "position": [0.0, 2.0, 0.0], "attenuation": [1.0, 0.0, 0.1]}],
    }
    try:
        render_mesa(attenuated, {"plane": mesh("plane")})
        refused = False
    except SceneError:
        refused = True
    print(f"{'PASS' if refused else 'FAIL'}  fixed function refuses shininess 0 with an attenuated light")
    return ok and refused


def run_case(title: str, doc: dict, kind: str, rng: np.random.Generator) -> bool:
    sc = parse_scene(doc, {kind: mesh(kind)})
    t0 = time.perf_counter()
    out = render_mesa(sc, geometry_outputs=True)
    ms = (time.perf_counter() - t0) * 1e3
    lights = eye_lights(sc)
    covered = out["covered"]
    ys, xs, p, n, front = sample_pixels(sc, out, kind, rng)
    mesa_rgb = out["color"][ys, xs, :3].astype(np.float64)
    args = dict(model=sc.model, local_viewer=sc.local_viewer, two_sided=sc.two_sided)
    material = sc.objects[0].material
    want_analytic = shade(p[ys, xs], n[ys, xs], front[ys, xs], material, lights, sc.global_ambient, **args)
    want_interp = shade(
        out["eye_position"][ys, xs],
        out["eye_normal"][ys, xs],
        out["front_facing"][ys, xs],
        material,
        lights,
        sc.global_ambient,
        **args,
    )
    err_analytic = float(np.abs(mesa_rgb - want_analytic).max())
    err_interp = float(np.abs(mesa_rgb - want_interp).max())
    geometry_p = float(np.abs(out["eye_position"][ys, xs] - p[ys, xs]).max())
    geometry_n = float(np.abs(out["eye_normal"][ys, xs] - n[ys, xs]).max())
    facing_agrees = bool(np.all(out["front_facing"][ys, xs] == front[ys, xs]))
    # How much the sample exercises: the unclamped specular and spot terms.
    spec_only = shade(p[ys, xs], n[ys, xs], front[ys, xs], material, lights, sc.global_ambient, clamp=False, **args)
    no_spec = shade(
        p[ys, xs],
        n[ys, xs],
        front[ys, xs],
        type(material)(material.emission, material.ambient, material.diffuse, (0.0, 0.0, 0.0), material.shininess),
        lights,
        sc.global_ambient,
        clamp=False,
        **args,
    )
    specular_max = float((spec_only - no_spec).max())
    saturated = int(np.count_nonzero(np.any(spec_only > 1.0, axis=1)))
    in_cone = []
    for light in lights:
        if light.spot_cutoff != 180.0:
            d = light.position[:3] - p[ys, xs]
            cos_angle = -np.sum(d * light.spot_direction, axis=1) / np.linalg.norm(d, axis=1)
            in_cone.append(int(np.count_nonzero(cos_angle >= math.cos(math.radians(light.spot_cutoff)))))
    ok = err_analytic < TOLERANCE and err_interp < TOLERANCE and facing_agrees and len(ys) >= SAMPLES // 2
    print(f"{'PASS' if ok else 'FAIL'}  {title}")
    print(
        f"      {sc.objects[0].mesh.triangle_count} triangles, {len(sc.lights)} lights, {len(ys)} pixels sampled "
        f"of {int(covered.sum())} covered, render {ms:.0f} ms"
    )
    print(
        f"      max |Mesa - f64(analytic surface)| = {err_analytic:.2e}   "
        f"max |Mesa - f64(shader's interpolated P, N)| = {err_interp:.2e}   (tolerance {TOLERANCE:g})"
    )
    print(
        f"      interpolated vs analytic: position {geometry_p:.1e}, normal {geometry_n:.1e}; facing agrees: "
        f"{facing_agrees}"
    )
    print(
        f"      sample: max specular term {specular_max:.3f}, {saturated} pixels clamp, "
        f"inside spot cones: {in_cone or 'no spots'}"
    )
    return ok


def main() -> int:
    ctx = context()
    print(f"Mesa context: {ctx.backend}, {ctx.renderer}, OpenGL {ctx.version}")
    rng = np.random.default_rng(2014)
    results = [run_case(title, doc, kind, rng) for title, doc, kind in CASES]
    for title, doc, kind in CASES:
        if len([x for x in doc["lights"] if x["type"] != "ambient"]) <= context().max_lights:
            results.append(run_fixed_function(title, doc, kind, rng))
        else:  # fixed function must refuse it rather than drop lights
            gouraud = {**doc, "shading": {**doc["shading"], "interpolation": "gouraud", "model": "blinn-phong"}}
            try:
                render_mesa(gouraud, {kind: mesh(kind)})
                refused = False
            except SceneError:
                refused = True
            print(f"{'PASS' if refused else 'FAIL'}  fixed function refuses {title}")
            results.append(refused)
    results.append(run_flat(rng))
    results.append(run_shininess_zero())
    print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())

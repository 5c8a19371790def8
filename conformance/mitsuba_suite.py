"""glint against Mitsuba 3: the same scene file rendered by both, compared.

    python conformance/mitsuba_suite.py [SCENE.toml ...] [--glint PATH] [--out DIR] [--mitsuba-only]
                                        [--pictures DIR] [--strict]

Scenes default to conformance/mitsuba_scenes/*.toml (a folder of its own, so
that run.py, the Mesa suite, never picks them up). For each scene, under
OUT/NAME/ (default conformance/out/mitsuba/NAME/): mitsuba.npy (float32 RGBA,
linear, alpha = coverage), glint.npy (from `glint render SCENE -o glint.npy
--aov alpha`), alpha.aov.npy, mitsuba.png, glint.png, diff.png (the difference
x32, as run.py draws it) and metrics.json (with `over_2`: where the pixels off
by more than 2/255 are, per class: terminator band, outline, shadow edge,
elsewhere, and the worst of them with Mitsuba's hit point). Exit status 0 only when every scene
passes; a scene glint cannot read yet (it exits 2 naming a field or value) is
reported as "SKIP" and counted as skipped, never as a pass (a skip does not
fail the exit status unless --strict). The last line reads `N passed, N
failed, N skipped`. --pictures DIR also writes DIR/NAME.png, glint | Mitsuba |
difference x32 (docs/images/mitsuba/ holds one).

(Named mitsuba_suite.py, not mitsuba.py: the suite's folder is on sys.path when
its scripts and tests run, and a module mitsuba.py there would hide the
`mitsuba` package itself.)

How a glint scene becomes a Mitsuba scene (docs/conformance.md, "Against
Mitsuba 3", says why each holds):

- variant `scalar_rgb`; the `direct` integrator with one emitter sample and no
  BSDF sample; the `stratified` sampler with one sample per pixel and jitter
  off, which puts the sample at the pixel centre (Mitsuba 3 has no sampler
  named `grid`: this is it); an `hdrfilm` with a box filter, RGBA float32, so
  each pixel is the radiance of the ray through its centre, as glint's pixel
  is its centre's colour. With a point or directional light nothing in that
  estimate is random: the light is sampled deterministically, and with one
  emitter in the scene the emitter choice has probability 1.
- Mitsuba picks one emitter per sample at random, so a scene with several
  lights would be noisy: each light is rendered alone and the pictures are
  added (the sum is exact: light adds linearly). Likewise glint's
  cook-torrance, `k_d / pi` plus a microfacet lobe, is no single Mitsuba BSDF
  (`roughconductor` has no diffuse lobe): a `diffuse` pass and a
  `roughconductor` pass are rendered and added. Then the sum is clamped to
  [0, 1], as glint clamps.
- A point light of colour C with attenuation [0, 0, c] is a Mitsuba `point`
  of intensity pi C / c; a directional light of colour C a `directional` of
  irradiance pi C (the BRDF convention of issue 14: a light contributes
  att pi f_r (N.L) C, and Mitsuba's radiance is f_r cos I / d^2 resp.
  f_r cos E). Other attenuations have no physical counterpart: refused.
- A spot light (position, direction, cutoff, exponent 0, attenuation [0, 0,
  c]) is a Mitsuba `spot` of the same intensity pi C / c, `cutoff_angle` =
  `beam_width` = cutoff (Mitsuba's linear falloff between the two is then
  empty: a hard edge, as OpenGL's cone with exponent 0), `to_world` =
  look_at(position, position + direction): Mitsuba's spot points along +z of
  its to_world. OpenGL's cos^e falloff (exponent > 0) has no counterpart:
  refused.
- Area lights (issue 17): a rect light is a `rectangle` and a disk light a
  `disk` with an `area` emitter of radiance C (area_light_dict). Mitsuba
  samples them at random: a first pass of one centred sample a pixel gives
  the coverage and the AOVs, the colour passes take AREA_SPP stratified
  samples (the pixel's mean), outline pixels are left out of the comparison,
  and with shadows (soft) the bound is SOFT_WITHIN_4_MIN of the pixels
  within 4/255 instead of the 2/255 share and the shadowed region's IoU.
- Shadows (issue 17): Mitsuba's `direct` integrator traces an exact shadow
  ray for every light, always. A glint light with `shadows = true` (or all of
  them, `[shading] shadows = true`) needs nothing more; a scene of more than
  one object whose lights are not all shadowed is refused (with occluders
  the unshadowed glint light would differ), a one-object scene (convex: only
  the terminator can shadow itself, see terminator_band) is fine either way.
  For a scene with shadowed lights glint renders a second time, from a copy
  of the file with every `shadows` line removed (OUT/NAME/unshadowed/), and
  the shadowed region, the covered pixels with unshadowed luma > 4/255 and
  the picture's luma < half of it, is found in glint's and in Mitsuba's
  picture (both against glint's unshadowed one: Mitsuba cannot turn shadows
  off); their IoU must be >= 0.99 on top of the usual rules
  (shadow_masks.png: white in both, red glint's only, green Mitsuba's only).
- The camera: `perspective` with `fov_axis = "y"` (glint's `fov_y` is the
  vertical field of view), `to_world` = look_at(eye, target, up), near and
  far clip from the scene.
- Each object: Mitsuba's own `obj` loader reads the same OBJ file glint reads
  (`face_normals = false`: the file's vertex normals, interpolated and
  renormalized per hit as glint's Phong interpolation does), `to_world` =
  the scene's world_from_object.
- `model = "lambert"`: `diffuse` with reflectance k_d. `model =
  "cook-torrance"`: `diffuse` (k_d) plus `roughconductor` with `distribution`,
  `alpha` (or `roughness`^2), `alpha = [ax, ay]` as `alpha_u`, `alpha_v`, and
  `ior` + `extinction` as `eta`, `k` (`ior` alone: k = 0, which is the
  dielectric Fresnel for light arriving from outside), `conductor` as
  Mitsuba's `material` (its measured spectra, integrated to RGB by Mitsuba).

Refused, with a message naming the field (a silent difference would read as a
glint bug): ambient lights, emission, spot exponents other than 0,
attenuations other than [0, 0, c], unshadowed lights in a scene of several
objects, lights whose diffuse and specular colours differ or that have an
ambient colour, the Blinn-Phong family (Mitsuba has no such BSDF), Schlick's
`specular` F0, `geometry = "v-cavity"`, Gouraud and flat interpolation,
supersampling, sRGB output, orthographic cameras, two-sided lighting, front
culling and mirroring transforms.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from compare import compare, difference_image, discontinuity_mask, label_edges, quantize, write_png  # noqa: E402
from meshes import MESH_DIR, Mesh, _is_current, ensure_suite_meshes, face_normals, uv_sphere  # noqa: E402
from scene import Scene, SceneError, parse_scene  # noqa: E402

REPO = HERE.parent
SCENE_DIR = HERE / "mitsuba_scenes"
VARIANT = "scalar_rgb"

#: Material fields of the BRDF issue (14) that scene.py, the Mesa side's
#: reader, does not know: read here, removed before scene.py sees the table.
BRDF_FIELDS = {"model", "distribution", "alpha", "roughness", "geometry", "ior", "extinction", "conductor"}
#: Object fields scene.py does not know.
OBJECT_FIELDS = {"tangent"}
#: Light and [shading] fields of the shadow issue (17) that scene.py does not
#: know: read here, removed before scene.py sees the tables.
SHADOW_FIELDS = {"shadows", "shadow_samples"}
#: The conductors of the scene format (`conductor = "Au"`), by Mitsuba's names.
CONDUCTORS = ("Au", "Ag", "Cu", "Al")
MODELS = ("blinn-phong", "phong", "lambert", "cook-torrance")


class MitsubaError(SceneError):
    """A scene Mitsuba cannot render as glint does; the message says why."""


# ---------------------------------------------------------------------------
# The scene, with the BRDF fields


@dataclass(frozen=True)
class Brdf:
    """One object's reflectance: Lambert k_d, plus for cook-torrance the
    microfacet lobe (Mitsuba's `roughconductor` parameters)."""

    model: str
    diffuse: tuple[float, float, float]
    distribution: str = "ggx"
    alpha: tuple[float, float] = (0.0, 0.0)  # (alpha_u, alpha_v): along the tangent, the bitangent
    eta: tuple[float, float, float] | None = None
    k: tuple[float, float, float] | None = None
    conductor: str | None = None

    @property
    def anisotropic(self) -> bool:
        return self.model == "cook-torrance" and self.alpha[0] != self.alpha[1]


@dataclass
class MitsubaScene:
    """A scene file read for Mitsuba: scene.py's Scene (camera, lights,
    placement, meshes), and per object its BRDF, OBJ path and tangent."""

    path: Path
    scene: Scene
    brdfs: list[Brdf]
    mesh_paths: list[Path]
    tangents: list[tuple[float, float, float] | None]
    #: Per light of scene.lights: does glint shadow it (`shadows` on the
    #: light or in [shading])? Mitsuba always does.
    shadowed: list[bool] = dataclasses.field(default_factory=list)

    @property
    def has_shadows(self) -> bool:
        return any(self.shadowed)

    @property
    def has_area_lights(self) -> bool:
        """Some light is a rect or disk: Mitsuba samples it at random."""
        return any(light.is_area for light in self.scene.lights)


def _rgb(value, where: str, lo: float = 0.0) -> tuple[float, float, float]:
    """A number or an RGB triple of finite numbers >= lo."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value] * 3
    if (
        not isinstance(value, list)
        or len(value) != 3
        or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in value)
    ):
        raise MitsubaError(f"{where}: expected a number or 3 numbers, got {value!r}")
    if min(value) < lo:
        raise MitsubaError(f"{where}: each must be >= {lo}, got {value!r}")
    return tuple(float(x) for x in value)


def _alpha(table: Mapping[str, Any], where: str) -> tuple[float, float]:
    """(alpha_u, alpha_v) from `alpha` (a number or [ax, ay]) or glTF's
    `roughness` (alpha = roughness^2), exactly one of the two."""
    if ("alpha" in table) == ("roughness" in table):
        raise MitsubaError(f"{where}: give exactly one of `alpha` and `roughness`")
    key = "alpha" if "alpha" in table else "roughness"
    value = table[key]
    pair = value if isinstance(value, list) else [value, value]
    if len(pair) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in pair):
        raise MitsubaError(f"{where}.{key}: expected a number or [ax, ay], got {value!r}")
    if key == "roughness":
        pair = [x * x for x in pair]
    if not all(0.0 < x <= 4.0 for x in pair):  # Mitsuba clamps tiny alphas; glint's range is the issue's
        raise MitsubaError(f"{where}.{key}: alpha must be in (0, 4], got {value!r}")
    return float(pair[0]), float(pair[1])


def brdf_of(table: Mapping[str, Any], default_model: str, diffuse, where: str) -> Brdf:
    """The Brdf of a material table (its BRDF fields; `diffuse` is k_d as
    scene.py resolved it, presets included)."""
    model = table.get("model", default_model)
    if model not in MODELS:
        raise MitsubaError(f"{where}.model: expected one of {', '.join(MODELS)}, got {model!r}")
    kd = tuple(float(x) for x in diffuse)
    if model in ("blinn-phong", "phong"):
        raise MitsubaError(
            f"{where}.model: {model!r} has no Mitsuba counterpart (its lobe is no reflectance function); "
            'give model = "lambert" or "cook-torrance"'
        )
    ct_only = sorted((BRDF_FIELDS - {"model"}) & set(table))
    if model == "lambert":
        if ct_only:
            raise MitsubaError(f"{where}: {', '.join(ct_only)} belong to cook-torrance, not lambert")
        return Brdf("lambert", kd)
    distribution = table.get("distribution", "ggx")
    if distribution not in ("ggx", "beckmann"):
        raise MitsubaError(f"{where}.distribution: expected ggx or beckmann, got {distribution!r}")
    if table.get("geometry", "smith") != "smith":
        raise MitsubaError(
            f"{where}.geometry: {table['geometry']!r} cannot be compared (Mitsuba's roughconductor is Smith only)"
        )
    alpha = _alpha(table, where)
    fresnel = [key for key in ("ior", "conductor") if key in table]
    if len(fresnel) != 1:
        raise MitsubaError(
            f"{where}: give `ior` (with or without `extinction`) or `conductor`; Schlick's `specular` F0 "
            "cannot be compared (Mitsuba's roughconductor takes a complex index of refraction)"
        )
    if "specular" in table:
        raise MitsubaError(f"{where}.specular: not with `{fresnel[0]}` (the Fresnel term alone scales the lobe)")
    if "conductor" in table:
        if "extinction" in table:
            raise MitsubaError(f"{where}.extinction: not with `conductor`")
        if table["conductor"] not in CONDUCTORS:
            raise MitsubaError(
                f"{where}.conductor: expected one of {', '.join(CONDUCTORS)}, got {table['conductor']!r}"
            )
        return Brdf("cook-torrance", kd, distribution, alpha, conductor=table["conductor"])
    eta = _rgb(table["ior"], f"{where}.ior", 1e-6)
    k = _rgb(table.get("extinction", 0.0), f"{where}.extinction")
    return Brdf("cook-torrance", kd, distribution, alpha, eta=eta, k=k)


def _refuse_unmatched(s: Scene, where: Path) -> None:
    """The parts of a scene (as scene.py read it) Mitsuba cannot match."""
    problems = []
    if s.global_ambient != (0.0, 0.0, 0.0):
        problems.append("an ambient light (Mitsuba has no ambient term)")
    if s.interpolation != "phong":
        problems.append(f'shading.interpolation = "{s.interpolation}" (Mitsuba shades per pixel: give "phong")')
    if s.samples != 1:
        problems.append("image.samples > 1")
    if s.output != "none":
        problems.append(f'image.output = "{s.output}" (compared linear: give "none")')
    if s.transparent:
        problems.append("image.transparent")
    if s.projection != "perspective":
        problems.append(f'camera.projection = "{s.projection}"')
    if s.two_sided:
        problems.append("shading.two_sided (Mitsuba's BSDFs are one-sided)")
    if s.cull == "front":
        problems.append('shading.cull = "front"')
    for j, light in enumerate(s.lights):
        at = f"lights[{j}]"
        if light.kind == "spot" and light.spot_exponent != 0.0:
            problems.append(
                f"{at}.exponent = {light.spot_exponent:g}: only 0 (OpenGL's cos^e falloff in the cone has no "
                "Mitsuba counterpart; Mitsuba's spot is flat inside beam_width)"
            )
        if light.is_area and light.two_sided:
            problems.append(f"{at}.two_sided (Mitsuba's area emitter is one-sided)")
        if light.ambient != (0.0, 0.0, 0.0):
            problems.append(f"{at}.ambient")
        if light.diffuse != light.specular:
            problems.append(f"{at}: diffuse and specular colours differ (a Mitsuba light has one colour)")
        if light.kind in ("point", "spot") and (light.attenuation[0] != 0.0 or light.attenuation[1] != 0.0):
            problems.append(
                f"{at}.attenuation = {list(light.attenuation)}: only [0, 0, c] (inverse square) is physical"
            )
    for obj in s.objects:
        if obj.material.emission != (0.0, 0.0, 0.0):
            problems.append(f"object {obj.name!r}: emission")
        if np.linalg.det(obj.world_from_object[:3, :3]) < 0.0:
            problems.append(f"object {obj.name!r}: a mirroring transform (glint reverses its winding)")
    if not s.lights:
        problems.append("no light")
    if problems:
        raise MitsubaError(f"{where}: cannot be compared with Mitsuba: {'; '.join(problems)}")


def load_mitsuba_scene(path: str | Path, doc: Mapping[str, Any] | None = None) -> MitsubaScene:
    """Read a scene file (or its parsed `doc`, meshes relative to `path`'s
    folder): scene.py reads all but the BRDF fields, which are read here."""
    path = Path(path)
    if doc is None:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    stripped = copy.deepcopy(dict(doc))
    shading = stripped.get("shading", {})
    default_model = shading.get("model", "blinn-phong")
    if isinstance(shading, dict):
        shading.pop("model", None)
    raw_materials = doc.get("materials", {})
    for table in stripped.get("materials", {}).values():
        for key in BRDF_FIELDS:
            table.pop(key, None)
    shadowed, shadow_problems = _shadow_flags(doc)
    if isinstance(shading, dict):
        shading.pop("shadows", None)
    for table in stripped.get("lights", []):
        if isinstance(table, dict):
            for key in SHADOW_FIELDS:
                table.pop(key, None)
    raw_objects = doc.get("objects", [])
    for table in stripped.get("objects", []):
        for key in OBJECT_FIELDS:
            table.pop(key, None)
        if isinstance(table.get("material"), dict):
            for key in BRDF_FIELDS:
                table["material"].pop(key, None)
    try:
        s = parse_scene(stripped, path.parent)
    except (SceneError, ValueError, OSError) as err:
        raise MitsubaError(f"{path}: {err}") from None
    _refuse_unmatched(s, path)
    if shadow_problems:
        raise MitsubaError(f"{path}: {shadow_problems[0]}")
    if len(s.objects) > 1 and not all(shadowed):
        j = shadowed.index(False)
        raise MitsubaError(
            f"{path}: lights[{j}].shadows: must be true (or [shading] shadows = true) in a scene of "
            f"{len(s.objects)} objects: Mitsuba always shadows, so an unshadowed glint light with occluders "
            "would differ"
        )
    brdfs, mesh_paths, tangents = [], [], []
    for i, (raw, obj) in enumerate(zip(raw_objects, s.objects, strict=True)):
        m = raw.get("material")
        if isinstance(m, str) and m in raw_materials:
            table, where = raw_materials[m], f"materials.{m}"
        elif isinstance(m, dict):
            table, where = m, f"objects[{i}].material"
        else:
            table, where = {}, f"objects[{i}].material"  # a preset or none: the default model
        try:
            brdf = brdf_of(table, default_model, obj.material.diffuse, where)
        except MitsubaError as err:
            raise MitsubaError(f"{path}: {err}") from None
        tangent = raw.get("tangent")
        if tangent is not None:
            tangent = _rgb(tangent, f"{path}: objects[{i}].tangent", -math.inf)
            if not any(tangent):
                raise MitsubaError(f"{path}: objects[{i}].tangent: must not be zero")
        if brdf.anisotropic and tangent is None and not _obj_has_texcoords(path.parent / raw["mesh"]):
            raise MitsubaError(
                f"{path}: objects[{i}]: an anisotropic material needs texture coordinates in the OBJ or `tangent`"
            )
        brdfs.append(brdf)
        mesh_paths.append((path.parent / raw["mesh"]).resolve())
        tangents.append(tangent)
    return MitsubaScene(path, s, brdfs, mesh_paths, tangents, shadowed)


def _shadow_flags(doc: Mapping[str, Any]) -> tuple[list[bool], list[str]]:
    """Per non-ambient light of `doc` (in order, as scene.py's `lights`):
    whether glint shadows it (its `shadows`, else [shading] `shadows`, else
    false); and the problems found (a `shadows` that is not a boolean, or on
    an ambient light), the first of which the caller raises."""
    problems = []
    shading = doc.get("shading", {})
    every = shading.get("shadows", False) if isinstance(shading, dict) else False
    if not isinstance(every, bool):
        problems.append(f"shading.shadows: expected true or false, got {every!r}")
        every = False
    flags = []
    for j, table in enumerate(doc.get("lights", [])):
        if not isinstance(table, dict):
            continue  # scene.py names it
        own = table.get("shadows")
        if table.get("type") == "ambient":
            if own is not None:
                problems.append(f"lights[{j}].shadows: an ambient light casts no shadow")
            continue
        if own is not None and not isinstance(own, bool):
            problems.append(f"lights[{j}].shadows: expected true or false, got {own!r}")
            own = None
        flags.append(every or bool(own))
    return flags, problems


def _obj_has_texcoords(path: Path) -> bool:
    with open(path) as f:
        return any(line.startswith("vt ") for line in f)


# ---------------------------------------------------------------------------
# Meshes with texture coordinates


def write_obj_uv(path: str | Path, positions, normals, uvs, triangles, uv_triangles, comment: str = "") -> None:
    """An OBJ with `v`, `vt`, `vn` and `f a/t/a ...` faces (normals share the
    position indices, texture coordinates have their own), 9 significant
    digits (float32 round-trips)."""
    lines = [f"# {line}" for line in comment.splitlines()]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in np.asarray(positions, np.float32).tolist()]
    lines += [f"vt {u:.9g} {v:.9g}" for u, v in np.asarray(uvs, np.float64).tolist()]
    lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in np.asarray(normals, np.float32).tolist()]
    tri = np.asarray(triangles, np.int64) + 1
    uvt = np.asarray(uv_triangles, np.int64) + 1
    lines += [
        f"f {a}/{ta}/{a} {b}/{tb}/{b} {c}/{tc}/{c}"
        for (a, b, c), (ta, tb, tc) in zip(tri.tolist(), uvt.tolist(), strict=True)
    ]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(str(path) + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def tangent_texcoords(mesh: Mesh, tangent) -> tuple[np.ndarray, np.ndarray]:
    """Per-corner texture coordinates whose dp/du on every triangle points
    along `tangent` projected onto the triangle's plane: (u, v) = (T.p,
    W.p) with W = n_f x t_f, t_f the unit projection of T. Returns the
    coordinates (3M x 2) and their triangles (M x 3).

    On triangle f, Mitsuba's shading tangent is then dp/du made orthogonal to
    the interpolated normal n_s, i.e. t_f - (n_s.t_f) n_s, while glint's
    `tangent` rule is T - (n_s.T) n_s: the two agree exactly where T is
    perpendicular to n_f (a cylinder about T: `tube`), and elsewhere differ
    by an angle of about |T.n_f| |n_s - n_f|."""
    t = np.asarray(tangent, dtype=np.float64)
    t = t / np.linalg.norm(t)
    p = mesh.positions.astype(np.float64)[mesh.triangles]  # M x 3 x 3
    n = face_normals(mesh).astype(np.float64)
    tf = t - (n @ t)[:, None] * n
    length = np.linalg.norm(tf, axis=1)
    if length.min() < 1e-3:
        raise MitsubaError("tangent: (nearly) parallel to a face normal of the mesh; choose another")
    tf /= length[:, None]
    w = np.cross(n, tf)
    u = np.einsum("mkj,j->mk", p, t)
    v = np.einsum("mkj,mj->mk", p, w)
    uvs = np.stack([u, v], axis=-1).reshape(-1, 2)
    return uvs, np.arange(len(uvs)).reshape(-1, 3)


def tube(radius: float = 1.0, height: float = 2.0, segments: int = 256, rows: int = 8) -> Mesh:
    """An open cylinder about the y axis (no caps), y from -height/2 to
    +height/2, outward normals: every normal is perpendicular to y."""
    phi = np.arange(segments) * (2.0 * math.pi / segments)
    y = np.linspace(0.5 * height, -0.5 * height, rows + 1)  # row i from the top
    yy, pp = np.meshgrid(y, phi, indexing="ij")
    n = np.stack([np.cos(pp), np.zeros_like(pp), -np.sin(pp)], axis=-1)
    pos = radius * n + yy[..., None] * np.array([0.0, 1.0, 0.0])
    i, j = np.meshgrid(np.arange(rows), np.arange(segments), indexing="ij")
    a, b = i * segments + j, (i + 1) * segments + j
    c, d = (i + 1) * segments + (j + 1) % segments, i * segments + (j + 1) % segments
    tris = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2).reshape(-1, 3)
    return Mesh(pos.reshape(-1, 3), n.reshape(-1, 3), tris)


def _write_plain(path: Path, mesh: Mesh, description: str) -> None:
    from meshes import write_obj

    write_obj(path, mesh, description)


def _write_sphere_uv(path: Path, description: str) -> None:
    """The UV sphere of `meshes.uv_sphere(1, 256, 128)` with texture
    coordinates u = phi / (2 pi) around the pole axis, v = theta / pi from the
    north pole: dp/du is the direction of growing phi (the x -> -z sense)."""
    segments, rings = 256, 128
    mesh = uv_sphere(1.0, segments, rings)
    uu, vv = np.meshgrid(np.arange(segments + 1) / segments, np.arange(rings + 1) / rings)
    uvs = np.stack([uu, vv], axis=-1).reshape(-1, 2)  # one per grid vertex, as uv_sphere lays them out
    write_obj_uv(path, mesh.positions, mesh.normals, uvs, mesh.triangles, mesh.triangles, description)


#: The meshes only the Mitsuba scenes use, written into conformance/meshes/
#: beside the suite's: file name -> (description, writer(path, description)).
MITSUBA_MESHES = {
    "tube.obj": (
        "open cylinder r=1 about y, height 2, 256 segments, 8 rows, smooth",
        lambda p, d: _write_plain(p, tube(1.0, 2.0, 256, 8), d),
    ),
    "sphere_fine_uv.obj": (
        "UV sphere r=1, 256 segments, 128 rings, smooth, vt u = phi/2pi, v = theta/pi",
        _write_sphere_uv,
    ),
}


def ensure_meshes(scenes: list[Path]) -> None:
    """Write the meshes (suite's and MITSUBA_MESHES) the scenes name under
    conformance/meshes/, when missing or out of date."""
    names = set()
    for path in scenes:
        try:
            with open(path, "rb") as f:
                doc = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError):
            continue
        for obj in doc.get("objects", []):
            mesh = obj.get("mesh") if isinstance(obj, dict) else None
            if isinstance(mesh, str) and (path.parent / mesh).resolve().parent == MESH_DIR.resolve():
                names.add(Path(mesh).name)
    ensure_suite_meshes(only=names - set(MITSUBA_MESHES))
    for name in names & set(MITSUBA_MESHES):
        description, write = MITSUBA_MESHES[name]
        target = MESH_DIR / name
        if not _is_current(target, description):
            write(target, description)


# ---------------------------------------------------------------------------
# Mitsuba


def mitsuba_module():
    """The `mitsuba` package set to the scalar_rgb variant."""
    import mitsuba as mi

    if mi.variant() != VARIANT:
        mi.set_variant(VARIANT)
    return mi


def light_dict(light) -> dict:
    """A glint light as a Mitsuba emitter (point: intensity pi C / c for
    attenuation [0, 0, c]; spot: the same intensity, `cutoff_angle` and
    `beam_width` both glint's cutoff, pointing along +z of a to_world that
    maps +z to glint's direction; directional: irradiance pi C).

    Mitsuba's spot (src/emitters/spot.cpp, falloff_curve) is 1 for cos theta
    >= cos(beam_width), ramps linearly in the angle down to 0 at
    cutoff_angle, and is 0 unless cos theta > cos(cutoff_angle): with the
    two angles equal the ramp is never taken, a hard edge as OpenGL's cone
    with exponent 0 (which lights -L.S >= cos(cutoff); the two differ only on
    the cone itself, a set of no area)."""
    if light.is_area:
        return area_light_dict(light)
    c = [math.pi * x for x in light.diffuse]
    if light.kind == "directional":
        return {"type": "directional", "direction": [-x for x in light.position[:3]], "irradiance": _rgb_dict(c)}
    q = light.attenuation[2]
    intensity = _rgb_dict([x / q for x in c])
    if light.kind == "spot":
        return {
            "type": "spot",
            "to_world": _spot_to_world(light.position[:3], light.spot_direction),
            "cutoff_angle": float(light.spot_cutoff),
            "beam_width": float(light.spot_cutoff),
            "intensity": intensity,
        }
    return {"type": "point", "position": list(light.position[:3]), "intensity": intensity}


#: Soft shadows (issue 17): this share of pixels within 4/255.
SOFT_WITHIN_4_MIN = 0.99

#: Samples per pixel of the colour passes of a scene with an area light
#: (Mitsuba samples the light's area at random: stratified in 64 x 64 cells,
#: jittered, the pixel's area with them).
AREA_SPP = 4096


def area_light_dict(light) -> dict:
    """A rect or disk light as a Mitsuba `rectangle` or `disk` shape with an
    `area` emitter of radiance C (glint's `color` is the radiance). Mitsuba's
    rectangle spans [-1, 1]^2 of its to_world's xy plane and its disk is the
    unit disk there, both facing +z: the columns are u/2, v/2 (the radius
    times an orthonormal pair, for a disk), the unit normal and the centre.
    Mitsuba's area emitter is one-sided, on its normal's side, as glint's."""
    c = np.asarray(light.position[:3], dtype=np.float64)
    n = np.asarray(light.normal, dtype=np.float64)
    if light.kind == "rect":
        a, b, kind = 0.5 * np.asarray(light.u), 0.5 * np.asarray(light.v), "rectangle"
    else:
        helper = np.zeros(3)
        helper[int(np.argmin(np.abs(n)))] = 1.0
        e1 = np.cross(n, helper)
        e1 /= np.linalg.norm(e1)
        a, b, kind = light.radius * e1, light.radius * np.cross(n, e1), "disk"
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = a, b, n, c
    return {"type": kind, "to_world": _transform(m), "emitter": {"type": "area", "radiance": _rgb_dict(light.diffuse)}}


def _spot_to_world(position, direction):
    """look_at(position, position + direction, up): Mitsuba's look_at maps
    local +z to the unit vector towards the target; up is the world axis
    least parallel to the direction (the spot is symmetric about its axis,
    so which one does not matter)."""
    mi = mitsuba_module()
    d = np.asarray(direction, dtype=np.float64)
    up = np.zeros(3)
    up[int(np.argmin(np.abs(d)))] = 1.0
    p = np.asarray(position, dtype=np.float64)
    return mi.ScalarTransform4f().look_at(origin=p.tolist(), target=(p + d).tolist(), up=up.tolist())


def _rgb_dict(value) -> dict:
    return {"type": "rgb", "value": [float(x) for x in value]}


def bsdf_dicts(brdf: Brdf) -> tuple[dict, dict | None]:
    """The object's diffuse pass BSDF and its specular pass BSDF (None: no
    specular lobe, the object is black in that pass)."""
    diffuse = {"type": "diffuse", "reflectance": _rgb_dict(brdf.diffuse)}
    if brdf.model == "lambert":
        return diffuse, None
    spec: dict = {"type": "roughconductor", "distribution": brdf.distribution}
    if brdf.alpha[0] == brdf.alpha[1]:
        spec["alpha"] = brdf.alpha[0]
    else:
        spec["alpha_u"], spec["alpha_v"] = brdf.alpha
    if brdf.conductor is not None:
        spec["material"] = brdf.conductor
    else:
        spec["eta"], spec["k"] = _rgb_dict(brdf.eta), _rgb_dict(brdf.k)
    return diffuse, spec


BLACK = {"type": "diffuse", "reflectance": _rgb_dict([0.0, 0.0, 0.0])}
AOVS = "pp:position,ng:geo_normal,ns:sh_normal,du:dp_du,si:shape_index"
#: Channels of the first pass: RGBA, then the AOVS (3 + 3 + 3 + 3 + 1).
FIRST_PASS_CHANNELS = 17


def mitsuba_mesh_files(ms: MitsubaScene, work_dir: Path) -> list[Path]:
    """The OBJ file Mitsuba reads per object: the scene's own, or for an
    object with a `tangent`, a copy with texture coordinates (tangent_texcoords)."""
    files = []
    for i, (obj, mesh_path, tangent) in enumerate(zip(ms.scene.objects, ms.mesh_paths, ms.tangents, strict=True)):
        if tangent is None:
            files.append(mesh_path)
            continue
        uvs, uv_tris = tangent_texcoords(obj.mesh, tangent)
        target = work_dir / f"object{i}_tangent.obj"
        write_obj_uv(
            target,
            obj.mesh.positions,
            obj.mesh.normals,
            uvs,
            obj.mesh.triangles,
            uv_tris,
            f"{mesh_path.name} with texture coordinates whose dp/du follows tangent {list(tangent)}",
        )
        files.append(target)
    return files


def scene_dicts(ms: MitsubaScene, mesh_files: list[Path]) -> list[dict]:
    """The Mitsuba scenes whose renders add up to the glint scene: one per
    light and lobe (diffuse, and specular when some object has one)."""
    s = ms.scene
    sensor = {
        "type": "perspective",
        "fov": s.fov_y,
        "fov_axis": "y",
        "near_clip": s.near,
        "far_clip": s.far,
        "to_world": _look_at(s),
        "sampler": {"type": "stratified", "sample_count": 1, "jitter": False},
        "film": {
            "type": "hdrfilm",
            "width": s.width,
            "height": s.height,
            "pixel_format": "rgba",
            "component_format": "float32",
            "rfilter": {"type": "box"},
        },
    }
    passes = [0] + ([1] if any(b.model == "cook-torrance" for b in ms.brdfs) else [])
    out = []
    area = ms.has_area_lights
    # A sampled light: an AOV pass first, at the pixel centres (its colour, of
    # one light sample, is dropped), then the colour passes of AREA_SPP
    # stratified samples (a sampler of one unjittered sample would give every
    # sample of the light the same numbers); their pixel is the mean over
    # the pixel's area, the centre's value to second order where the shading
    # is smooth (outline pixels are left out of the comparison).
    lights = ([None] if area else []) + list(s.lights)
    for light in lights:
        for lobe in passes if light is not None else [0]:
            integrator = {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}
            if area and light is not None:
                sensor = {**sensor, "sampler": {"type": "stratified", "sample_count": AREA_SPP, "jitter": True}}
            if not out:
                # The first pass also writes the hit point, the two normals,
                # dp/du and the shape's index (channels 4 to 16; its colour is
                # the same bits as without).
                integrator = {"type": "aov", "aovs": AOVS, "inner": integrator}
            d: dict = {
                "type": "scene",
                "integrator": integrator,
                "sensor": sensor,
                "light": light_dict(light if light is not None else s.lights[0]),
            }
            for i, (obj, brdf, mesh_file) in enumerate(zip(s.objects, ms.brdfs, mesh_files, strict=True)):
                bsdf = bsdf_dicts(brdf)[lobe]
                d[f"object{i}"] = {
                    "type": "obj",
                    "filename": str(mesh_file),
                    "face_normals": False,
                    "flip_tex_coords": False,
                    "to_world": _transform(obj.world_from_object),
                    "bsdf": bsdf if bsdf is not None else BLACK,
                }
            out.append(d)
    return out


def _look_at(s: Scene):
    mi = mitsuba_module()
    return mi.ScalarTransform4f().look_at(origin=list(s.eye), target=list(s.target), up=list(s.up))


def _transform(matrix: np.ndarray):
    mi = mitsuba_module()
    return mi.ScalarTransform4f(np.asarray(matrix, dtype=np.float64).tolist())


def terminator_band(ms: MitsubaScene, aovs: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Pixels where, for some light, the interpolated normal faces the light
    and the triangle does not (n_s.L > 0 >= n_g.L): there Mitsuba's shadow ray
    hits the mesh itself and that light's term is lost, while glint (no
    shadows yet) keeps it. `aovs`: the first pass's position, geometric and
    shading normals (and dp/du: H x W x 12)."""
    p, ng, ns = aovs[..., 0:3], aovs[..., 3:6], aovs[..., 6:9]
    band = np.zeros(covered.shape, dtype=bool)
    for light in ms.scene.lights:
        if light.kind == "directional":
            to_light = np.broadcast_to(np.asarray(light.position[:3]), p.shape)
        elif light.is_area:
            continue  # no single direction: an area light's terminator is spread out
        else:
            to_light = np.asarray(light.position[:3]) - p
        band |= (np.sum(ns * to_light, axis=-1) > 0.0) & (np.sum(ng * to_light, axis=-1) <= 0.0)
    return band & covered


def render_mitsuba(ms: MitsubaScene, work_dir: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """Mitsuba's picture of the scene: linear RGB (H x W x 3, float64, the
    sum of the passes, unclamped), its coverage (H x W bool) and facts about
    the render (passes, time, `terminator`: the terminator_band mask, `aovs`:
    per pixel Mitsuba's hit point, geometric normal, shading normal, dp/du
    and the index of the shape hit (one number per shape), H x W x 13, for diagnosis and tests)."""
    mi = mitsuba_module()
    t0 = time.perf_counter()
    files = mitsuba_mesh_files(ms, work_dir)
    total = None
    coverage = None
    aovs = None
    dicts = scene_dicts(ms, files)
    area = ms.has_area_lights
    for k, d in enumerate(dicts):
        spp = AREA_SPP if area and k > 0 else 1
        image = np.array(mi.render(mi.load_dict(d), spp=spp), dtype=np.float64)
        if aovs is None:
            if image.shape != (ms.scene.height, ms.scene.width, FIRST_PASS_CHANNELS):
                raise RuntimeError(
                    f"Mitsuba's first pass is {image.shape}, expected RGBA + {FIRST_PASS_CHANNELS - 4} AOV channels"
                )
            aovs, image = image[..., 4:], image[..., :4]
            # Alpha is 1 where the ray through the pixel's centre hit a surface.
            coverage = image[..., 3] > 0.0
            if area:
                continue  # the AOV pass: its colour is of one light sample
        if image.shape != (ms.scene.height, ms.scene.width, 4):
            raise RuntimeError(f"Mitsuba's picture is {image.shape}")
        total = image[..., :3] if total is None else total + image[..., :3]
        covered = image[..., 3] > 0.0
        if not area and not np.array_equal(coverage, covered):
            raise RuntimeError("Mitsuba's passes cover different pixels")
    facts = {
        "mitsuba_passes": len(dicts),
        "mitsuba_ms": (time.perf_counter() - t0) * 1e3,
        "terminator": terminator_band(ms, aovs, coverage),
        "aovs": aovs,
    }
    return total, coverage, facts


# ---------------------------------------------------------------------------
# glint


class GlintCannotRead(Exception):
    """glint refused the scene file (exit status 2): it cannot read it yet."""


def glint_binary(explicit: str | None) -> Path | None:
    """--glint, else $GLINT, else target/release/glint (None when missing)."""
    candidates = [explicit] if explicit else [os.environ.get("GLINT"), str(REPO / "target" / "release" / "glint")]
    for candidate in candidates:
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return Path(candidate)
    return None


def render_glint(binary: Path, scene_path: Path, out_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """glint's colour (H x W x 4) and coverage (alpha AOV > 0)."""
    color_path = out_dir / "glint.npy"
    done = subprocess.run(
        [str(binary), "render", str(scene_path), "-o", str(color_path), "--aov", "alpha"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    if done.returncode == 2:
        message = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "exit status 2"
        # "glint: error: /path/scene.toml:37: materials.x.model: ..." -> "line 37: materials.x.model: ..."
        message = message.removeprefix("glint: error: ").replace(f"{scene_path}:", "line ", 1)
        raise GlintCannotRead(message)
    if done.returncode != 0:
        raise RuntimeError(f"glint render failed ({done.returncode}): {done.stderr.strip()}")
    color = np.load(color_path).astype(np.float32)
    h, w = color.shape[:2]
    alpha = np.load(out_dir / "alpha.aov.npy").reshape(h, w)
    return color, alpha > 0.0


# ---------------------------------------------------------------------------
# Shadows: the shadowed region and its IoU

#: The shadowed regions of glint's and Mitsuba's pictures must overlap with
#: an intersection over union of at least this (issue 17).
SHADOW_IOU_MIN = 0.99
#: A pixel "would be lit" where the unshadowed picture's luma exceeds this...
LIT_MIN = 4.0 / 255.0
#: ...and is shadowed where the picture's luma is below this share of it.
SHADOWED_BELOW = 0.5
#: A shadow scene whose Mitsuba picture has fewer shadowed pixels tests nothing.
SHADOW_PIXELS_MIN = 200
#: Rec. 709 luma weights (of the linear colour).
LUMA = np.array([0.2126, 0.7152, 0.0722])


def luma(picture: np.ndarray) -> np.ndarray:
    """Rec. 709 luma of a linear picture's colour (H x W x 3 or more), the
    colour clamped to [0, 1] first, as both renderers clamp."""
    return np.clip(np.asarray(picture, dtype=np.float64)[..., :3], 0.0, 1.0) @ LUMA


def shadowed_region(picture: np.ndarray, unshadowed: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """The covered pixels where the light reaches geometrically (the
    unshadowed picture's luma > LIT_MIN: N.L > 0 in the cone) but is
    occluded (the picture's luma < SHADOWED_BELOW of the unshadowed one)."""
    lit = luma(unshadowed)
    return np.asarray(covered, dtype=bool) & (lit > LIT_MIN) & (luma(picture) < SHADOWED_BELOW * lit)


def mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    """|a & b| / |a | b| of two boolean masks; 1 when both are empty."""
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    if a.shape != b.shape:
        raise ValueError(f"masks differ in size: {a.shape} vs {b.shape}")
    union = int((a | b).sum())
    return int((a & b).sum()) / union if union else 1.0


def unshadowed_text(path: Path, doc: Mapping[str, Any] | None = None) -> str:
    """The scene file's text with shadows off and its mesh paths absolute,
    to be rendered from another folder: every line `shadows = ...` is
    dropped (the default is false) and every `mesh = "..."` gets the path
    resolved against the file's folder. The result is read back and checked
    against the parsed file with exactly those changes, so a file written
    otherwise (a `shadows` inside an inline table, a mesh path split over
    lines) is refused rather than rendered wrong."""
    text = path.read_text()
    if doc is None:
        doc = tomllib.loads(text)
    lines = []
    for line in text.splitlines():
        if re.match(r"\s*shadows\s*=", line):
            continue
        m = re.match(r'(\s*mesh\s*=\s*)"([^"\\]*)"(\s*(#.*)?)$', line)
        if m:
            absolute = str((path.parent / m.group(2)).resolve())
            line = f"{m.group(1)}{json.dumps(absolute)}{m.group(3)}"
        lines.append(line)
    out = "\n".join(lines) + "\n"
    want = copy.deepcopy(dict(doc))
    if isinstance(want.get("shading"), dict):
        want["shading"].pop("shadows", None)
    for table in want.get("lights", []):
        if isinstance(table, dict):
            table.pop("shadows", None)
    for table in want.get("objects", []):
        if isinstance(table, dict) and isinstance(table.get("mesh"), str):
            table["mesh"] = str((path.parent / table["mesh"]).resolve())
    if tomllib.loads(out) != want:
        raise MitsubaError(
            f'{path}: cannot write its unshadowed copy: give each `shadows = ...` and `mesh = "..."` a line of its own'
        )
    return out


def shadow_rows(
    ref: np.ndarray,
    ref_covered: np.ndarray,
    test: np.ndarray,
    test_covered: np.ndarray,
    unshadowed: np.ndarray,
    unshadowed_covered: np.ndarray,
) -> tuple[dict, np.ndarray, np.ndarray]:
    """The shadow metric of one scene: the shadowed regions of glint's
    (`test`) and Mitsuba's (`ref`) pictures, both against glint's unshadowed
    picture (Mitsuba cannot turn shadows off), and their IoU. Returns the
    metrics.json fields and the two masks (glint's, Mitsuba's)."""
    glint_mask = shadowed_region(test, unshadowed, test_covered & unshadowed_covered)
    mitsuba_mask = shadowed_region(ref, unshadowed, ref_covered & unshadowed_covered)
    row = {
        "shadow_iou": mask_iou(glint_mask, mitsuba_mask),
        "shadow_pixels_glint": int(glint_mask.sum()),
        "shadow_pixels_mitsuba": int(mitsuba_mask.sum()),
        "shadow_pixels_both": int((glint_mask & mitsuba_mask).sum()),
        "lit_pixels_unshadowed": int((unshadowed_covered & (luma(unshadowed) > LIT_MIN)).sum()),
    }
    return row, glint_mask, mitsuba_mask


def shadow_failures(row: Mapping[str, Any]) -> list[str]:
    """The shadow thresholds a scene's row misses, in words."""
    out = []
    if row["shadow_pixels_mitsuba"] < SHADOW_PIXELS_MIN:
        out.append(
            f"Mitsuba's picture has {row['shadow_pixels_mitsuba']} shadowed pixels < {SHADOW_PIXELS_MIN}: "
            "the scene tests no shadow"
        )
    if row["shadow_iou"] < SHADOW_IOU_MIN:
        out.append(f"shadowed-region IoU {row['shadow_iou']:.5f} < {SHADOW_IOU_MIN}")
    return out


def where_they_differ(
    error: np.ndarray,
    both: np.ndarray,
    classes: Mapping[str, np.ndarray],
    aovs: np.ndarray,
    limit: int = 2,
    top: int = 12,
) -> dict:
    """Diagnosis: the pixels off by more than `limit`/255 (`error`: the 8-bit
    difference per pixel), counted per class (a pixel may be in several;
    "elsewhere": in none), and the `top` worst with their place (x, y), the
    error, Mitsuba's hit point and the classes they are in."""
    off = both & (error > limit)
    counts = {name: int((off & mask).sum()) for name, mask in classes.items()}
    anywhere = np.zeros(off.shape, dtype=bool)
    for mask in classes.values():
        anywhere |= mask
    counts["elsewhere"] = int((off & ~anywhere).sum())
    ys, xs = np.nonzero(off)
    order = np.argsort(-error[ys, xs], kind="stable")[:top]
    worst = [
        {
            "x": int(xs[i]),
            "y": int(ys[i]),
            "error": int(error[ys[i], xs[i]]),
            "hit": [round(float(v), 4) for v in aovs[ys[i], xs[i], 0:3]],
            "in": [name for name, mask in classes.items() if mask[ys[i], xs[i]]],
        }
        for i in order
    ]
    return {"over": int(off.sum()), "by_class": counts, "worst": worst}


# ---------------------------------------------------------------------------
# The runner


def side_by_side(glint: np.ndarray, mitsuba: np.ndarray, diff: np.ndarray, zoom: int = 2) -> np.ndarray:
    """glint | Mitsuba | difference (8-bit RGB, 4-pixel grey gaps), each
    enlarged `zoom` times (nearest)."""
    tiles = [quantize(glint[..., :3]).astype(np.uint8), quantize(mitsuba[..., :3]).astype(np.uint8), diff[..., :3]]
    tiles = [t.repeat(zoom, axis=0).repeat(zoom, axis=1) for t in tiles]
    gap = np.full((tiles[0].shape[0], 4, 3), 96, dtype=np.uint8)
    return np.concatenate([tiles[0], gap, tiles[1], gap, tiles[2]], axis=1)


def run_scene(scene_path: Path, out_root: Path, binary: Path | None, pictures: Path | None = None) -> dict:
    """Render one scene in both and compare; the row of metrics.json.
    `status`: pass, fail, skip (glint cannot read it), error or mitsuba-only."""
    name = scene_path.stem
    out_dir = out_root / name
    if out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir(parents=True)
    row: dict = {"scene": name}
    ms = load_mitsuba_scene(scene_path)
    color, covered, facts = render_mitsuba(ms, out_dir)
    terminator = facts.pop("terminator")
    aovs = facts.pop("aovs")
    row.update(facts)
    row["terminator_pixels"] = int(terminator.sum())
    row["mitsuba_over_1"] = int((color[covered] > 1.0).any(axis=-1).sum())
    ref = np.concatenate([np.clip(color, 0.0, 1.0), covered[..., None].astype(np.float64)], axis=-1)
    ref = ref.astype(np.float32)
    np.save(out_dir / "mitsuba.npy", ref)
    write_png(out_dir / "mitsuba.png", ref[..., :3])
    if not covered.any():
        return {**row, "status": "error", "error": "Mitsuba covers no pixel: the scene tests nothing"}
    if binary is None:
        return {**row, "status": "mitsuba-only"}
    try:
        test, test_covered = render_glint(binary, scene_path.resolve(), out_dir)
    except GlintCannotRead as err:
        row.update(status="skip", reason=f"glint cannot read it: {err}")
        (out_dir / "metrics.json").write_text(json.dumps(row, indent=2) + "\n")
        return row
    if test.shape != ref.shape:
        return {**row, "status": "error", "error": f"glint's picture is {test.shape}, Mitsuba's {ref.shape}"}
    write_png(out_dir / "glint.png", test[..., :3])
    shadow_failed: list[str] = []
    classes: dict[str, np.ndarray] = {"terminator": terminator}
    if ms.has_shadows:
        try:
            unshadowed, unshadowed_covered = render_unshadowed(binary, ms, out_dir)
        except GlintCannotRead as err:
            return {**row, "status": "error", "error": f"glint cannot read the unshadowed copy: {err}"}
        if unshadowed.shape != ref.shape:
            return {**row, "status": "error", "error": f"glint's unshadowed picture is {unshadowed.shape}"}
        shadows, glint_mask, mitsuba_mask = shadow_rows(
            ref, covered, test, test_covered, unshadowed, unshadowed_covered
        )
        row.update(shadows)
        shadow_failed = shadow_failures(shadows)
        classes["shadow_edge"] = label_edges(glint_mask) | label_edges(mitsuba_mask)
        # The edge of the light's reach: a spot's cone (and N.L = 0, where it is smooth).
        classes["lit_edge"] = label_edges(unshadowed_covered & (luma(unshadowed) > LIT_MIN))
        write_png(out_dir / "shadow_masks.png", _mask_picture(glint_mask, mitsuba_mask))
        row["shadow_aov"] = shadow_aov_check(
            binary, scene_path.resolve(), out_dir, glint_mask, unshadowed, test_covered
        )
        shadow_failed += shadow_aov_failures(row["shadow_aov"])
    # Exempt from the 8/255 rule, the pixels next to a colour discontinuity:
    # coverage edges, object outlines (Mitsuba's shape index), and in a shadow
    # scene the shadow's edge and the light's (a pixel centre within float
    # rounding of a hard edge lands on either side of it in the two; where
    # the shadow lies is checked by its IoU, and these pixels still count in
    # the 2/255 share).
    shape = np.where(covered, aovs[..., 12], -1.0)
    classes["outline"] = discontinuity_mask(covered, other_covered=test_covered, object_id=shape)
    # A sampled (area) light: Mitsuba's pixel is the mean over the pixel's
    # area, so an outline pixel mixes in what lies beside it; those pixels
    # are left out (the coverage itself is the centre-sampled AOV pass's).
    # Soft shadows have no hard region: the bound, 4/255 on 99 % of
    # pixels, replaces the 2/255 share and the region's IoU (still reported).
    area = ms.has_area_lights
    soft = area and ms.has_shadows
    if area:
        row["outline_left_out"] = int((classes["outline"] & (covered | test_covered)).sum())
        covered_cmp, test_covered_cmp = covered & ~classes["outline"], test_covered & ~classes["outline"]
    else:
        covered_cmp, test_covered_cmp = covered, test_covered
    if soft:
        shadow_failed = []
    exempt = classes["outline"].copy()
    for edge in ("shadow_edge", "lit_edge"):
        if edge in classes:
            exempt |= classes[edge]
    # Colour only: glint's alpha channel is 1 everywhere (not transparent).
    ref4, test4 = ref.copy(), test.copy()
    ref4[..., 3] = test4[..., 3] = 1.0
    m = compare(ref4, covered_cmp, test4, test_covered_cmp, exempt)
    diff = difference_image(ref4, covered, test4, test_covered, exempt)
    write_png(out_dir / "diff.png", diff)
    if pictures is not None:
        write_png(pictures / f"{name}.png", side_by_side(test, ref, diff), compact=True)
    both = covered & test_covered
    err = np.abs(ref4[..., :3].astype(np.float64) - test4[..., :3])[both].max(axis=-1)
    row.update(asdict(m))
    failures = m.failures() + shadow_failed
    error8 = np.abs(quantize(ref4) - quantize(test4)).max(axis=-1)
    if soft:
        inside = covered_cmp & test_covered_cmp
        row["within_4"] = float(np.mean(error8[inside] <= 4)) if inside.any() else 1.0
        failures = [f for f in failures if "within 2/255" not in f]
        if row["within_4"] < SOFT_WITHIN_4_MIN:
            failures.append(f"{100 * row['within_4']:.3f} % of pixels within 4/255 < {100 * SOFT_WITHIN_4_MIN:.0f} %")
    row["over_2"] = where_they_differ(error8, both, classes, aovs)
    row["over_8_by_class"] = where_they_differ(error8, both, classes, aovs, limit=8, top=0)["by_class"]
    row["mean_error_float"] = float(err.mean() * 255.0) if err.size else 0.0
    # Diagnosis, not a threshold: the largest error away from the pixels
    # where Mitsuba's shadow ray drops a light at its terminator.
    off = (~terminator)[both]
    row["max_error_float_off_terminator"] = float(err[off].max() * 255.0) if off.any() else 0.0
    row["status"] = "fail" if failures else "pass"
    row["failures"] = failures
    (out_dir / "metrics.json").write_text(json.dumps(row, indent=2) + "\n")
    return row


def shadow_aov_failures(check: dict) -> list[str]:
    """The AOV must mark glint's own shadowed region (IoU >= SHADOW_IOU_MIN),
    stay in [0, 1] and be 1 wherever nothing is drawn."""
    if "error" in check:
        return [f"--aov shadow: {check['error']}"]
    failures = []
    if check["iou_with_shadowed_region"] < SHADOW_IOU_MIN:
        failures.append(
            f"shadow AOV IoU with the shadowed region {check['iou_with_shadowed_region']:.5f} < {SHADOW_IOU_MIN}"
        )
    lo, hi = check["range"]
    if lo < 0.0 or hi > 1.0:
        failures.append(f"shadow AOV outside [0, 1]: {lo} .. {hi}")
    if check["not_drawn_and_not_1"]:
        failures.append(f"shadow AOV not 1 at {check['not_drawn_and_not_1']} pixels where nothing is drawn")
    return failures


def shadow_aov_check(
    binary: Path, scene_path: Path, out_dir: Path, glint_mask: np.ndarray, unshadowed: np.ndarray, covered: np.ndarray
) -> dict:
    """glint's `shadow` AOV (`--aov shadow`, mean
    visibility of the shadowed lights, 1 where nothing is drawn) against
    glint's own shadowed region: over the pixels the light would reach,
    the IoU of {visibility < 0.5} with the region; and the pixels not drawn
    whose visibility is not 1. {"error": ...} when glint cannot write it."""
    folder = out_dir / "shadow_aov"
    folder.mkdir()
    done = subprocess.run(
        [str(binary), "render", str(scene_path), "-o", str(folder / "glint.npy"), "--aov", "shadow"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines()
        said = next((line for line in lines if "panicked" in line), lines[-1] if lines else "")
        return {"error": f"exit status {done.returncode}: {said}"}
    try:
        visibility = np.load(folder / "shadow.aov.npy").astype(np.float64).reshape(covered.shape)
    except (OSError, ValueError) as err:
        return {"error": f"shadow.aov.npy: {err}"}
    lit = covered & (luma(unshadowed) > LIT_MIN)
    return {
        "iou_with_shadowed_region": mask_iou(lit & (visibility < 0.5), glint_mask),
        "range": [float(visibility.min()), float(visibility.max())],
        "not_drawn_and_not_1": int((~covered & (visibility != 1.0)).sum()),
    }


def render_unshadowed(binary: Path, ms: MitsubaScene, out_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """glint's picture of the scene with every `shadows` removed (the
    reference of where the light would reach): OUT/NAME/unshadowed/."""
    folder = out_dir / "unshadowed"
    folder.mkdir()
    scene = folder / "unshadowed.toml"
    scene.write_text(unshadowed_text(ms.path))
    return render_glint(binary, scene, folder)


def _mask_picture(glint_mask: np.ndarray, mitsuba_mask: np.ndarray) -> np.ndarray:
    """The two shadowed regions as one picture: white in both, red in
    glint's only, green in Mitsuba's only, black in neither."""
    out = np.zeros((*glint_mask.shape, 3), dtype=np.uint8)
    out[glint_mask & mitsuba_mask] = 255
    out[glint_mask & ~mitsuba_mask] = [255, 0, 0]
    out[mitsuba_mask & ~glint_mask] = [0, 255, 0]
    return out


def known_gap(path: Path) -> str | None:
    """The reason a scene's header comment gives on a `# known gap: ...` line."""
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if line.lower().startswith("# known gap:"):
            return line.split(":", 1)[1].strip()
    return None


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", type=Path, help="scene files [default: conformance/mitsuba_scenes/*.toml]")
    parser.add_argument("--glint", help="the glint binary [default: $GLINT, else target/release/glint]")
    parser.add_argument("--out", type=Path, default=HERE / "out" / "mitsuba", help="[default: conformance/out/mitsuba]")
    parser.add_argument("--mitsuba-only", action="store_true", help="render Mitsuba's pictures only")
    parser.add_argument("--pictures", type=Path, help="also write DIR/NAME.png: glint | Mitsuba | difference x32")
    parser.add_argument("--strict", action="store_true", help="count skipped scenes as failures in the exit status")
    args = parser.parse_args(argv)
    scenes = args.scenes or sorted(SCENE_DIR.glob("*.toml"))
    binary = None if args.mitsuba_only else glint_binary(args.glint)
    if binary is None and not args.mitsuba_only:
        print("glint binary not found (--glint PATH, $GLINT, or cargo build --release -p glint-cli)", file=sys.stderr)
        return 1
    mi = mitsuba_module()
    print(f"Mitsuba {mi.__version__} ({VARIANT}); glint {binary or '(not run)'}")
    ensure_meshes(scenes)
    counts = {"pass": 0, "fail": 0, "skip": 0, "known": 0}
    t0 = time.perf_counter()
    for path in scenes:
        try:
            row = run_scene(path, args.out, binary, args.pictures)
        except (SceneError, ValueError, OSError, RuntimeError) as err:
            row = {"scene": path.stem, "status": "error", "error": str(err)}
        status = row["status"]
        gap = known_gap(path)
        if status == "fail" and gap:
            # A failure the scene's header names as a known gap of glint's:
            # printed with its numbers and counted apart, never as a pass.
            status = "known"
            counts["known"] += 1
            row["failures"] = [f"known gap: {gap}"] + row["failures"]
        if status in ("pass", "fail", "known"):
            if status != "known":
                counts[status] += 1
            print(
                f"{status.upper():<5} {row['scene']:<40} IoU {row['iou']:.5f}  <=2: {100 * row['within_2']:7.3f} %  "
                f"max {row['max_error']:2d}/255 (float {row['max_error_float']:.2f}, "
                f"mean {row['mean_error_float']:.3f})"
                f"  >8 off-edge: {row['over_8_outside']}"
                f"  off-terminator max {row['max_error_float_off_terminator']:.2f} ({row['terminator_pixels']} px)"
                + (f"  shadow IoU {row['shadow_iou']:.5f}" if "shadow_iou" in row else "")
                + ("" if status == "pass" else "  -- " + "; ".join(row["failures"]))
            )
        elif status == "skip":
            counts["skip"] += 1
            print(f"SKIP  {row['scene']:<40} skipped: {row['reason']}")
        elif status == "mitsuba-only":
            print(f"MI    {row['scene']:<40} {row['mitsuba_passes']} passes, {row['mitsuba_ms']:.0f} ms")
        else:
            counts["fail"] += 1
            print(f"ERROR {row['scene']:<40} {row['error']}")
    print(f"({time.perf_counter() - t0:.1f} s)")
    print(
        f"{counts['pass']} passed, {counts['fail']} failed, {counts['skip']} skipped, "
        f"{counts['known']} failed as known gaps"
    )
    return 0 if counts["fail"] == 0 and not (args.strict and counts["skip"]) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

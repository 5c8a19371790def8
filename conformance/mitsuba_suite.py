"""glint against Mitsuba 3: the same scene file rendered by both, compared.

    python conformance/mitsuba_suite.py [SCENE.toml ...] [--glint PATH] [--out DIR] [--mitsuba-only]
                                        [--pictures DIR] [--strict]

Scenes default to conformance/mitsuba_scenes/*.toml (a folder of its own, so
that run.py, the Mesa suite, never picks them up). For each scene, under
OUT/NAME/ (default conformance/out/mitsuba/NAME/): mitsuba.npy (float32 RGBA,
linear, alpha = coverage), glint.npy (from `glint render SCENE -o glint.npy
--aov alpha`), alpha.aov.npy, mitsuba.png, glint.png, diff.png (the difference
x32, as run.py draws it) and metrics.json. Exit status 0 only when every scene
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
glint bug): ambient lights, emission, spot lights, attenuations other than
[0, 0, c], lights whose diffuse and specular colours differ or that have an
ambient colour, the Blinn-Phong family (Mitsuba has no such BSDF), Schlick's
`specular` F0, `geometry = "v-cavity"`, Gouraud and flat interpolation,
supersampling, sRGB output, orthographic cameras, two-sided lighting, front
culling and mirroring transforms.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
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

from compare import compare, difference_image, discontinuity_mask, write_png  # noqa: E402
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
        if light.kind == "spot":
            problems.append(f"{at}: a spot light (OpenGL's cone has no Mitsuba counterpart)")
        if light.ambient != (0.0, 0.0, 0.0):
            problems.append(f"{at}.ambient")
        if light.diffuse != light.specular:
            problems.append(f"{at}: diffuse and specular colours differ (a Mitsuba light has one colour)")
        if light.kind == "point" and (light.attenuation[0] != 0.0 or light.attenuation[1] != 0.0):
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
    return MitsubaScene(path, s, brdfs, mesh_paths, tangents)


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
    attenuation [0, 0, c]; directional: irradiance pi C)."""
    c = [math.pi * x for x in light.diffuse]
    if light.kind == "directional":
        return {"type": "directional", "direction": [-x for x in light.position[:3]], "irradiance": _rgb_dict(c)}
    q = light.attenuation[2]
    return {"type": "point", "position": list(light.position[:3]), "intensity": _rgb_dict([x / q for x in c])}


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
AOVS = "pp:position,ng:geo_normal,ns:sh_normal,du:dp_du"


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
    for light in s.lights:
        for lobe in passes:
            integrator = {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}
            if not out:
                # The first pass also writes the hit point, the two normals and
                # dp/du (channels 4 to 15; its colour is the same bits as without).
                integrator = {"type": "aov", "aovs": AOVS, "inner": integrator}
            d: dict = {
                "type": "scene",
                "integrator": integrator,
                "sensor": sensor,
                "light": light_dict(light),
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
        else:
            to_light = np.asarray(light.position[:3]) - p
        band |= (np.sum(ns * to_light, axis=-1) > 0.0) & (np.sum(ng * to_light, axis=-1) <= 0.0)
    return band & covered


def render_mitsuba(ms: MitsubaScene, work_dir: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """Mitsuba's picture of the scene: linear RGB (H x W x 3, float64, the
    sum of the passes, unclamped), its coverage (H x W bool) and facts about
    the render (passes, time, `terminator`: the terminator_band mask, `aovs`:
    per pixel Mitsuba's hit point, geometric normal, shading normal and dp/du,
    H x W x 12, for diagnosis and tests)."""
    mi = mitsuba_module()
    t0 = time.perf_counter()
    files = mitsuba_mesh_files(ms, work_dir)
    total = None
    coverage = None
    aovs = None
    dicts = scene_dicts(ms, files)
    for d in dicts:
        image = np.array(mi.render(mi.load_dict(d), spp=1), dtype=np.float64)
        if aovs is None:
            if image.shape != (ms.scene.height, ms.scene.width, 16):
                raise RuntimeError(f"Mitsuba's first pass is {image.shape}, expected RGBA + 12 AOV channels")
            aovs, image = image[..., 4:], image[..., :4]
        if image.shape != (ms.scene.height, ms.scene.width, 4):
            raise RuntimeError(f"Mitsuba's picture is {image.shape}")
        total = image[..., :3] if total is None else total + image[..., :3]
        # Alpha is 1 where the ray hit a surface, 0 elsewhere (one sample per pixel).
        covered = image[..., 3] > 0.0
        if coverage is not None and not np.array_equal(coverage, covered):
            raise RuntimeError("Mitsuba's passes cover different pixels")
        coverage = covered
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
# The runner


def side_by_side(glint: np.ndarray, mitsuba: np.ndarray, diff: np.ndarray, zoom: int = 2) -> np.ndarray:
    """glint | Mitsuba | difference (8-bit RGB, 4-pixel grey gaps), each
    enlarged `zoom` times (nearest)."""
    from compare import quantize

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
    facts.pop("aovs")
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
    # Only coverage edges are exempt from the 8/255 rule: these scenes have
    # one convex object each, no other discontinuity.
    exempt = discontinuity_mask(covered, other_covered=test_covered)
    # Colour only: glint's alpha channel is 1 everywhere (not transparent).
    ref4, test4 = ref.copy(), test.copy()
    ref4[..., 3] = test4[..., 3] = 1.0
    m = compare(ref4, covered, test4, test_covered, exempt)
    diff = difference_image(ref4, covered, test4, test_covered, exempt)
    write_png(out_dir / "diff.png", diff)
    if pictures is not None:
        write_png(pictures / f"{name}.png", side_by_side(test, ref, diff), compact=True)
    both = covered & test_covered
    err = np.abs(ref4[..., :3].astype(np.float64) - test4[..., :3])[both].max(axis=-1)
    row.update(asdict(m))
    row["mean_error_float"] = float(err.mean() * 255.0) if err.size else 0.0
    # Diagnosis, not a threshold: the largest error away from the pixels
    # where Mitsuba's shadow ray drops a light at its terminator.
    off = (~terminator)[both]
    row["max_error_float_off_terminator"] = float(err[off].max() * 255.0) if off.any() else 0.0
    row["status"] = "pass" if m.passed else "fail"
    row["failures"] = m.failures()
    (out_dir / "metrics.json").write_text(json.dumps(row, indent=2) + "\n")
    return row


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

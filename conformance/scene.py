"""glint scene files (TOML) read into plain Python values for the reference side.

The conformance suite hands the same scene file to glint and to Mesa. This module
reads the parts of glint's scene format that the Mesa reference needs, applies the
same defaults (OpenGL's, except that there is no implicit global ambient: it is
the sum of the `ambient` lights given) and builds the matrices in float64 NumPy:
`view_from_world` is gluLookAt's matrix, `clip_from_view` gluPerspective's (or
glOrtho's), `world_from_object = T * Rz * Ry * Rx * S`.

Design rule: fail loudly. A field this reader does not know, or a feature the
reference cannot reproduce exactly (built-in `shape`s, whose triangles would have
to match glint's own tessellation; MTL materials), is an error, never silently
ignored, because a silent difference between what glint and Mesa are given
would be reported as a conformance failure of glint.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from meshes import Mesh, read_obj

# ---------------------------------------------------------------------------
# Materials

#: (ambient, diffuse, specular, shininess) of the named presets: the table of
#: SGI's teapots.c (Kilgard 1994; its shininess, a fraction there, times 128),
#: plus glint's own metal, plastic and planet (crates/glint/src/material.rs).
#: Written out here rather than read from glint, so that a wrong value in
#: glint's table shows up as a difference from Mesa.
PRESETS: dict[str, tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...], float]] = {
    "emerald": ((0.0215, 0.1745, 0.0215), (0.07568, 0.61424, 0.07568), (0.633, 0.727811, 0.633), 76.8),
    "jade": ((0.135, 0.2225, 0.1575), (0.54, 0.89, 0.63), (0.316228, 0.316228, 0.316228), 12.8),
    "obsidian": ((0.05375, 0.05, 0.06625), (0.18275, 0.17, 0.22525), (0.332741, 0.328634, 0.346435), 38.4),
    "pearl": ((0.25, 0.20725, 0.20725), (1.0, 0.829, 0.829), (0.296648, 0.296648, 0.296648), 11.264),
    "ruby": ((0.1745, 0.01175, 0.01175), (0.61424, 0.04136, 0.04136), (0.727811, 0.626959, 0.626959), 76.8),
    "turquoise": ((0.1, 0.18725, 0.1745), (0.396, 0.74151, 0.69102), (0.297254, 0.30829, 0.306678), 12.8),
    "brass": ((0.329412, 0.223529, 0.027451), (0.780392, 0.568627, 0.113725), (0.992157, 0.941176, 0.807843), 27.8974),
    "bronze": ((0.2125, 0.1275, 0.054), (0.714, 0.4284, 0.18144), (0.393548, 0.271906, 0.166721), 25.6),
    "chrome": ((0.25, 0.25, 0.25), (0.4, 0.4, 0.4), (0.774597, 0.774597, 0.774597), 76.8),
    "copper": ((0.19125, 0.0735, 0.0225), (0.7038, 0.27048, 0.0828), (0.256777, 0.137622, 0.086014), 12.8),
    "gold": ((0.24725, 0.1995, 0.0745), (0.75164, 0.60648, 0.22648), (0.628281, 0.555802, 0.366065), 51.2),
    "silver": ((0.19225, 0.19225, 0.19225), (0.50754, 0.50754, 0.50754), (0.508273, 0.508273, 0.508273), 51.2),
    "black plastic": ((0.0, 0.0, 0.0), (0.01, 0.01, 0.01), (0.5, 0.5, 0.5), 32.0),
    "cyan plastic": ((0.0, 0.1, 0.06), (0.0, 0.50980392, 0.50980392), (0.50196078, 0.50196078, 0.50196078), 32.0),
    "green plastic": ((0.0, 0.0, 0.0), (0.1, 0.35, 0.1), (0.45, 0.55, 0.45), 32.0),
    "red plastic": ((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.7, 0.6, 0.6), 32.0),
    "white plastic": ((0.0, 0.0, 0.0), (0.55, 0.55, 0.55), (0.7, 0.7, 0.7), 32.0),
    "yellow plastic": ((0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.6, 0.6, 0.5), 32.0),
    "black rubber": ((0.02, 0.02, 0.02), (0.01, 0.01, 0.01), (0.4, 0.4, 0.4), 10.0),
    "cyan rubber": ((0.0, 0.05, 0.05), (0.4, 0.5, 0.5), (0.04, 0.7, 0.7), 10.0),
    "green rubber": ((0.0, 0.05, 0.0), (0.4, 0.5, 0.4), (0.04, 0.7, 0.04), 10.0),
    "red rubber": ((0.05, 0.0, 0.0), (0.5, 0.4, 0.4), (0.7, 0.04, 0.04), 10.0),
    "white rubber": ((0.05, 0.05, 0.05), (0.5, 0.5, 0.5), (0.7, 0.7, 0.7), 10.0),
    "yellow rubber": ((0.05, 0.05, 0.0), (0.5, 0.5, 0.4), (0.7, 0.7, 0.04), 10.0),
    "metal": ((0.1, 0.1, 0.1), (0.2, 0.2, 0.2), (0.6, 0.6, 0.6), 80.0),
    "plastic": ((0.1, 0.1, 0.1), (0.5, 0.5, 0.5), (0.3, 0.3, 0.3), 32.0),
    "planet": ((0.1, 0.1, 0.1), (0.8, 0.8, 0.8), (0.0, 0.0, 0.0), 0.0),
}


@dataclass(frozen=True)
class Material:
    """OpenGL's glMaterial quantities (defaults: OpenGL's)."""

    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ambient: tuple[float, float, float] = (0.2, 0.2, 0.2)
    diffuse: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: float = 0.0
    opacity: float = 1.0


def preset(name: str) -> Material:
    """The preset called `name`; case, `_` and `-` are forgiven as glint does."""
    key = "".join(" " if c in "_-" else c.lower() for c in name.strip())
    if key not in PRESETS:
        raise SceneError(f"unknown material preset {name!r}; known: {', '.join(PRESETS)}")
    a, d, s, n = PRESETS[key]
    return Material(ambient=a, diffuse=d, specular=s, shininess=n)


# ---------------------------------------------------------------------------
# Lights


@dataclass(frozen=True)
class Light:
    """A non-ambient light in world space, with OpenGL's per-light parameters.

    `position` is homogeneous: w = 0 for a directional light (xyz = the unit
    vector towards the light, i.e. minus the direction it travels), w = 1 for
    point and spot lights. `spot_cutoff` is 180 (OpenGL's "not a spot") for
    directional and point lights.

    An area light (`kind` "rect" or "disk", issue 17; only the Mitsuba suite
    renders them, OpenGL has none) has its centre in `position` (w = 1), its
    radiance in `diffuse` and `specular`, the edges `u`, `v` of a rect, the
    unit `normal` and `radius` of a disk, and `two_sided`.
    """

    kind: str
    position: tuple[float, float, float, float]
    ambient: tuple[float, float, float] = (0.0, 0.0, 0.0)
    diffuse: tuple[float, float, float] = (1.0, 1.0, 1.0)
    specular: tuple[float, float, float] = (1.0, 1.0, 1.0)
    spot_direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    spot_cutoff: float = 180.0
    spot_exponent: float = 0.0
    attenuation: tuple[float, float, float] = (1.0, 0.0, 0.0)
    u: tuple[float, float, float] = (0.0, 0.0, 0.0)
    v: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] = (0.0, 0.0, -1.0)
    radius: float = 0.0
    two_sided: bool = False

    @property
    def is_area(self) -> bool:
        return self.kind in ("rect", "disk")


# ---------------------------------------------------------------------------
# The scene


class SceneError(ValueError):
    """A scene the reference cannot render as glint would; the message says why."""


@dataclass
class Object:
    """One mesh placed in the world with one material."""

    name: str
    mesh: Mesh
    material: Material
    world_from_object: np.ndarray  # 4x4 float64


@dataclass
class Scene:
    """A glint scene as the Mesa reference needs it."""

    width: int = 800
    height: int = 600
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)
    samples: int = 1
    output: str = "none"
    transparent: bool = False
    model: str = "blinn-phong"
    interpolation: str = "phong"
    local_viewer: bool = True
    two_sided: bool = False
    cull: str = "back"
    projection: str = "perspective"
    eye: tuple[float, float, float] = (0.0, 1.0, 5.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov_y: float = 45.0
    ortho_height: float = 2.0
    near: float = 0.1
    far: float = 100.0
    global_ambient: tuple[float, float, float] = (0.0, 0.0, 0.0)
    lights: list[Light] = field(default_factory=list)
    objects: list[Object] = field(default_factory=list)

    def view_from_world(self) -> np.ndarray:
        """gluLookAt(eye, target, up) as a float64 4x4 matrix."""
        return look_at(self.eye, self.target, self.up)

    def clip_from_view(self) -> np.ndarray:
        """gluPerspective (or glOrtho) for this image's aspect ratio."""
        aspect = self.width / self.height
        if self.projection == "perspective":
            return perspective(self.fov_y, aspect, self.near, self.far)
        h = 0.5 * self.ortho_height
        return orthographic(-h * aspect, h * aspect, -h, h, self.near, self.far)


# ---------------------------------------------------------------------------
# Matrices (float64, column vectors: p' = M p)


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = float(np.linalg.norm(v))
    if not math.isfinite(n) or n == 0.0:
        raise SceneError(f"{what}: must be a non-zero finite vector, got {list(v)}")
    return v / n


def look_at(eye, target, up) -> np.ndarray:
    """The rigid world-to-eye transform of gluLookAt: the eye at the origin
    looking down -z, `up` projected to +y."""
    eye = np.asarray(eye, dtype=np.float64)
    f = _unit(np.asarray(target, dtype=np.float64) - eye, "camera: target - eye")
    s = np.cross(f, _unit(up, "camera.up"))
    if np.linalg.norm(s) < 1e-12:
        raise SceneError("camera.up: parallel to the view direction")
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective's matrix (NDC z = -1 at the near plane)."""
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """glOrtho's matrix."""
    m = np.identity(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 3] = -(far + near) / (far - near)
    return m


def rotation(axis: str, degrees: float) -> np.ndarray:
    """A 4x4 rotation about the x, y or z axis (right-handed, counter-clockwise
    looking down the axis towards the origin)."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m = np.identity(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def world_from_object(translate=(0.0, 0.0, 0.0), rotate=(0.0, 0.0, 0.0), scale=1.0) -> np.ndarray:
    """T * Rz * Ry * Rx * S: scale, then rotate about x, y, z, then translate."""
    t = np.identity(4)
    t[:3, 3] = translate
    sv = np.broadcast_to(np.asarray(scale, dtype=np.float64), (3,))
    if np.any(sv == 0.0):
        raise SceneError(f"scale: no component may be 0, got {list(sv)}")
    return t @ rotation("z", rotate[2]) @ rotation("y", rotate[1]) @ rotation("x", rotate[0]) @ np.diag([*sv, 1.0])


# ---------------------------------------------------------------------------
# Reading


def _check_keys(table: Mapping[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise SceneError(f"{where}: unknown field(s) {', '.join(unknown)}; known: {', '.join(sorted(allowed))}")


def _vec(table, key, default, where, n=3) -> tuple[float, ...]:
    value = table.get(key, default)
    try:
        out = tuple(float(x) for x in value)
    except TypeError as err:
        raise SceneError(f"{where}.{key}: expected {n} numbers, got {value!r}") from err
    if len(out) != n or not all(math.isfinite(x) for x in out):
        raise SceneError(f"{where}.{key}: expected {n} finite numbers, got {value!r}")
    return out


def _num(table, key, default, where, lo=-math.inf, hi=math.inf) -> float:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SceneError(f"{where}.{key}: expected a finite number, got {value!r}")
    if not lo <= value <= hi:
        raise SceneError(f"{where}.{key}: must be in [{lo}, {hi}], got {value}")
    return float(value)


def _choice(table, key, default, allowed, where) -> str:
    value = table.get(key, default)
    if value not in allowed:
        raise SceneError(f"{where}.{key}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def _bool(table, key, default, where) -> bool:
    value = table.get(key, default)
    if not isinstance(value, bool):
        raise SceneError(f"{where}.{key}: expected true or false, got {value!r}")
    return value


_MATERIAL_FIELDS = {"preset", "emission", "ambient", "diffuse", "specular", "shininess", "opacity"}


def _material(table: Mapping[str, Any], where: str) -> Material:
    _check_keys(table, _MATERIAL_FIELDS, where)
    base = preset(table["preset"]) if "preset" in table else Material()
    return Material(
        emission=_vec(table, "emission", base.emission, where),
        ambient=_vec(table, "ambient", base.ambient, where),
        diffuse=_vec(table, "diffuse", base.diffuse, where),
        specular=_vec(table, "specular", base.specular, where),
        shininess=_num(table, "shininess", base.shininess, where, 0.0),
        opacity=_num(table, "opacity", base.opacity, where, 0.0, 1.0),
    )


def _light(table: Mapping[str, Any], where: str) -> Light | tuple[float, float, float]:
    kind = _choice(table, "type", None, ("ambient", "directional", "point", "spot", "rect", "disk"), where)
    if kind == "ambient":
        _check_keys(table, {"type", "color"}, where)
        return _vec(table, "color", (0.0, 0.0, 0.0), where)
    if kind in ("rect", "disk"):
        return _area_light(table, kind, where)
    allowed = {"type", "color", "ambient", "diffuse", "specular"}
    allowed |= {"direction"} if kind == "directional" else {"position", "attenuation"}
    if kind == "spot":
        allowed |= {"direction", "cutoff", "exponent"}
    _check_keys(table, allowed, where)
    color = _vec(table, "color", (1.0, 1.0, 1.0), where)
    params: dict[str, Any] = dict(
        kind=kind,
        ambient=_vec(table, "ambient", (0.0, 0.0, 0.0), where),
        diffuse=_vec(table, "diffuse", color, where),
        specular=_vec(table, "specular", color, where),
    )
    if kind == "directional":
        d = _unit(_vec(table, "direction", (0.0, 0.0, -1.0), where), f"{where}.direction")
        params["position"] = (*(-d), 0.0)
    else:
        params["position"] = (*_vec(table, "position", (0.0, 0.0, 0.0), where), 1.0)
        att = _vec(table, "attenuation", (1.0, 0.0, 0.0), where)
        if min(att) < 0.0 or max(att) == 0.0:
            raise SceneError(f"{where}.attenuation: each >= 0 and not all 0, got {list(att)}")
        params["attenuation"] = att
    if kind == "spot":
        params["spot_direction"] = tuple(_unit(_vec(table, "direction", (0.0, 0.0, -1.0), where), f"{where}.direction"))
        cutoff = _num(table, "cutoff", 90.0, where, 0.0, 90.0)
        if cutoff == 0.0:
            raise SceneError(f"{where}.cutoff: must be in (0, 90], got 0")
        params["spot_cutoff"] = cutoff
        params["spot_exponent"] = _num(table, "exponent", 0.0, where, 0.0, 128.0)
    return Light(**params)


def _area_light(table: Mapping[str, Any], kind: str, where: str) -> Light:
    """A rect (`position` its centre, edges `u`, `v`) or disk (`position`,
    `direction` its normal, `radius`) light of radiance `color`."""
    shape = {"u", "v"} if kind == "rect" else {"direction", "radius"}
    _check_keys(table, {"type", "color", "position", "two_sided"} | shape, where)
    for key in ("u", "v") if kind == "rect" else ("radius",):
        if key not in table:
            raise SceneError(f"{where}: a {kind} light needs `{key}`")
    color = _vec(table, "color", (1.0, 1.0, 1.0), where)
    params: dict[str, Any] = dict(
        kind=kind,
        position=(*_vec(table, "position", (0.0, 0.0, 0.0), where), 1.0),
        diffuse=color,
        specular=color,
        two_sided=bool(table.get("two_sided", False)),
    )
    if kind == "rect":
        params["u"], params["v"] = _vec(table, "u", None, where), _vec(table, "v", None, where)
        params["normal"] = tuple(_unit(np.cross(params["u"], params["v"]), f"{where}: u x v"))
    else:
        params["normal"] = tuple(_unit(_vec(table, "direction", (0.0, 0.0, -1.0), where), f"{where}.direction"))
        params["radius"] = _num(table, "radius", None, where, 0.0)
        if params["radius"] <= 0.0:
            raise SceneError(f"{where}.radius: must be > 0")
    return Light(**params)


def parse_scene(doc: Mapping[str, Any], meshes: Mapping[str, Mesh] | str | Path | None = None) -> Scene:
    """The scene described by `doc` (a parsed glint scene TOML).

    `meshes` supplies the objects' `mesh` files: a mapping from the `mesh`
    string to a Mesh, or the directory the paths are relative to (the scene
    file's; default: the current directory), from which OBJ files are read.
    """
    _check_keys(doc, {"image", "shading", "camera", "lights", "materials", "objects"}, "scene")
    s = Scene()
    image = doc.get("image", {})
    _check_keys(image, {"width", "height", "background", "samples", "output", "transparent"}, "image")
    s.width = int(_num(image, "width", s.width, "image", 1, 16384))
    s.height = int(_num(image, "height", s.height, "image", 1, 16384))
    s.background = _vec(image, "background", s.background, "image")
    s.samples = int(_choice(image, "samples", 1, (1, 2, 4), "image"))
    s.output = _choice(image, "output", "none", ("none", "srgb"), "image")
    s.transparent = _bool(image, "transparent", False, "image")

    shading = doc.get("shading", {})
    _check_keys(shading, {"model", "interpolation", "local_viewer", "two_sided", "cull"}, "shading")
    s.model = _choice(shading, "model", s.model, ("blinn-phong", "phong", "lambert"), "shading")
    s.interpolation = _choice(shading, "interpolation", s.interpolation, ("flat", "gouraud", "phong"), "shading")
    s.local_viewer = _bool(shading, "local_viewer", s.local_viewer, "shading")
    s.two_sided = _bool(shading, "two_sided", s.two_sided, "shading")
    s.cull = _choice(shading, "cull", s.cull, ("back", "front", "none"), "shading")

    camera = doc.get("camera", {})
    _check_keys(camera, {"projection", "eye", "target", "up", "fov_y", "height", "near", "far"}, "camera")
    s.projection = _choice(camera, "projection", s.projection, ("perspective", "orthographic"), "camera")
    s.eye = _vec(camera, "eye", s.eye, "camera")
    s.target = _vec(camera, "target", s.target, "camera")
    s.up = _vec(camera, "up", s.up, "camera")
    s.fov_y = _num(camera, "fov_y", s.fov_y, "camera", 1e-6, 180.0 - 1e-6)
    s.ortho_height = _num(camera, "height", s.ortho_height, "camera", 1e-12)
    s.near = _num(camera, "near", s.near, "camera", 1e-12)
    s.far = _num(camera, "far", s.far, "camera", s.near * (1 + 1e-9))
    s.view_from_world()  # validates eye, target and up

    ambient = np.zeros(3)
    for j, table in enumerate(doc.get("lights", [])):
        light = _light(table, f"lights[{j}]")
        if isinstance(light, Light):
            s.lights.append(light)
        else:
            ambient += light
    s.global_ambient = tuple(float(x) for x in ambient)

    named = {name: _material(t, f"materials.{name}") for name, t in doc.get("materials", {}).items()}
    if isinstance(meshes, (str, Path)) or meshes is None:
        base_dir = Path(meshes) if meshes is not None else Path.cwd()
        cache: dict[str, Mesh] = {}

        def mesh_of(path: str) -> Mesh:
            if path not in cache:
                cache[path] = read_obj(base_dir / path)
            return cache[path]
    else:

        def mesh_of(path: str) -> Mesh:
            if path not in meshes:
                raise SceneError(f"mesh {path!r}: not among the meshes given ({', '.join(meshes)})")
            return meshes[path]

    for i, table in enumerate(doc.get("objects", [])):
        where = f"objects[{i}]"
        _check_keys(table, {"mesh", "shape", "material", "translate", "rotate", "scale", "matrix", "name"}, where)
        if "shape" in table or "mesh" not in table:
            raise SceneError(
                f'{where}: the conformance suite needs `mesh = "file.obj"` (built-in shapes would have to match '
                "glint's own tessellation; write the mesh with conformance/meshes.py instead)"
            )
        mesh = mesh_of(table["mesh"])
        m = table.get("material")
        if m is None:
            if mesh.has_mtl:
                raise SceneError(
                    f"{where}: the OBJ names MTL materials, which the reference does not read; give `material`"
                )
            material = Material()
        elif isinstance(m, str):
            material = named[m] if m in named else preset(m)
        elif isinstance(m, dict):
            material = _material(m, f"{where}.material")
        else:
            raise SceneError(f"{where}.material: expected a name or a table, got {m!r}")
        if "matrix" in table:
            if {"translate", "rotate", "scale"} & set(table):
                raise SceneError(f"{where}: `matrix` excludes translate/rotate/scale")
            mat = np.asarray(table["matrix"], dtype=np.float64)
            if mat.shape != (16,) or not np.all(np.isfinite(mat)):
                raise SceneError(f"{where}.matrix: expected 16 finite numbers (row-major)")
            mat = mat.reshape(4, 4)
            if not np.array_equal(mat[3], [0.0, 0.0, 0.0, 1.0]) or abs(np.linalg.det(mat[:3, :3])) < 1e-30:
                raise SceneError(f"{where}.matrix: must be affine (last row 0 0 0 1) and invertible")
        else:
            scale = table.get("scale", 1.0)
            scale = (
                _num(table, "scale", 1.0, where) if not isinstance(scale, list) else _vec(table, "scale", None, where)
            )
            mat = world_from_object(
                _vec(table, "translate", (0.0, 0.0, 0.0), where), _vec(table, "rotate", (0.0, 0.0, 0.0), where), scale
            )
        s.objects.append(Object(str(table.get("name", table["mesh"])), mesh, material, mat))
    return s


def load_scene(path: str | Path) -> tuple[dict, Scene]:
    """Read a scene TOML file: its raw dict and the Scene (meshes relative to it)."""
    path = Path(path)
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    try:
        return doc, parse_scene(doc, path.parent)
    except SceneError as err:
        raise SceneError(f"{path}: {err}") from None

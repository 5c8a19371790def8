"""Type stubs of the compiled module glint._glint (crates/glint-py)."""

from os import PathLike
from typing import Any, Dict, Iterable, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Vector = Union[Sequence[float], npt.NDArray[Any]]
Color = Union[float, Sequence[float], npt.NDArray[Any]]
Matrix4 = Union[Sequence[Sequence[float]], npt.NDArray[Any]]
Tuple3 = Tuple[float, float, float]
Bounds = Tuple[Tuple3, Tuple3]
StrPath = Union[str, "PathLike[str]"]
AovName = Literal["depth", "normal", "alpha", "object_id", "emission", "ambient", "diffuse", "specular", "shadow"]
# The enum strings (matched case-insensitively, `_` read as `-`).
Interpolation = Literal["flat", "gouraud", "phong"]
Model = Literal["blinn-phong", "phong", "lambert"]
Cull = Literal["back", "front", "none"]
Output = Literal["none", "srgb"]
ShapeName = Literal["sphere", "icosphere", "cube", "plane", "torus", "cylinder", "teapot"]

class SceneError(ValueError):
    """A scene, scene file, mesh file or value glint cannot use (one line naming file, line, field)."""

class Material:
    """OpenGL's material coefficients and the reflectance model's parameters.

    Colours: three numbers (linear RGB) or one (a grey). ``model`` is a model
    name of the scene format ("blinn-phong", "cook-torrance", "ward", ...);
    the other keywords are that model's parameters (docs/scene-format.md).
    For ``model="gooch"``, ``alpha`` is Gooch's alpha.
    """

    def __init__(
        self,
        diffuse: Optional[Color] = None,
        ambient: Optional[Color] = None,
        specular: Optional[Color] = None,
        emission: Optional[Color] = None,
        shininess: Optional[float] = None,
        opacity: Optional[float] = None,
        *,
        model: Optional[str] = None,
        distribution: Optional[str] = None,
        alpha: Optional[Union[float, Sequence[float]]] = None,
        roughness: Optional[Union[float, Sequence[float]]] = None,
        geometry: Optional[str] = None,
        ior: Optional[Color] = None,
        extinction: Optional[Color] = None,
        conductor: Optional[str] = None,
        form: Optional[str] = None,
        sigma: Optional[float] = None,
        cool: Optional[Color] = None,
        warm: Optional[Color] = None,
        beta: Optional[float] = None,
        bands: Optional[int] = None,
        thresholds: Optional[Sequence[float]] = None,
        rim: Optional[float] = None,
    ) -> None: ...
    @staticmethod
    def metallic_roughness(base_color: Color, metallic: float, roughness: float) -> Material: ...
    @staticmethod
    def preset(
        name: str,
        *,
        diffuse: Optional[Color] = None,
        ambient: Optional[Color] = None,
        specular: Optional[Color] = None,
        emission: Optional[Color] = None,
        shininess: Optional[float] = None,
        opacity: Optional[float] = None,
        model: Optional[str] = None,
        distribution: Optional[str] = None,
        alpha: Optional[Union[float, Sequence[float]]] = None,
        roughness: Optional[Union[float, Sequence[float]]] = None,
        geometry: Optional[str] = None,
        ior: Optional[Color] = None,
        extinction: Optional[Color] = None,
        conductor: Optional[str] = None,
        form: Optional[str] = None,
        sigma: Optional[float] = None,
        cool: Optional[Color] = None,
        warm: Optional[Color] = None,
        beta: Optional[float] = None,
        bands: Optional[int] = None,
        thresholds: Optional[Sequence[float]] = None,
        rim: Optional[float] = None,
    ) -> Material: ...
    @staticmethod
    def presets() -> List[str]: ...
    def replace(
        self,
        *,
        diffuse: Optional[Color] = None,
        ambient: Optional[Color] = None,
        specular: Optional[Color] = None,
        emission: Optional[Color] = None,
        shininess: Optional[float] = None,
        opacity: Optional[float] = None,
        model: Optional[str] = None,
        distribution: Optional[str] = None,
        alpha: Optional[Union[float, Sequence[float]]] = None,
        roughness: Optional[Union[float, Sequence[float]]] = None,
        geometry: Optional[str] = None,
        ior: Optional[Color] = None,
        extinction: Optional[Color] = None,
        conductor: Optional[str] = None,
        form: Optional[str] = None,
        sigma: Optional[float] = None,
        cool: Optional[Color] = None,
        warm: Optional[Color] = None,
        beta: Optional[float] = None,
        bands: Optional[int] = None,
        thresholds: Optional[Sequence[float]] = None,
        rim: Optional[float] = None,
    ) -> Material: ...
    @property
    def diffuse(self) -> Tuple3: ...
    @property
    def ambient(self) -> Tuple3: ...
    @property
    def specular(self) -> Tuple3: ...
    @property
    def emission(self) -> Tuple3: ...
    @property
    def shininess(self) -> float: ...
    @property
    def opacity(self) -> float: ...
    @property
    def model(self) -> Optional[str]: ...
    @property
    def alpha(self) -> Tuple[float, float]: ...

def _brdf(material: Union[Material, str], l: Any, v: Any, n: Any, t: Any) -> Any: ...
def _light_response(material: Union[Material, str], l: Any, v: Any, n: Any, t: Any) -> Any: ...

class AmbientLight:
    """Adds ``color`` to the global ambient."""

    def __init__(self, color: Color) -> None: ...
    @property
    def color(self) -> Tuple3: ...

class DirectionalLight:
    """A light at infinity; ``direction`` is the way the light travels."""

    def __init__(
        self,
        direction: Optional[Vector] = None,
        color: Optional[Color] = None,
        *,
        ambient: Optional[Color] = None,
        diffuse: Optional[Color] = None,
        specular: Optional[Color] = None,
        shadows: bool = False,
    ) -> None: ...
    @property
    def direction(self) -> Tuple3: ...
    @property
    def ambient(self) -> Tuple3: ...
    @property
    def diffuse(self) -> Tuple3: ...
    @property
    def specular(self) -> Tuple3: ...
    @property
    def shadows(self) -> bool: ...

class PointLight:
    """A point light; attenuation ``1 / (a + b r + c r^2)``."""

    def __init__(
        self,
        position: Optional[Vector] = None,
        color: Optional[Color] = None,
        *,
        ambient: Optional[Color] = None,
        diffuse: Optional[Color] = None,
        specular: Optional[Color] = None,
        attenuation: Optional[Vector] = None,
        range: Optional[float] = None,
        shadows: bool = False,
    ) -> None: ...
    @property
    def position(self) -> Tuple3: ...
    @property
    def attenuation(self) -> Tuple3: ...
    @property
    def range(self) -> Optional[float]: ...
    @property
    def ambient(self) -> Tuple3: ...
    @property
    def diffuse(self) -> Tuple3: ...
    @property
    def specular(self) -> Tuple3: ...
    @property
    def shadows(self) -> bool: ...

class SpotLight:
    """A point light restricted to a cone of half-angle ``cutoff`` degrees around ``direction``."""

    def __init__(
        self,
        position: Optional[Vector] = None,
        direction: Optional[Vector] = None,
        cutoff: float = 90.0,
        exponent: float = 0.0,
        color: Optional[Color] = None,
        *,
        ambient: Optional[Color] = None,
        diffuse: Optional[Color] = None,
        specular: Optional[Color] = None,
        attenuation: Optional[Vector] = None,
        inner_cutoff: Optional[float] = None,
        range: Optional[float] = None,
        shadows: bool = False,
    ) -> None: ...
    @property
    def position(self) -> Tuple3: ...
    @property
    def direction(self) -> Tuple3: ...
    @property
    def cutoff(self) -> float: ...
    @property
    def exponent(self) -> float: ...
    @property
    def inner_cutoff(self) -> Optional[float]: ...
    @property
    def range(self) -> Optional[float]: ...
    @property
    def attenuation(self) -> Tuple3: ...
    @property
    def ambient(self) -> Tuple3: ...
    @property
    def diffuse(self) -> Tuple3: ...
    @property
    def specular(self) -> Tuple3: ...
    @property
    def shadows(self) -> bool: ...

class RectLight:
    """A rectangle ``position + s u + t v`` (``s``, ``t`` in [-1/2, 1/2]) of radiance ``color``.

    It emits on the side ``u x v`` points to (both with ``two_sided``) and is
    not drawn. Its Lambert term is exact; its specular lobe and, with
    ``shadows``, its soft shadows are summed over ``shadow_samples`` points.
    """

    def __init__(
        self,
        position: Vector,
        u: Vector,
        v: Vector,
        color: Optional[Color] = None,
        *,
        two_sided: bool = False,
        shadows: bool = False,
        shadow_samples: int = 64,
    ) -> None: ...
    @property
    def position(self) -> Tuple3: ...
    @property
    def u(self) -> Tuple3: ...
    @property
    def v(self) -> Tuple3: ...
    @property
    def color(self) -> Tuple3: ...
    @property
    def two_sided(self) -> bool: ...
    @property
    def shadows(self) -> bool: ...
    @property
    def shadow_samples(self) -> int: ...

class DiskLight:
    """A disk of centre ``position``, normal ``direction`` and ``radius`` that emits radiance ``color``."""

    def __init__(
        self,
        position: Vector,
        direction: Vector,
        radius: float,
        color: Optional[Color] = None,
        *,
        two_sided: bool = False,
        shadows: bool = False,
        shadow_samples: int = 64,
    ) -> None: ...
    @property
    def position(self) -> Tuple3: ...
    @property
    def direction(self) -> Tuple3: ...
    @property
    def radius(self) -> float: ...
    @property
    def color(self) -> Tuple3: ...
    @property
    def two_sided(self) -> bool: ...
    @property
    def shadows(self) -> bool: ...
    @property
    def shadow_samples(self) -> int: ...

Light = Union[AmbientLight, DirectionalLight, PointLight, SpotLight, RectLight, DiskLight]

class Mesh:
    """An immutable indexed triangle mesh in object space."""

    def __init__(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
        *,
        texcoords: Optional[npt.ArrayLike] = None,
    ) -> None:
        """``texcoords``: (N, 2) texture coordinates (s, t), t = 0 at the
        image's bottom row (OpenGL's and OBJ's convention)."""
        ...
    @staticmethod
    def load_obj(path: StrPath) -> Mesh: ...
    @staticmethod
    def load(path: StrPath, smooth: Union[bool, float, None] = None) -> Mesh:
        """Read a .obj, .ply, .stl, .gltf or .glb file (chosen by extension); ``smooth``:
        True or a crease angle in degrees welds vertices and gives smooth
        angle-weighted normals. Tolerated defects raise ``UserWarning``s."""
        ...
    @staticmethod
    def sphere(radius: float = 1.0, segments: int = 64, rings: int = 32) -> Mesh: ...
    @staticmethod
    def icosphere(radius: float = 1.0, subdivisions: int = 3) -> Mesh: ...
    @staticmethod
    def cube(size: float = 1.0) -> Mesh: ...
    @staticmethod
    def plane(size: float = 2.0, subdivisions: int = 1) -> Mesh: ...
    @staticmethod
    def torus(
        major_radius: float = 1.0, minor_radius: float = 0.25, major_segments: int = 64, minor_segments: int = 32
    ) -> Mesh: ...
    @staticmethod
    def cylinder(radius: float = 0.5, height: float = 1.0, segments: int = 64) -> Mesh: ...
    @staticmethod
    def teapot(subdivisions: int = 8) -> Mesh: ...
    @property
    def vertices(self) -> npt.NDArray[np.float32]: ...
    @property
    def normals(self) -> npt.NDArray[np.float32]: ...
    @property
    def colors(self) -> Optional[npt.NDArray[np.float32]]: ...
    @property
    def texcoords(self) -> Optional[npt.NDArray[np.float32]]:
        """(N, 2) texture coordinates (s, t), or None."""
        ...
    @property
    def faces(self) -> npt.NDArray[np.uint32]: ...
    @property
    def face_materials(self) -> Optional[npt.NDArray[np.uint32]]: ...
    @property
    def material_names(self) -> List[str]: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    def bounds(self) -> Optional[Bounds]: ...
    def __reduce__(self) -> Any: ...

class Camera:
    """A camera: look-at (perspective or orthographic) or fixed matrices (OpenCV / OpenGL)."""

    @staticmethod
    def look_at(
        eye: Vector,
        target: Vector,
        up: Optional[Vector] = None,
        fov_y: float = 45.0,
        near: float = 0.1,
        far: float = 100.0,
        width: Optional[int] = None,
        height: Optional[int] = None,
    ) -> Camera: ...
    @staticmethod
    def orthographic(
        eye: Vector,
        target: Vector,
        up: Optional[Vector] = None,
        view_height: float = 2.0,
        near: float = 0.1,
        far: float = 100.0,
        width: Optional[int] = None,
        height: Optional[int] = None,
    ) -> Camera: ...
    @staticmethod
    def from_opencv(
        K: npt.ArrayLike,
        R: npt.ArrayLike,
        t: npt.ArrayLike,
        width: int,
        height: int,
        near: float = 0.1,
        far: float = 100.0,
    ) -> Camera: ...
    @staticmethod
    def from_opengl(
        view: Matrix4, projection: Matrix4, width: Optional[int] = None, height: Optional[int] = None
    ) -> Camera: ...
    def with_size(self, width: int, height: int) -> Camera: ...
    def to_opengl(
        self, width: Optional[int] = None, height: Optional[int] = None
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def to_opencv(
        self, width: Optional[int] = None, height: Optional[int] = None
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def project(
        self, points: npt.ArrayLike, width: Optional[int] = None, height: Optional[int] = None
    ) -> npt.NDArray[np.float64]: ...
    @property
    def width(self) -> Optional[int]: ...
    @property
    def height(self) -> Optional[int]: ...
    @property
    def eye(self) -> Tuple3: ...
    @property
    def kind(self) -> Literal["perspective", "orthographic", "matrices"]: ...

class Scene:
    """Objects, lights, a camera and the image and shading settings."""

    def __init__(
        self,
        *,
        width: int = 800,
        height: int = 600,
        background: Optional[Color] = None,
        samples: int = 1,
        output: Output = "none",
        transparent: bool = False,
        interpolation: Interpolation = "phong",
        model: Model = "blinn-phong",
        local_viewer: bool = True,
        two_sided: bool = False,
        cull: Cull = "back",
        camera: Optional[Camera] = None,
        outline: Optional[Dict[str, Any]] = None,
    ) -> None:
        """``outline``: None or ``{"width": 1, "color": (0, 0, 0)}``, the
        scene file's ``[image] outline`` (silhouette and crease lines)."""
        ...
    @staticmethod
    def load(path: StrPath, view: Optional[Tuple[float, float]] = None) -> Scene:
        """A scene file (.toml, .json), or a mesh file (.obj .ply .stl .gltf
        .glb) framed and lit as ``glint render`` does it: the file's camera,
        lights and materials where it has them; ``view=(azimuth, elevation)``
        in degrees frames it from there."""
    @staticmethod
    def from_toml(text: str, base_dir: Optional[StrPath] = None) -> Scene: ...
    @staticmethod
    def from_json(text: str, base_dir: Optional[StrPath] = None) -> Scene: ...
    @staticmethod
    def demo() -> Scene: ...
    def save(self, path: StrPath) -> None: ...
    def add_mesh(
        self,
        mesh: Any,
        faces: Optional[npt.ArrayLike] = None,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
        *,
        material: Union[None, str, Material, List[Union[str, Material]]] = None,
        transform: Optional[Matrix4] = None,
        name: Optional[str] = None,
        tangent: Optional[Sequence[float]] = None,
    ) -> int: ...
    def add_shape(
        self,
        shape: ShapeName,
        *,
        material: Union[None, str, Material, List[Union[str, Material]]] = None,
        transform: Optional[Matrix4] = None,
        name: Optional[str] = None,
        tangent: Optional[Sequence[float]] = None,
        **params: Any,
    ) -> int: ...
    def add_light(self, light: Light) -> int: ...
    def clear_lights(self) -> None: ...
    @property
    def lights(self) -> List[Light]: ...
    @property
    def object_names(self) -> List[str]: ...
    def mesh(self, index: int) -> Mesh: ...
    def __len__(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    def bounds(self) -> Optional[Bounds]: ...
    def prepare(self) -> None: ...
    def copy(self) -> Scene: ...
    camera: Camera
    width: int
    height: int
    background: Tuple3
    samples: int
    output: Output
    transparent: bool
    outline: Optional[Dict[str, Any]]
    interpolation: Interpolation
    model: Model
    local_viewer: bool
    two_sided: bool
    cull: Cull
    def __reduce__(self) -> Any: ...

class Frame:
    """A rendered picture: colour and the AOVs asked for, as NumPy arrays."""

    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def rgba(self) -> npt.NDArray[np.float32]: ...
    @property
    def color(self) -> npt.NDArray[np.float32]: ...
    @property
    def aov_names(self) -> List[str]: ...
    def aov(self, name: AovName) -> npt.NDArray[Any]: ...
    @property
    def depth(self) -> npt.NDArray[np.float32]: ...
    @property
    def normal(self) -> npt.NDArray[np.float32]: ...
    @property
    def alpha(self) -> npt.NDArray[np.float32]: ...
    @property
    def object_id(self) -> npt.NDArray[np.int32]: ...
    @property
    def emission(self) -> npt.NDArray[np.float32]: ...
    @property
    def ambient(self) -> npt.NDArray[np.float32]: ...
    @property
    def diffuse(self) -> npt.NDArray[np.float32]: ...
    @property
    def specular(self) -> npt.NDArray[np.float32]: ...
    @property
    def shadow(self) -> npt.NDArray[np.float32]: ...
    def rgba8(self) -> npt.NDArray[np.uint8]: ...
    def save(self, path: StrPath, aovs: bool = False) -> None: ...
    def save_aov(self, name: AovName, path: StrPath) -> None: ...
    def _repr_png_(self) -> bytes: ...
    @property
    def stats(self) -> Dict[str, int]: ...
    def __array__(self, dtype: Any = None, copy: Optional[bool] = None) -> npt.NDArray[Any]: ...
    def __reduce__(self) -> Any: ...

AovsArg = Union[None, str, Iterable[str]]

def render(
    scene: Scene,
    camera: Optional[Camera] = None,
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    interpolation: Optional[Interpolation] = None,
    model: Optional[Model] = None,
    samples: Optional[int] = None,
    aovs: AovsArg = None,
    background: Optional[Color] = None,
    output: Optional[Output] = None,
    transparent: Optional[bool] = None,
    local_viewer: Optional[bool] = None,
    two_sided: Optional[bool] = None,
    cull: Optional[Cull] = None,
    max_memory: Union[None, str, int] = None,
    threads: Optional[int] = None,
) -> Frame: ...
def render_views(
    scene: Scene,
    cameras: Iterable[Camera],
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    interpolation: Optional[Interpolation] = None,
    model: Optional[Model] = None,
    samples: Optional[int] = None,
    aovs: AovsArg = None,
    background: Optional[Color] = None,
    output: Optional[Output] = None,
    transparent: Optional[bool] = None,
    local_viewer: Optional[bool] = None,
    two_sided: Optional[bool] = None,
    cull: Optional[Cull] = None,
    max_memory: Union[None, str, int] = None,
    threads: Optional[int] = None,
) -> List[Frame]: ...
def transform(
    translate: Optional[Vector] = None, rotate: Optional[Vector] = None, scale: Union[None, float, Vector] = None
) -> npt.NDArray[np.float64]: ...
def thread_count() -> int: ...
def set_threads(threads: Optional[int]) -> None: ...
def cpu() -> Literal["avx2", "baseline"]: ...

# glint.dataset's Rust half (see python/glint/dataset.py for the options).
def _dataset_plan(
    source: str,
    out: str,
    config: Optional[str] = None,
    views: Optional[int] = None,
    pattern: Optional[str] = None,
    azimuths: Optional[int] = None,
    elevations: Any = None,
    radius: Any = None,
    fov: Any = None,
    seed: Optional[int] = None,
    size: Any = None,
    samples: Optional[int] = None,
    passes: Any = None,
    bit_depth: Optional[int] = None,
    depth_scale: Optional[float] = None,
    cameras: Any = None,
    png_compression: Optional[str] = None,
    lights: Optional[str] = None,
    light_count: Any = None,
    light_intensity: Any = None,
    light_spread: Optional[float] = None,
    light_tint: Optional[float] = None,
    materials: Any = None,
    shard: Any = None,
) -> Tuple[str, List[Tuple[str, str]]]: ...
def _dataset_object(
    id: str, path: str, config: str, out: str, max_memory: Union[str, int, None] = None, threads: Optional[int] = None
) -> Dict[str, Any]: ...
def _dataset_append_log(out: str, lines: List[str]) -> None: ...

"""glint: a headless CPU renderer of OpenGL-style Blinn-Phong shading.

NumPy in, NumPy out; no GPU, no OpenGL, no display. Build a scene from a
scene file (``glint.Scene.load("scene.toml")``) or in code (meshes from NumPy
arrays, trimesh meshes or built-in shapes; materials; the four OpenGL light
types), pick a camera (look-at, or converted from OpenCV intrinsics or
OpenGL matrices) and render::

    import glint, trimesh
    scene = glint.Scene(width=640, height=480)
    scene.add_mesh(trimesh.creation.icosphere(), material="brass")
    scene.add_light(glint.DirectionalLight((-1, -1, -1)))
    glint.render(scene, glint.fit_camera(scene)).save("sphere.png")

See docs/python.md (the guide) and docs/cameras.md (camera conventions).
"""

from ._glint import (
    AmbientLight,
    Camera,
    DirectionalLight,
    DiskLight,
    Frame,
    Material,
    Mesh,
    PointLight,
    RectLight,
    Scene,
    SceneError,
    SpotLight,
    __version__,
    cpu,
    _brdf,
    _light_response,
    render,
    render_views,
    set_threads,
    thread_count,
    transform,
)
from ._cameras import fit_camera, orbit_cameras
from . import dataset


def brdf(material, l, v, n=(0.0, 0.0, 1.0), t=(1.0, 0.0, 0.0)):
    """The reflectance ``f_r(l, v)`` of ``material`` (no cosine), per RGB channel.

    ``l`` (towards the light), ``v`` (towards the viewer), the normal ``n``
    and the tangent ``t`` (projected onto the surface, for the anisotropic
    models) are unit vectors, arrays of shape (..., 3) that broadcast
    together; the result has their broadcast shape, float32, 0 where
    ``n . l <= 0``. Under glint's lights a BRDF contributes
    ``pi f_r (N.L) C``, so Lambert's ``k_d / pi`` is OpenGL's diffuse term.
    Gooch and toon are not reflectance functions: ``ValueError``.
    """
    return _rows(_brdf, material, l, v, n, t)


def light_response(material, l, v, n=(0.0, 0.0, 1.0), t=(1.0, 0.0, 0.0)):
    """What one white light of colour 1, unattenuated, adds at a surface of
    ``material``: its diffuse plus specular terms, per RGB channel, exactly
    as the renderer's light loop adds them, for every model.

    The same arrays as :func:`brdf`. For the reflectance functions it is
    ``pi f_r(l, v) (n . l)``; it is also defined for Gooch and toon, which
    have no ``f_r`` (Gooch's cool tone reaches the side turned away from
    the light: the one model with a response where ``n . l <= 0``).
    """
    return _rows(_light_response, material, l, v, n, t)


def _rows(evaluate, material, l, v, n, t):
    import numpy as np

    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (l, v, n, t)))
    shape = arrays[0].shape
    if len(shape) == 0 or shape[-1] != 3:
        raise ValueError(f"l, v, n, t: must have shape (..., 3), got {shape}")
    rows = [np.ascontiguousarray(a.reshape(-1, 3)) for a in arrays]
    return evaluate(material, *rows).reshape(shape)


__all__ = [
    "AmbientLight",
    "Camera",
    "DirectionalLight",
    "DiskLight",
    "Frame",
    "Material",
    "Mesh",
    "PointLight",
    "RectLight",
    "Scene",
    "SceneError",
    "SpotLight",
    "__version__",
    "cpu",
    "brdf",
    "dataset",
    "fit_camera",
    "light_response",
    "orbit_cameras",
    "render",
    "render_views",
    "set_threads",
    "thread_count",
    "transform",
]

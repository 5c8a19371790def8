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
    Frame,
    Material,
    Mesh,
    PointLight,
    Scene,
    SceneError,
    SpotLight,
    __version__,
    cpu,
    render,
    render_views,
    set_threads,
    thread_count,
    transform,
)
from ._cameras import fit_camera, orbit_cameras

__all__ = [
    "AmbientLight",
    "Camera",
    "DirectionalLight",
    "Frame",
    "Material",
    "Mesh",
    "PointLight",
    "Scene",
    "SceneError",
    "SpotLight",
    "__version__",
    "cpu",
    "fit_camera",
    "orbit_cameras",
    "render",
    "render_views",
    "set_threads",
    "thread_count",
    "transform",
]

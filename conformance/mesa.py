"""The Mesa (llvmpipe) reference renderer: glint scenes drawn by OpenGL, headless.

`render_mesa(scene, meshes)` draws a glint scene (the parsed TOML dict) with
Mesa's software OpenGL and returns float32 pictures in glint's layout (row 0 at
the top). Nothing here needs a display or a GPU:

- The context is EGL on Mesa's surfaceless platform (preferred) or OSMesa
  (fallback, or GLINT_MESA_BACKEND=osmesa), a 4.x compatibility-profile context
  on llvmpipe (LIBGL_ALWAYS_SOFTWARE=1, GALLIUM_DRIVER=llvmpipe). Both are
  opened through ctypes before PyOpenGL is imported, because PyOpenGL picks its
  platform (PYOPENGL_PLATFORM) once, at import.
- Pictures go to a framebuffer object: float32 RGBA (GL_RGBA32F) colour
  attachments and a 24-bit depth buffer, read back with glReadPixels as floats.
- Gouraud and flat: OpenGL's fixed-function lighting itself (glLightfv,
  glMaterialfv, glLightModelfv, glShadeModel, GL_NORMALIZE), at most
  GL_MAX_LIGHTS (8) lights.
- Phong: a GLSL program that evaluates the OpenGL 2.1 section 2.14.1 equation
  per fragment in eye space, any number of lights (uniform arrays sized per
  scene). It is checked against a float64 NumPy evaluation by check_shader.py.

Lights are given in world space: they are set with the view matrix as the
modelview (so OpenGL transforms them to eye space as a program would), then
every object is drawn with modelview = view * world_from_object.

A second pass, with the same depth test and ftransform() positions, writes
(object index, triangle index, eye-space depth, opacity) per pixel, for the
comparison's discontinuity mask and the depth output.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import os
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from meshes import Mesh, face_normals, sheets
from scene import Scene, SceneError, parse_scene

os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")
os.environ.setdefault("EGL_PLATFORM", "surfaceless")

# ---------------------------------------------------------------------------
# The context


class MesaUnavailable(RuntimeError):
    """No headless Mesa context could be made; the message says what failed."""


@dataclass
class _Context:
    backend: str
    vendor: str
    renderer: str
    version: str
    glsl: str
    max_lights: int
    max_fragment_uniform_components: int
    handles: tuple  # keeps the library objects and buffers alive


_EGL_NONE = 0x3038
_EGL_OPENGL_API = 0x30A2
_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
_EGL_CONTEXT_MAJOR_VERSION = 0x3098
_EGL_CONTEXT_MINOR_VERSION = 0x30FB
_EGL_CONTEXT_OPENGL_PROFILE_MASK = 0x30FD
_EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT = 0x2
_EGL_RENDERABLE_TYPE = 0x3040
_EGL_OPENGL_BIT = 0x8


def _open_egl() -> tuple:
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    egl = ctypes.CDLL(name, mode=ctypes.RTLD_GLOBAL)
    vp, i32 = ctypes.c_void_p, ctypes.c_int32
    egl.eglGetPlatformDisplay.restype = vp
    egl.eglGetPlatformDisplay.argtypes = [ctypes.c_uint, vp, vp]
    egl.eglGetDisplay.restype = vp
    egl.eglGetDisplay.argtypes = [vp]
    egl.eglInitialize.argtypes = [vp, ctypes.POINTER(i32), ctypes.POINTER(i32)]
    egl.eglBindAPI.argtypes = [ctypes.c_uint]
    egl.eglChooseConfig.argtypes = [vp, ctypes.POINTER(i32), ctypes.POINTER(vp), i32, ctypes.POINTER(i32)]
    egl.eglCreateContext.restype = vp
    egl.eglCreateContext.argtypes = [vp, vp, vp, ctypes.POINTER(i32)]
    egl.eglMakeCurrent.argtypes = [vp, vp, vp, vp]
    egl.eglGetError.restype = i32

    display = egl.eglGetPlatformDisplay(_EGL_PLATFORM_SURFACELESS_MESA, None, None)
    if not display:
        display = egl.eglGetDisplay(None)  # honours EGL_PLATFORM=surfaceless
    major, minor = i32(), i32()
    if not display or not egl.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
        raise MesaUnavailable(f"EGL: no surfaceless display (error 0x{egl.eglGetError():04x})")
    if not egl.eglBindAPI(_EGL_OPENGL_API):
        raise MesaUnavailable("EGL: eglBindAPI(EGL_OPENGL_API) failed: no desktop OpenGL")
    # EGL_KHR_no_config_context lets us pass no config; take one if offered.
    config, count = vp(), i32()
    want = (i32 * 3)(_EGL_RENDERABLE_TYPE, _EGL_OPENGL_BIT, _EGL_NONE)
    if not egl.eglChooseConfig(display, want, ctypes.byref(config), 1, ctypes.byref(count)) or count.value < 1:
        config = vp()
    attrs = (i32 * 7)(
        _EGL_CONTEXT_MAJOR_VERSION,
        3,
        _EGL_CONTEXT_MINOR_VERSION,
        2,
        _EGL_CONTEXT_OPENGL_PROFILE_MASK,
        _EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
        _EGL_NONE,
    )
    context = egl.eglCreateContext(display, config, None, attrs)
    if not context:
        raise MesaUnavailable(f"EGL: no OpenGL 3.2+ compatibility context (error 0x{egl.eglGetError():04x})")
    if not egl.eglMakeCurrent(display, None, None, context):
        raise MesaUnavailable(f"EGL: eglMakeCurrent without a surface failed (error 0x{egl.eglGetError():04x})")
    return (egl, display, context)


_OSMESA_FORMAT = 0x22
_OSMESA_RGBA = 0x1908
_OSMESA_DEPTH_BITS = 0x30
_OSMESA_PROFILE = 0x33
_OSMESA_COMPAT_PROFILE = 0x35
_OSMESA_CONTEXT_MAJOR_VERSION = 0x36
_OSMESA_CONTEXT_MINOR_VERSION = 0x37


def _open_osmesa() -> tuple:
    name = ctypes.util.find_library("OSMesa") or "libOSMesa.so.8"
    try:
        osmesa = ctypes.CDLL(name, mode=ctypes.RTLD_GLOBAL)
    except OSError as err:
        raise MesaUnavailable(f"OSMesa: {err} (apt-get install libosmesa6)") from None
    osmesa.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
    osmesa.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
    osmesa.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_int]
    attrs = (ctypes.c_int * 11)(
        _OSMESA_FORMAT,
        _OSMESA_RGBA,
        _OSMESA_DEPTH_BITS,
        24,
        _OSMESA_PROFILE,
        _OSMESA_COMPAT_PROFILE,
        _OSMESA_CONTEXT_MAJOR_VERSION,
        3,
        _OSMESA_CONTEXT_MINOR_VERSION,
        2,
        0,
    )
    context = osmesa.OSMesaCreateContextAttribs(attrs, None)
    if not context:
        raise MesaUnavailable("OSMesa: no OpenGL 3.2+ compatibility context")
    # The default framebuffer is never drawn to (everything goes to an FBO),
    # but OSMesa needs one to make the context current.
    buffer = (ctypes.c_ubyte * 4)()
    if not osmesa.OSMesaMakeCurrent(context, buffer, 0x1401, 1, 1):  # GL_UNSIGNED_BYTE
        raise MesaUnavailable("OSMesa: OSMesaMakeCurrent failed")
    return (osmesa, context, buffer)


_CONTEXT: _Context | None = None
GL: Any = None  # the OpenGL.GL module, once a context exists


def context() -> _Context:
    """The process's Mesa context, made current on first use."""
    global _CONTEXT, GL
    if _CONTEXT is not None:
        return _CONTEXT
    wanted = os.environ.get("GLINT_MESA_BACKEND", "auto")
    if wanted not in ("auto", "egl", "osmesa"):
        raise MesaUnavailable(f"GLINT_MESA_BACKEND={wanted!r}: expected egl, osmesa or auto")
    errors = []
    handles = None
    backend = ""
    for candidate in ("egl", "osmesa") if wanted == "auto" else (wanted,):
        try:
            handles = _open_egl() if candidate == "egl" else _open_osmesa()
            backend = candidate
            break
        except (MesaUnavailable, OSError, AttributeError) as err:
            errors.append(f"{candidate}: {err}")
    if handles is None:
        raise MesaUnavailable("no headless OpenGL context; " + "; ".join(errors))
    platform = os.environ.get("PYOPENGL_PLATFORM")
    if "OpenGL.platform" in sys.modules and platform not in (None, backend):
        raise MesaUnavailable(f"PyOpenGL was already imported with PYOPENGL_PLATFORM={platform}, need {backend}")
    os.environ["PYOPENGL_PLATFORM"] = backend
    from OpenGL import GL as gl  # noqa: E402  (platform chosen above)

    GL = gl
    renderer = GL.glGetString(GL.GL_RENDERER).decode()
    if "llvmpipe" not in renderer and "softpipe" not in renderer:
        raise MesaUnavailable(f"the context is not Mesa's software renderer: {renderer}")
    _CONTEXT = _Context(
        backend=backend,
        vendor=GL.glGetString(GL.GL_VENDOR).decode(),
        renderer=renderer,
        version=GL.glGetString(GL.GL_VERSION).decode(),
        glsl=GL.glGetString(GL.GL_SHADING_LANGUAGE_VERSION).decode(),
        max_lights=int(GL.glGetIntegerv(GL.GL_MAX_LIGHTS)),
        max_fragment_uniform_components=int(GL.glGetIntegerv(GL.GL_MAX_FRAGMENT_UNIFORM_COMPONENTS)),
        handles=handles,
    )
    return _CONTEXT


# ---------------------------------------------------------------------------
# Shaders

_PHONG_VERTEX = """
#version 150 compatibility
out vec3 v_position;  // eye space
out vec3 v_normal;    // eye space, unit at the vertices
void main() {
    gl_Position = ftransform();
    vec4 p = gl_ModelViewMatrix * gl_Vertex;
    v_position = p.xyz / p.w;
    v_normal = normalize(gl_NormalMatrix * gl_Normal);
}
"""

# The OpenGL 2.1 section 2.14.1 equation, per fragment, in eye space:
#   I = k_e + k_a A_global
#       + sum_j att_j spot_j [k_a A_j + B_j (k_d D_j (N.L_j) + k_s S_j (N.H_j)+^n_s)]
_PHONG_FRAGMENT = """
#version 150 compatibility
#define LIGHTS {lights}
in vec3 v_position;
in vec3 v_normal;

uniform vec3 u_emission;            // k_e
uniform vec3 u_ambient;             // k_a
uniform vec3 u_diffuse;             // k_d
uniform vec3 u_specular;            // k_s
uniform float u_shininess;          // n_s
uniform vec3 u_global_ambient;      // A_global
uniform int u_model;                // 0 Blinn (N.H), 1 Phong (R.V), 2 no specular
uniform bool u_local_viewer;
uniform bool u_two_sided;

uniform vec4 u_light_position[LIGHTS];    // eye space; w = 0: directional
uniform vec3 u_light_ambient[LIGHTS];     // A_j
uniform vec3 u_light_diffuse[LIGHTS];     // D_j
uniform vec3 u_light_specular[LIGHTS];    // S_j
uniform vec3 u_light_attenuation[LIGHTS]; // constant, linear, quadratic
uniform vec3 u_spot_direction[LIGHTS];    // eye space, unit
uniform float u_spot_cos_cutoff[LIGHTS];  // -2: not a spot
uniform float u_spot_exponent[LIGHTS];

// x^n for x >= 0 with 0^0 = 1 (GLSL leaves pow(0, 0) undefined).
float power(float x, float n) {{
    if (n == 0.0) return 1.0;
    return x > 0.0 ? pow(x, n) : 0.0;
}}

void main() {{
    vec3 P = v_position;
    vec3 N = normalize(v_normal);
    if (u_two_sided && !gl_FrontFacing) N = -N;
    vec3 V = u_local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);
    vec3 color = u_emission + u_ambient * u_global_ambient;
    for (int j = 0; j < {count}; ++j) {{
        vec4 lp = u_light_position[j];
        vec3 L;
        float factor = 1.0;  // att_j * spot_j
        if (lp.w == 0.0) {{
            L = normalize(lp.xyz);
        }} else {{
            vec3 d = lp.xyz / lp.w - P;
            float r = length(d);
            L = d / r;
            vec3 k = u_light_attenuation[j];
            factor = 1.0 / (k.x + r * (k.y + r * k.z));
            if (u_spot_cos_cutoff[j] > -1.5) {{
                float c = dot(-L, u_spot_direction[j]);
                if (c < u_spot_cos_cutoff[j]) continue;  // outside the cone: the whole light, ambient too
                factor *= power(c, u_spot_exponent[j]);
            }}
        }}
        vec3 term = u_ambient * u_light_ambient[j];
        float n_dot_l = dot(N, L);
        if (n_dot_l > 0.0) {{  // B_j
            term += u_diffuse * u_light_diffuse[j] * n_dot_l;
            if (u_model != 2) {{
                float s;
                if (u_model == 0) {{
                    vec3 h = L + V;
                    float len_h = length(h);
                    s = len_h > 0.0 ? dot(N, h) / len_h : 0.0;
                }} else {{
                    s = dot(2.0 * n_dot_l * N - L, V);
                }}
                term += u_specular * u_light_specular[j] * power(max(s, 0.0), u_shininess);
            }}
        }}
        color += factor * term;
    }}
    gl_FragData[0] = vec4(clamp(color, 0.0, 1.0), 1.0);
#ifdef GEOMETRY_OUTPUTS
    gl_FragData[1] = vec4(P, 1.0);
    gl_FragData[2] = vec4(normalize(v_normal), gl_FrontFacing ? 1.0 : -1.0);  // before the two-sided flip
#endif
}}
"""

_ID_VERTEX = """
#version 150 compatibility
out vec3 v_position;  // eye space
void main() {
    gl_Position = ftransform();
    vec4 p = gl_ModelViewMatrix * gl_Vertex;
    v_position = p.xyz / p.w;
}
"""

_ID_FRAGMENT = """
#version 150 compatibility
in vec3 v_position;
uniform float u_object;
uniform float u_opacity;
void main() {
    gl_FragData[0] = vec4(u_object, float(gl_PrimitiveID), -v_position.z, u_opacity);
    gl_FragData[1] = vec4(v_position, 1.0);
}
"""


def _compile(vertex: str, fragment: str, defines: str = "") -> int:
    def stage(kind, source):
        lines = source.strip().split("\n")
        source = "\n".join([lines[0], defines, *lines[1:]])  # defines go after #version
        shader = GL.glCreateShader(kind)
        GL.glShaderSource(shader, source)
        GL.glCompileShader(shader)
        if not GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
            log = GL.glGetShaderInfoLog(shader).decode(errors="replace")
            raise RuntimeError(f"GLSL compile error:\n{log}")
        return shader

    program = GL.glCreateProgram()
    shaders = [stage(GL.GL_VERTEX_SHADER, vertex), stage(GL.GL_FRAGMENT_SHADER, fragment)]
    for s in shaders:
        GL.glAttachShader(program, s)
    GL.glLinkProgram(program)
    if not GL.glGetProgramiv(program, GL.GL_LINK_STATUS):
        raise RuntimeError("GLSL link error:\n" + GL.glGetProgramInfoLog(program).decode(errors="replace"))
    for s in shaders:
        GL.glDeleteShader(s)
    return program


_PROGRAMS: dict[tuple, int] = {}
_SHEETS: dict[int, tuple] = {}  # id(mesh) -> (mesh, sheet label per triangle)


def _program(kind: str, lights: int = 0, geometry_outputs: bool = False) -> int:
    key = (kind, lights, geometry_outputs)
    if key not in _PROGRAMS:
        if kind == "id":
            _PROGRAMS[key] = _compile(_ID_VERTEX, _ID_FRAGMENT)
        else:
            fragment = _PHONG_FRAGMENT.format(lights=max(lights, 1), count=lights)
            defines = "#define GEOMETRY_OUTPUTS" if geometry_outputs else ""
            _PROGRAMS[key] = _compile(_PHONG_VERTEX, fragment, defines)
    return _PROGRAMS[key]


# ---------------------------------------------------------------------------
# Framebuffer and geometry


class _Framebuffer:
    """An FBO with `attachments` RGBA32F colour targets and a 24-bit depth buffer."""

    def __init__(self, width: int, height: int, attachments: int):
        self.width, self.height = width, height
        self.fbo = GL.glGenFramebuffers(1)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo)
        self.color = [int(x) for x in np.atleast_1d(GL.glGenRenderbuffers(attachments))]
        for i, rb in enumerate(self.color):
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA32F, width, height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0 + i, GL.GL_RENDERBUFFER, rb)
        self.depth = GL.glGenRenderbuffers(1)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, self.depth)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, width, height)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, self.depth)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"framebuffer incomplete: 0x{int(status):04x}")
        GL.glViewport(0, 0, width, height)

    def draw_to(self, *attachments: int) -> None:
        buffers = np.array([GL.GL_COLOR_ATTACHMENT0 + a for a in attachments], dtype=np.uint32)
        GL.glDrawBuffers(len(attachments), buffers)

    def read(self, attachment: int) -> np.ndarray:
        """Colour attachment as H x W x 4 float32, row 0 at the top."""
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0 + attachment)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        data = GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGBA, GL.GL_FLOAT)
        image = np.frombuffer(data, dtype=np.float32).reshape(self.height, self.width, 4)
        return image[::-1].copy()

    def release(self) -> None:
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        GL.glDeleteRenderbuffers(len(self.color), self.color)
        GL.glDeleteRenderbuffers(1, [self.depth])
        GL.glDeleteFramebuffers(1, [self.fbo])


class _MeshBuffers:
    """A mesh's vertex and index buffers."""

    def __init__(self, mesh: Mesh):
        self.count = mesh.triangles.size
        self.vbo = [int(x) for x in GL.glGenBuffers(3)]
        for target, buffer, data in (
            (GL.GL_ARRAY_BUFFER, self.vbo[0], mesh.positions),
            (GL.GL_ARRAY_BUFFER, self.vbo[1], mesh.normals),
            (GL.GL_ELEMENT_ARRAY_BUFFER, self.vbo[2], mesh.triangles),
        ):
            GL.glBindBuffer(target, buffer)
            GL.glBufferData(target, data.nbytes, data, GL.GL_STATIC_DRAW)

    def draw(self) -> None:
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo[0])
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, None)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo[1])
        GL.glNormalPointer(GL.GL_FLOAT, 0, None)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.vbo[2])
        GL.glDrawElements(GL.GL_TRIANGLES, self.count, GL.GL_UNSIGNED_INT, None)

    def release(self) -> None:
        GL.glDeleteBuffers(3, self.vbo)


def _gl_matrix(m: np.ndarray) -> np.ndarray:
    """A float64 4x4 (column vectors) in OpenGL's column-major order."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64).T)


def _v4(v, w: float = 1.0) -> list[float]:
    return [float(v[0]), float(v[1]), float(v[2]), w]


# ---------------------------------------------------------------------------
# Rendering


class MesaRenderer:
    """One scene prepared for drawing (buffers uploaded, programs compiled);
    `draw()` renders a frame into the framebuffer, `read()` returns it.

    Used once by `render_mesa`, or repeatedly for timing.
    """

    def __init__(self, scene: Scene, *, geometry_outputs: bool = False):
        ctx = context()
        self.scene = scene
        self.geometry_outputs = geometry_outputs
        self.fixed_function = scene.interpolation in ("flat", "gouraud")
        if any(lt.is_area for lt in scene.lights):
            raise SceneError("an area light: OpenGL has none (the Mitsuba suite compares them)")
        if self.fixed_function:
            if scene.model == "phong":
                raise SceneError(
                    'fixed-function OpenGL has no Phong (R.V) specular term; Gouraud/flat with model = "phong" '
                    'has no Mesa reference (use interpolation = "phong")'
                )
            if len(scene.lights) > ctx.max_lights:
                raise SceneError(
                    f"{len(scene.lights)} lights: fixed-function OpenGL has {ctx.max_lights} "
                    "(scenes with more lights are compared in Phong mode only)"
                )
            for obj in scene.objects:
                if obj.material.shininess > 128.0:
                    raise SceneError(f"object {obj.name!r}: shininess {obj.material.shininess} > 128, OpenGL's limit")
            # Mesa's fixed-function vertex program (ffvertex_prog.c) has a
            # shortcut for shininess 0 that overwrites the exponent of its LIT
            # instruction with N.L; the lights that take its attenuated path
            # (attenuation other than (1, 0, 0), or a spot cone) then get a
            # specular term k_s S (N.L)^(N.L) instead of k_s S. Such scenes
            # are refused rather than compared with a wrong reference.
            shiny_zero = [
                o.name
                for o in scene.objects
                if o.material.shininess == 0.0 and any(o.material.specular) and scene.model != "lambert"
            ]
            attenuated = [
                j
                for j, lt in enumerate(scene.lights)
                if any(lt.specular) and (tuple(lt.attenuation) != (1.0, 0.0, 0.0) or lt.spot_cutoff != 180.0)
            ]
            if shiny_zero and attenuated:
                raise SceneError(
                    f"object {shiny_zero[0]!r} has shininess 0 and light {attenuated[0]} is attenuated or a spot: "
                    "Mesa's fixed function computes that specular term wrongly (k_s S (N.L)^(N.L)); "
                    'compare it with interpolation = "phong"'
                )
        else:
            # Each light takes 8 uniforms, each padded to a vec4 by the worst implementations.
            needed = 4 * (8 * len(scene.lights) + 10)
            if needed > ctx.max_fragment_uniform_components:
                raise SceneError(
                    f"{len(scene.lights)} lights need about {needed} fragment uniform components; "
                    f"this Mesa has {ctx.max_fragment_uniform_components}"
                )
        if geometry_outputs and self.fixed_function:
            raise ValueError('geometry_outputs needs interpolation = "phong"')
        s = scene.samples
        # Attachments: 0 lit colour, 1 ids, 2 eye position (id pass), 3 and 4
        # the lit pass's eye position and normal (geometry_outputs).
        self.fb = _Framebuffer(scene.width * s, scene.height * s, 5 if geometry_outputs else 3)
        self.buffers: dict[int, _MeshBuffers] = {}
        for obj in scene.objects:
            if id(obj.mesh) not in self.buffers:
                self.buffers[id(obj.mesh)] = _MeshBuffers(obj.mesh)
        self.id_program = _program("id")
        self.phong_program = None if self.fixed_function else _program("phong", len(scene.lights), geometry_outputs)
        self.view = scene.view_from_world()
        self.projection = scene.clip_from_view()

    # -- common state --------------------------------------------------------

    def _begin_pass(self, attachments: tuple[int, ...], clear: tuple[float, float, float, float]) -> None:
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fb.fbo)
        GL.glViewport(0, 0, self.fb.width, self.fb.height)
        self.fb.draw_to(*attachments)
        GL.glDisable(GL.GL_DITHER)
        GL.glDisable(GL.GL_BLEND)
        GL.glDisable(GL.GL_MULTISAMPLE)
        GL.glClampColor(GL.GL_CLAMP_READ_COLOR, GL.GL_FALSE)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDepthMask(GL.GL_TRUE)
        GL.glClearDepth(1.0)
        GL.glClearColor(*clear)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        # Every target but the first starts at zero.
        for index in range(1, len(attachments)):
            GL.glClearBufferfv(GL.GL_COLOR, index, np.zeros(4, dtype=np.float32))
        cull = self.scene.cull
        if cull == "none":
            GL.glDisable(GL.GL_CULL_FACE)
        else:
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glCullFace(GL.GL_BACK if cull == "back" else GL.GL_FRONT)
        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadMatrixd(_gl_matrix(self.projection))
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixd(_gl_matrix(self.view))
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)

    def _place(self, obj) -> None:
        """Modelview = view * world_from_object. A mirroring transform turns
        counter-clockwise into clockwise on screen; glint keeps such
        triangles front-facing, so the front face winding flips with it."""
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixd(_gl_matrix(self.view @ obj.world_from_object))
        mirrored = np.linalg.det(obj.world_from_object[:3, :3]) < 0.0
        GL.glFrontFace(GL.GL_CW if mirrored else GL.GL_CCW)

    def _material(self, obj) -> tuple:
        m = obj.material
        specular = (0.0, 0.0, 0.0) if self.scene.model == "lambert" else m.specular
        return m.emission, m.ambient, m.diffuse, specular, m.shininess

    # -- the lit pass ----------------------------------------------------------

    def _setup_fixed_function(self) -> None:
        sc = self.scene
        GL.glUseProgram(0)
        GL.glEnable(GL.GL_LIGHTING)
        GL.glEnable(GL.GL_NORMALIZE)
        GL.glDisable(GL.GL_COLOR_MATERIAL)
        GL.glShadeModel(GL.GL_FLAT if sc.interpolation == "flat" else GL.GL_SMOOTH)
        GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, _v4(sc.global_ambient))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, int(sc.local_viewer))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, int(sc.two_sided))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SINGLE_COLOR)
        # The view matrix is the modelview here: OpenGL takes the positions and
        # spot directions to eye space as it stores them.
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixd(_gl_matrix(self.view))
        for i in range(context().max_lights):
            light = GL.GL_LIGHT0 + i
            if i >= len(sc.lights):
                GL.glDisable(light)
                continue
            lt = sc.lights[i]
            GL.glEnable(light)
            GL.glLightfv(light, GL.GL_POSITION, list(lt.position))
            GL.glLightfv(light, GL.GL_AMBIENT, _v4(lt.ambient))
            GL.glLightfv(light, GL.GL_DIFFUSE, _v4(lt.diffuse))
            GL.glLightfv(light, GL.GL_SPECULAR, _v4(lt.specular))
            GL.glLightfv(light, GL.GL_SPOT_DIRECTION, list(lt.spot_direction))
            GL.glLightf(light, GL.GL_SPOT_EXPONENT, lt.spot_exponent)
            GL.glLightf(light, GL.GL_SPOT_CUTOFF, lt.spot_cutoff)
            GL.glLightf(light, GL.GL_CONSTANT_ATTENUATION, lt.attenuation[0])
            GL.glLightf(light, GL.GL_LINEAR_ATTENUATION, lt.attenuation[1])
            GL.glLightf(light, GL.GL_QUADRATIC_ATTENUATION, lt.attenuation[2])

    def _setup_phong(self) -> None:
        sc = self.scene
        prog = self.phong_program
        GL.glUseProgram(prog)
        GL.glDisable(GL.GL_LIGHTING)
        loc = lambda name: GL.glGetUniformLocation(prog, name)  # noqa: E731
        GL.glUniform3f(loc("u_global_ambient"), *sc.global_ambient)
        GL.glUniform1i(loc("u_model"), {"blinn-phong": 0, "phong": 1, "lambert": 2}[sc.model])
        GL.glUniform1i(loc("u_local_viewer"), int(sc.local_viewer))
        GL.glUniform1i(loc("u_two_sided"), int(sc.two_sided))
        n = len(sc.lights)
        if n == 0:
            return
        pos = np.array([lt.position for lt in sc.lights], dtype=np.float64)
        pos_eye = (self.view @ pos.T).T  # directions (w = 0) take only the rotation
        spot_eye = (self.view[:3, :3] @ np.array([lt.spot_direction for lt in sc.lights]).T).T
        cos_cutoff = [math.cos(math.radians(lt.spot_cutoff)) if lt.spot_cutoff != 180.0 else -2.0 for lt in sc.lights]

        def arr(values, width):
            return np.ascontiguousarray(np.asarray(values, dtype=np.float32).reshape(n, width))

        GL.glUniform4fv(loc("u_light_position"), n, arr(pos_eye, 4))
        GL.glUniform3fv(loc("u_light_ambient"), n, arr([lt.ambient for lt in sc.lights], 3))
        GL.glUniform3fv(loc("u_light_diffuse"), n, arr([lt.diffuse for lt in sc.lights], 3))
        GL.glUniform3fv(loc("u_light_specular"), n, arr([lt.specular for lt in sc.lights], 3))
        GL.glUniform3fv(loc("u_light_attenuation"), n, arr([lt.attenuation for lt in sc.lights], 3))
        GL.glUniform3fv(loc("u_spot_direction"), n, arr(spot_eye, 3))
        GL.glUniform1fv(loc("u_spot_cos_cutoff"), n, arr(cos_cutoff, 1))
        GL.glUniform1fv(loc("u_spot_exponent"), n, arr([lt.spot_exponent for lt in sc.lights], 1))

    def draw(self) -> None:
        """The lit pass into attachment 0 (and position/normal into 3 and 4
        with geometry_outputs); returns when Mesa has finished."""
        bg = self.scene.background
        attachments = (0, 3, 4) if self.geometry_outputs else (0,)
        self._begin_pass(attachments, (bg[0], bg[1], bg[2], 0.0))
        if self.fixed_function:
            self._setup_fixed_function()
        else:
            self._setup_phong()
        for obj in self.scene.objects:
            self._place(obj)
            ke, ka, kd, ks, ns = self._material(obj)
            if self.fixed_function:
                face = GL.GL_FRONT_AND_BACK
                GL.glMaterialfv(face, GL.GL_EMISSION, _v4(ke))
                GL.glMaterialfv(face, GL.GL_AMBIENT, _v4(ka))
                GL.glMaterialfv(face, GL.GL_DIFFUSE, _v4(kd))  # alpha 1: the lit alpha marks coverage
                GL.glMaterialfv(face, GL.GL_SPECULAR, _v4(ks))
                GL.glMaterialf(face, GL.GL_SHININESS, ns)
            else:
                prog = self.phong_program
                GL.glUniform3f(GL.glGetUniformLocation(prog, "u_emission"), *ke)
                GL.glUniform3f(GL.glGetUniformLocation(prog, "u_ambient"), *ka)
                GL.glUniform3f(GL.glGetUniformLocation(prog, "u_diffuse"), *kd)
                GL.glUniform3f(GL.glGetUniformLocation(prog, "u_specular"), *ks)
                GL.glUniform1f(GL.glGetUniformLocation(prog, "u_shininess"), ns)
            self.buffers[id(obj.mesh)].draw()
        GL.glFinish()
        _check_gl("lit pass")

    def draw_ids(self) -> None:
        """The id pass: (object, triangle, eye depth, opacity) into attachment
        1, (-1, -1, 0, 0) where nothing is drawn; the eye-space position into 2."""
        self._begin_pass((1, 2), (-1.0, -1.0, 0.0, 0.0))
        GL.glDisable(GL.GL_LIGHTING)
        GL.glUseProgram(self.id_program)
        for i, obj in enumerate(self.scene.objects):
            self._place(obj)
            GL.glUniform1f(GL.glGetUniformLocation(self.id_program, "u_object"), float(i))
            GL.glUniform1f(GL.glGetUniformLocation(self.id_program, "u_opacity"), obj.material.opacity)
            self.buffers[id(obj.mesh)].draw()
        GL.glFinish()
        GL.glUseProgram(0)
        _check_gl("id pass")

    def read(self) -> dict[str, np.ndarray]:
        """The outputs of the last `draw()` and `draw_ids()`, at the image's
        resolution (supersampled scenes box-filtered as glint does)."""
        sc = self.scene
        lit = self.fb.read(0)
        ids = self.fb.read(1)
        covered_hi = lit[..., 3] > 0.5
        obj_hi = np.rint(ids[..., 0]).astype(np.int32)
        out: dict[str, np.ndarray] = {}
        out["id_coverage_mismatch"] = np.array(int(np.count_nonzero(covered_hi != (obj_hi >= 0))))
        tri_hi = np.rint(ids[..., 1]).astype(np.int64)
        position_hi = self.fb.read(2)[..., :3]
        s = sc.samples
        h, w = sc.height, sc.width
        rgb = lit[..., :3]
        opacity = np.where(covered_hi, ids[..., 3], 0.0)
        if s > 1:
            blocks = lambda a: a.reshape(h, s, w, s, *a.shape[2:])  # noqa: E731
            rgb = blocks(rgb).mean(axis=(1, 3))
            coverage = blocks(covered_hi.astype(np.float32)).mean(axis=(1, 3))
            opacity = blocks(opacity).mean(axis=(1, 3))
            # The ids, depth and position of one sample near the pixel centre.
            centre = (slice(s // 2, None, s), slice(s // 2, None, s))
            obj, tri, depth_eye, position = obj_hi[centre], tri_hi[centre], ids[..., 2][centre], position_hi[centre]
            # A pixel whose samples see different objects or sheets (or, flat,
            # different triangles) holds an edge. Triangles of one smooth
            # sheet meeting inside a pixel are no discontinuity; occlusions
            # within a sheet show as depth jumps between the centre samples.
            labels = [obj_hi, self._sheet_ids(obj_hi, tri_hi)] + ([tri_hi] if sc.interpolation == "flat" else [])
            out["edge_in_pixel"] = np.zeros((h, w), dtype=bool)
            for label in labels:
                b = blocks(label)
                out["edge_in_pixel"] |= b.min(axis=(1, 3)) != b.max(axis=(1, 3))
        else:
            coverage = covered_hi.astype(np.float32)
            obj, tri, depth_eye, position = obj_hi, tri_hi, ids[..., 2], position_hi
        covered = coverage > 0.0
        rgb = np.clip(rgb, 0.0, 1.0) if sc.output == "none" else srgb_encode(np.clip(rgb, 0.0, 1.0))
        alpha = opacity if sc.transparent else np.ones((h, w), dtype=np.float32)
        out["color"] = np.ascontiguousarray(np.dstack([rgb, alpha]).astype(np.float32))
        out["depth"] = np.where(obj >= 0, depth_eye, np.inf).astype(np.float32)
        out["covered"] = covered
        out["coverage"] = coverage.astype(np.float32)
        out["object_id"] = obj
        out["triangle_id"] = np.where(obj >= 0, tri, -1)
        out["sheet_id"] = self._sheet_ids(obj, tri)
        out["surface_position"] = np.where((obj >= 0)[..., None], position, 0.0).astype(np.float32)
        out["face_normal"] = self._face_normals(obj, tri)
        out["perspective"] = np.array(sc.projection == "perspective")
        # The size of a pixel at the surface's depth, in eye-space units.
        if sc.projection == "perspective":
            per_unit_depth = 2.0 * math.tan(math.radians(sc.fov_y) / 2.0) / sc.height
            out["footprint"] = np.where(obj >= 0, depth_eye * per_unit_depth, 0.0).astype(np.float32)
        else:
            out["footprint"] = np.full((h, w), sc.ortho_height / sc.height, dtype=np.float32)
        if self.geometry_outputs:
            if s != 1:
                raise ValueError("geometry_outputs needs samples = 1")
            out["eye_position"] = self.fb.read(3)[..., :3]
            normal = self.fb.read(4)
            out["eye_normal"] = normal[..., :3]
            out["front_facing"] = normal[..., 3] > 0.0
        return out

    def _sheet_ids(self, obj: np.ndarray, tri: np.ndarray) -> np.ndarray:
        """A label per pixel for the connected sheet of the visible mesh
        (`meshes.sheets`), distinct across objects; -1 where empty."""
        out = np.full(obj.shape, -1, dtype=np.int64)
        base = 0
        for i, o in enumerate(self.scene.objects):
            labels = _SHEETS.get(id(o.mesh))
            if labels is None or labels[0] is not o.mesh:
                labels = _SHEETS[id(o.mesh)] = (o.mesh, sheets(o.mesh))
            here = obj == i
            out[here] = base + labels[1][tri[here]]
            base += int(labels[1].max()) + 1 if len(labels[1]) else 1
        return out

    def _face_normals(self, obj: np.ndarray, tri: np.ndarray) -> np.ndarray:
        """The eye-space unit geometric normal of the visible triangle of each
        pixel (0 where empty)."""
        out = np.zeros((*obj.shape, 3), dtype=np.float32)
        for i, o in enumerate(self.scene.objects):
            here = obj == i
            if not here.any():
                continue
            linear = (self.view @ o.world_from_object)[:3, :3]
            normals = face_normals(o.mesh)[tri[here]] @ np.linalg.inv(linear)  # (M^-T n)^T = n^T M^-1
            out[here] = normals / np.linalg.norm(normals, axis=1, keepdims=True)
        return out

    def release(self) -> None:
        for b in self.buffers.values():
            b.release()
        self.fb.release()


def _check_gl(where: str) -> None:
    error = GL.glGetError()
    if error != GL.GL_NO_ERROR:
        raise RuntimeError(f"OpenGL error 0x{int(error):04x} in the {where}")


def srgb_encode(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function of values in [0, 1]."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055).astype(np.float32)


def render_mesa(
    scene: Mapping[str, Any] | Scene,
    meshes: Mapping[str, Mesh] | str | Path | None = None,
    *,
    geometry_outputs: bool = False,
) -> dict[str, np.ndarray]:
    """Render a glint scene with Mesa.

    `scene` is the parsed scene TOML (or a `scene.Scene`); `meshes` maps each
    object's `mesh` string to a Mesh, or is the directory the mesh paths are
    relative to. Returns float32 `color` (H x W x 4 RGBA, row 0 at the top, as
    `glint render -o x.npy` writes it), `depth` (H x W eye-space depth -z_eye,
    infinite where empty, as glint's depth AOV), `covered` (H x W bool), and
    `object_id`, `triangle_id`, `sheet_id` (-1 where empty; see `meshes.sheets`), `coverage` (fraction of
    samples), `surface_position` (eye space), `face_normal` (eye-space
    geometric normal of the visible triangle), `footprint` (a pixel's size at
    that depth) and `perspective` for the occlusion test, `edge_in_pixel` when
    supersampled, `id_coverage_mismatch` (pixels the id pass covers unlike the
    lit pass: 0 expected). With `geometry_outputs` also the interpolated
    eye-space `eye_position` and unit `eye_normal` (before any two-sided
    reversal) the Phong shader lit, and `front_facing`.
    """
    sc = scene if isinstance(scene, Scene) else parse_scene(scene, meshes)
    renderer = MesaRenderer(sc, geometry_outputs=geometry_outputs)
    try:
        renderer.draw()
        renderer.draw_ids()
        return renderer.read()
    finally:
        renderer.release()


def time_frames(scene: Scene, frames: int = 5, min_seconds: float = 0.0) -> dict:
    """Milliseconds per frame of the lit pass (draw + glFinish): best,
    median and every frame (`times_ms`) over `frames` after one warm-up
    frame (more, until `min_seconds` of timed frames), and of the float
    readback."""
    renderer = MesaRenderer(scene)
    try:
        renderer.draw()  # warm-up: shader compilation, buffer residency
        times: list[float] = []
        while len(times) < frames or sum(times) < 1e3 * min_seconds:
            t0 = time.perf_counter()
            renderer.draw()
            times.append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        renderer.fb.read(0)
        readback = (time.perf_counter() - t0) * 1e3
    finally:
        renderer.release()
    return {"best_ms": min(times), "median_ms": float(np.median(times)), "times_ms": times, "readback_ms": readback}

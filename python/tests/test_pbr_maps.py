"""glTF's metallic-roughness maps against a float64 NumPy evaluation.

A textured quad (base colour, metallic-roughness and occlusion textures,
nearest filtering, every texel 16x16 pixels) under one directional light
and an ambient light, seen by an orthographic camera: each pixel is the
glTF metallic-roughness model (glTF 2.0, appendix B: k_d = base (1 -
metallic), F0 = mix(0.04, base, metallic), alpha = roughness^2, GGX D,
separable Smith-GGX G, Schlick F) in glint's light convention
(docs/scene-format.md: a light of colour C adds pi f_r (N.L) C; the ambient
term is k_a A with k_a = k_d times glTF's occlusion 1 + strength (occ - 1)),
evaluated here in float64 from the texel values this file writes, never
from glint's output.
"""

from __future__ import annotations

import base64
import json
import struct
import subprocess
import zlib

import numpy as np

SIZE = 64  # pixels; the quad fills the image
TEXELS = 4  # texels per side; each covers SIZE / TEXELS pixels

BASE_FACTOR = np.array([0.9, 0.8, 0.7])
METALLIC_FACTOR = 0.8
ROUGHNESS_FACTOR = 0.9
OCCLUSION_STRENGTH = 0.7
LIGHT_DIR = np.array([-0.3, -0.4, -1.0])  # the way the light travels
LIGHT = np.array([0.9, 0.8, 0.7])
AMBIENT = np.array([0.3, 0.25, 0.2])
EYE = np.array([0.0, 0.0, 3.0])


def png(rgb: np.ndarray) -> bytes:
    """An 8-bit RGB PNG of `rgb` (rows top first), written here."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].astype(np.uint8).tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def data_uri(kind: str, data: bytes) -> str:
    return f"data:{kind};base64," + base64.b64encode(data).decode()


def quad_gltf(base: np.ndarray, mr: np.ndarray, occ: np.ndarray, extra_material: dict | None = None) -> dict:
    """A quad [-1, 1]^2 at z = 0 facing +z, u along +x, v down (glTF)."""
    positions = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    normals = np.array([[0, 0, 1]] * 4, np.float32)
    uvs = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    indices = np.array([0, 1, 2, 0, 2, 3], np.uint16)
    blob = positions.tobytes() + normals.tobytes() + uvs.tobytes() + indices.tobytes()
    views = [
        {"buffer": 0, "byteOffset": 0, "byteLength": 48},
        {"buffer": 0, "byteOffset": 48, "byteLength": 48},
        {"buffer": 0, "byteOffset": 96, "byteLength": 32},
        {"buffer": 0, "byteOffset": 128, "byteLength": 12},
    ]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
    ]
    material = {
        "pbrMetallicRoughness": {
            "baseColorFactor": [*BASE_FACTOR, 1.0],
            "metallicFactor": METALLIC_FACTOR,
            "roughnessFactor": ROUGHNESS_FACTOR,
            "baseColorTexture": {"index": 0},
            "metallicRoughnessTexture": {"index": 1},
        },
        "occlusionTexture": {"index": 2, "strength": OCCLUSION_STRENGTH},
        **(extra_material or {}),
    }
    images = [{"uri": data_uri("image/png", png(img))} for img in (base, mr, occ)]
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                    "material": 0}]}],
        "materials": [material],
        "textures": [{"source": i, "sampler": 0} for i in range(len(images))],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "images": images,
        "buffers": [{"byteLength": len(blob), "uri": data_uri("application/octet-stream", blob)}],
        "bufferViews": views,
        "accessors": accessors,
    }


def scene_toml(mesh: str) -> str:
    d = ", ".join(map(str, LIGHT_DIR))
    return f"""
[image]
width = {SIZE}
height = {SIZE}
samples = 1
output = "none"

[shading]
interpolation = "phong"
local_viewer = true

[camera]
projection = "orthographic"
eye = [{EYE[0]}, {EYE[1]}, {EYE[2]}]
target = [0.0, 0.0, 0.0]
height = 2.0

[[lights]]
type = "ambient"
color = [{AMBIENT[0]}, {AMBIENT[1]}, {AMBIENT[2]}]

[[lights]]
type = "directional"
direction = [{d}]
color = [{LIGHT[0]}, {LIGHT[1]}, {LIGHT[2]}]

[[objects]]
mesh = "{mesh}"
"""


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = c / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def texel_images():
    rng = np.random.default_rng(15)
    base = rng.integers(30, 256, (TEXELS, TEXELS, 3))
    mr = rng.integers(0, 256, (TEXELS, TEXELS, 3))
    mr[..., 1] = rng.integers(60, 256, (TEXELS, TEXELS))  # roughness well above the clamp
    mr[0, 0, 2], mr[0, 1, 2] = 0, 255  # a dielectric and a full metal texel
    occ = rng.integers(0, 256, (TEXELS, TEXELS, 3))
    return base, mr, occ


def reference(base_img, mr_img, occ_img, normal=None):
    """The expected linear colour of every pixel, float64. `normal`: a
    per-pixel unit normal (H x W x 3), else +z."""
    ys, xs = np.mgrid[0:SIZE, 0:SIZE]
    px = -1.0 + 2.0 * (xs + 0.5) / SIZE
    py = 1.0 - 2.0 * (ys + 0.5) / SIZE
    p = np.stack([px, py, np.zeros_like(px)], -1)
    # glTF u = (x + 1) / 2, v = (1 - y) / 2: image column and row (top first).
    col = np.floor((px + 1) / 2 * TEXELS).astype(int)
    row = np.floor((1 - py) / 2 * TEXELS).astype(int)
    base = BASE_FACTOR * srgb_to_linear(base_img[row, col].astype(np.float64))
    metallic = METALLIC_FACTOR * mr_img[row, col, 2] / 255.0
    roughness = np.clip(ROUGHNESS_FACTOR * mr_img[row, col, 1] / 255.0, 0.01, 1.0)
    occlusion = 1.0 + OCCLUSION_STRENGTH * (occ_img[row, col, 0] / 255.0 - 1.0)
    k_d = base * (1 - metallic)[..., None]
    f0 = 0.04 * (1 - metallic)[..., None] + base * metallic[..., None]
    a2 = (roughness**2) ** 2
    n = np.broadcast_to([0.0, 0.0, 1.0], p.shape) if normal is None else normal
    l = -LIGHT_DIR / np.linalg.norm(LIGHT_DIR)
    v = EYE - p
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    h = l + v
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    dot = lambda a, b: np.sum(a * b, -1)
    nl, nv, nh, vh = dot(n, l), dot(n, v), dot(n, h), dot(v, h)
    d = a2 / (np.pi * (nh**2 * (a2 - 1) + 1) ** 2)
    g1 = lambda c: 2 * c / (c + np.sqrt(a2 + (1 - a2) * c**2))
    g = g1(np.maximum(nl, 1e-12)) * g1(np.maximum(nv, 1e-12))
    f = f0 + (1 - f0) * ((1 - vh) ** 5)[..., None]
    lit = (nl > 0) & (nv > 0)
    spec = np.where(lit[..., None], np.pi * f * (d * g / (4 * np.maximum(nl, 1e-12) * np.maximum(nv, 1e-12)) * nl)[..., None], 0)
    diffuse = k_d * np.maximum(nl, 0)[..., None]
    ambient = k_d * occlusion[..., None] * AMBIENT
    return np.clip(ambient + (diffuse + spec) * LIGHT, 0.0, 1.0)


def render(cli, tmp_path, gltf: dict) -> np.ndarray:
    (tmp_path / "quad.gltf").write_text(json.dumps(gltf))
    (tmp_path / "scene.toml").write_text(scene_toml("quad.gltf"))
    out = tmp_path / "out.npy"
    run = subprocess.run([str(cli), "render", str(tmp_path / "scene.toml"), "-o", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return np.load(out)[..., :3].astype(np.float64)


def test_metallic_roughness_and_occlusion_maps_match_the_gltf_brdf_per_pixel(cli, tmp_path):
    base, mr, occ = texel_images()
    got = render(cli, tmp_path, quad_gltf(base, mr, occ))
    want = reference(base, mr, occ)
    err = np.abs(got - want)
    # f32 against f64: far tighter than the 1/255 of an 8-bit output.
    assert err.max() < 2e-5, (err.max(), np.unravel_index(err.argmax(), err.shape))
    # The maps matter: without them the picture is far from this one.
    flat = reference(np.full_like(base, 255), np.full_like(mr, 255), np.full_like(occ, 255))
    assert np.abs(flat - want).max() > 0.1


NORMAL_SCALE = 0.6


def normal_image():
    """Tangent-space normals, each texel tilted its own way (z > 0)."""
    rng = np.random.default_rng(16)
    xy = rng.uniform(-0.6, 0.6, (TEXELS, TEXELS, 2))
    z = np.sqrt(1 - np.sum(xy**2, -1))
    n = np.concatenate([xy, z[..., None]], -1)
    return np.round((n * 0.5 + 0.5) * 255).astype(np.uint8)


def mapped_normals(img):
    """Per pixel: glTF's normalize((2 c - 1) (scale, scale, 1)) in the quad's
    frame T = +x (dp/ds), B = +y (dp/dt), N = +z."""
    ys, xs = np.mgrid[0:SIZE, 0:SIZE]
    col = (xs * TEXELS) // SIZE
    row = (ys * TEXELS) // SIZE  # image rows top first; v = 0 at the top, y = +1
    c = img[row, col].astype(np.float64) / 255.0 * 2 - 1
    c[..., :2] *= NORMAL_SCALE
    return c / np.linalg.norm(c, axis=-1, keepdims=True)


def test_a_normal_map_tilts_the_lit_normal_and_the_normal_aov(cli, tmp_path):
    base, mr, occ = texel_images()
    nimg = normal_image()
    gltf = quad_gltf(base, mr, occ, {"normalTexture": {"index": 3, "scale": NORMAL_SCALE}})
    gltf["images"].append({"uri": data_uri("image/png", png(nimg))})
    gltf["textures"].append({"source": 3, "sampler": 0})
    (tmp_path / "quad.gltf").write_text(json.dumps(gltf))
    (tmp_path / "scene.toml").write_text(scene_toml("quad.gltf"))
    out = tmp_path / "out.npy"
    run = subprocess.run([str(cli), "render", str(tmp_path / "scene.toml"), "-o", str(out), "--aov", "normal"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    got = np.load(out)[..., :3].astype(np.float64)
    n = mapped_normals(nimg)
    want = reference(base, mr, occ, normal=n)
    err = np.abs(got - want)
    assert err.max() < 2e-5, (err.max(), np.unravel_index(err.argmax(), err.shape))
    # Unmapped, the picture differs: the map is what moves it.
    assert np.abs(reference(base, mr, occ) - want).max() > 0.05
    aov = np.load(next(tmp_path.glob("*normal*.npy")))[..., :3].astype(np.float64)
    assert np.abs(aov - n).max() < 1e-5


QUAD_OBJ = """mtllib quad.mtl
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
usemtl bumpy
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
"""


def test_normal_maps_from_mtl_norm_and_a_scene_files_map_normal(cli, tmp_path):
    # One tilted normal in every texel (so any filter reads it exactly).
    c = np.array([200, 90, 220])
    (tmp_path / "n.png").write_bytes(png(np.broadcast_to(c, (2, 2, 3)).astype(np.uint8)))
    (tmp_path / "quad.obj").write_text(QUAD_OBJ)
    kd = np.array([0.8, 0.7, 0.6])
    (tmp_path / "quad.mtl").write_text(
        f"newmtl bumpy\nKa 0 0 0\nKd {kd[0]} {kd[1]} {kd[2]}\nKs 0 0 0\nnorm n.png\n")
    # By hand: OBJ s along +x, t along +y, so the frame is (x, y, z); scale 1.
    n = c / 255.0 * 2 - 1
    n /= np.linalg.norm(n)
    l = -LIGHT_DIR / np.linalg.norm(LIGHT_DIR)
    want = np.clip(kd * max(n @ l, 0.0) * LIGHT, 0, 1)
    flat = np.clip(kd * l[2] * LIGHT, 0, 1)
    inline = ('material = { ambient = [0, 0, 0], diffuse = [0.8, 0.7, 0.6], specular = [0, 0, 0], '
              'map_normal = "n.png" }\n')
    for extra in ["", inline]:
        (tmp_path / "scene.toml").write_text(scene_toml("quad.obj") + extra)
        out = tmp_path / "out.npy"
        run = subprocess.run([str(cli), "render", str(tmp_path / "scene.toml"), "-o", str(out)],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        got = np.load(out)[..., :3].astype(np.float64)
        assert np.abs(got - want).max() < 2e-5, (extra, got[32, 32], want)
        assert np.abs(flat - want).max() > 0.05

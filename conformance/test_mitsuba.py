"""Tests of the Mitsuba comparison's machinery (mitsuba_suite.py).

Mitsuba renders planes at known geometry, and each pixel is checked against
a hand calculation in float64 at the pixel centre's ray: the light
conversions (a point light of colour C = intensity pi C, a directional one =
irradiance pi C), the camera (vertical fov, pixel centres, orientation), the
sum over lights and lobes, and the roughconductor parameters (alpha, eta, k,
the tangent written as texture coordinates) against the microfacet formulas
written out from Walter et al. 2007 and the exact conductor Fresnel; a spot
light's cone and orientation, and the hard shadow of a square over a plane,
against the geometry worked out here. Then the refusals. Skipped where the
`mitsuba` package is missing (install.sh installs it). The shadow metric
(the shadowed region, its IoU, the unshadowed copy of a scene file) is pure
NumPy and tested without Mitsuba.

    python -m unittest discover -s conformance -p 'test_mitsuba.py'
"""

from __future__ import annotations

import importlib.util
import math
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import mitsuba_suite as ms  # noqa: E402  (imports `mitsuba` only when it renders)
from meshes import plane, uv_sphere, write_obj  # noqa: E402

HAVE_MITSUBA = importlib.util.find_spec("mitsuba") is not None

W, H = 48, 32
EYE = np.array([0.3, 2.5, 3.0])
TARGET = np.array([0.0, 0.0, 0.0])
FOV_Y = 50.0


def _doc(lights, material, obj_extra=None, mesh="plane.obj", width=W, height=H, more_objects=()):
    return {
        "image": {"width": width, "height": height},
        "shading": {"interpolation": "phong"},
        "camera": {"eye": list(EYE), "target": list(TARGET), "fov_y": FOV_Y, "near": 0.5, "far": 20.0},
        "lights": lights,
        "materials": {"m": material},
        "objects": [{"mesh": mesh, "material": "m", **(obj_extra or {})}, *more_objects],
    }


def _pixel_rays(width=W, height=H):
    """World-space unit directions through the pixel centres (H x W x 3),
    from gluLookAt and the vertical field of view, written out again here."""
    f = (TARGET - EYE) / np.linalg.norm(TARGET - EYE)
    s = np.cross(f, [0.0, 1.0, 0.0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    t = math.tan(math.radians(FOV_Y) / 2.0)
    x = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * t * width / height
    y = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * t
    d = x[None, :, None] * s + y[:, None, None] * u + f
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def _plane_hits():
    """Points where the pixel rays meet the plane y = 0 (H x W x 3)."""
    d = _pixel_rays()
    t = -EYE[1] / d[..., 1]
    return EYE + t[..., None] * d


def _fresnel_conductor(cos_theta, eta, k):
    """Unpolarized reflectance of a conductor of index eta + i k (per
    channel) for light from vacuum at cos_theta, from the complex Fresnel
    amplitudes."""
    n2 = (np.asarray(eta) + 1j * np.asarray(k)) ** 2
    c = cos_theta[..., None]
    root = np.sqrt(n2 - (1.0 - c * c))
    rs = (c - root) / (c + root)
    rp = (n2 * c - root) / (n2 * c + root)
    return 0.5 * (np.abs(rs) ** 2 + np.abs(rp) ** 2)


def _ggx(h, ax, ay):
    """GGX D in a local frame (x: tangent, z: normal), Walter et al. eq. 33 made anisotropic."""
    return 1.0 / (math.pi * ax * ay * (h[..., 0] ** 2 / ax**2 + h[..., 1] ** 2 / ay**2 + h[..., 2] ** 2) ** 2)


def _ggx_g1(w, ax, ay):
    """Smith G1 of GGX: 1 / (1 + Lambda), Lambda = (sqrt(1 + (ax^2 wx^2 + ay^2 wy^2) / wz^2) - 1) / 2."""
    lam = 0.5 * (np.sqrt(1.0 + (ax**2 * w[..., 0] ** 2 + ay**2 * w[..., 1] ** 2) / w[..., 2] ** 2) - 1.0)
    return 1.0 / (1.0 + lam)


def _beckmann(h, ax, ay):
    """Beckmann D in a local frame, Walter et al. eq. 25 made anisotropic."""
    c2 = h[..., 2] ** 2
    return np.exp(-(h[..., 0] ** 2 / ax**2 + h[..., 1] ** 2 / ay**2) / c2) / (math.pi * ax * ay * c2 * c2)


def _beckmann_g1(w, ax, ay, rational):
    """Smith G1 of Beckmann, a = w_z / sqrt(ax^2 w_x^2 + ay^2 w_y^2): exact,
    1 / (1 + Lambda(a)) with Lambda = (erf(a) - 1) / 2 + exp(-a^2) / (2 a sqrt(pi)),
    or Walter et al.'s rational approximation (eq. 27), 1 for a >= 1.6."""
    from math import erf

    a = w[..., 2] / np.sqrt(ax**2 * w[..., 0] ** 2 + ay**2 * w[..., 1] ** 2)
    if rational:
        return np.where(a < 1.6, (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a), 1.0)
    erf_a = np.vectorize(erf)(a)
    return 1.0 / (1.0 + 0.5 * (erf_a - 1.0) + np.exp(-a * a) / (2.0 * a * math.sqrt(math.pi)))


#: Mitsuba's RGB index of refraction of its named conductors (scalar_rgb),
#: as conformance/README.md lists them.
CONDUCTOR_RGB = {
    "Au": ((0.143036, 0.375307, 1.44205), (3.983, 2.38556, 1.60336)),
    "Ag": ((0.155276, 0.116728, 0.138388), (4.82835, 3.12222, 2.1469)),
    "Cu": ((0.201005, 0.92375, 1.10222), (3.91326, 2.45305, 2.14209)),
    "Al": ((1.6575, 0.880405, 0.521244), (9.22381, 6.2695, 4.837)),
}


def _formula_picture(scene, aovs, exact_beckmann=False):
    """The radiance the formulas give at Mitsuba's own hit points (aovs:
    position, geometric normal, shading normal, dp/du per pixel), without
    shadows: sum over lights of (k_d / pi + D F G / (4 cos_l cos_v)) pi C
    cos_l / d^2, where cos_l, cos_v > 0, the tangent dp/du made orthogonal
    to the shading normal. One object per scene."""
    p, ns, dpdu = aovs[..., 0:3], aovs[..., 6:9], aovs[..., 9:12]
    brdf = scene.brdfs[0]
    v = np.asarray(scene.scene.eye) - p
    v /= np.linalg.norm(v, axis=-1, keepdims=True) + 1e-300
    t = dpdu - np.sum(dpdu * ns, axis=-1, keepdims=True) * ns
    t /= np.linalg.norm(t, axis=-1, keepdims=True) + 1e-300
    b = np.cross(ns, t)

    def local(w):
        return np.stack([np.sum(w * t, -1), np.sum(w * b, -1), np.sum(w * ns, -1)], axis=-1)

    out = np.zeros(p.shape)
    for light in scene.scene.lights:
        if light.kind == "directional":
            to_light, r2, c = (
                np.broadcast_to(np.asarray(light.position[:3]), p.shape),
                1.0,
                math.pi * np.asarray(light.diffuse),
            )
        else:
            to_light = np.asarray(light.position[:3]) - p
            r2 = np.sum(to_light * to_light, axis=-1)
            to_light = to_light / np.sqrt(r2)[..., None]
            c = math.pi * np.asarray(light.diffuse) / light.attenuation[2]
        lo, vo = local(to_light), local(v)
        lit = (lo[..., 2] > 0.0) & (vo[..., 2] > 0.0)
        f = np.broadcast_to(np.asarray(brdf.diffuse) / math.pi, p.shape).copy()
        if brdf.model == "cook-torrance":
            ax, ay = brdf.alpha
            with np.errstate(all="ignore"):
                h = lo + vo
                h /= np.linalg.norm(h, axis=-1, keepdims=True)
                if brdf.distribution == "ggx":
                    d, g = _ggx(h, ax, ay), _ggx_g1(lo, ax, ay) * _ggx_g1(vo, ax, ay)
                else:
                    rational = not exact_beckmann
                    d = _beckmann(h, ax, ay)
                    g = _beckmann_g1(lo, ax, ay, rational) * _beckmann_g1(vo, ax, ay, rational)
                eta, k = CONDUCTOR_RGB[brdf.conductor] if brdf.conductor else (brdf.eta, brdf.k)
                fresnel = _fresnel_conductor(np.sum(h * vo, axis=-1), eta, k)
                f = f + (d * g / (4.0 * lo[..., 2] * vo[..., 2]))[..., None] * fresnel
        out += np.where(lit[..., None], f * c * (lo[..., 2] / r2)[..., None], 0.0)
    return out


@unittest.skipUnless(HAVE_MITSUBA, "the mitsuba package is not installed (conformance/install.sh)")
class MitsubaTests(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)
        write_obj(self.dir / "plane.obj", plane(40.0, 4))

    def tearDown(self):
        self.tmp.cleanup()

    def render(self, doc):
        scene = ms.load_mitsuba_scene(self.dir / "scene.toml", doc)
        color, covered, facts = ms.render_mitsuba(scene, self.dir)
        return color, covered, facts

    def test_point_lights_are_pi_c_lambert_by_hand(self):
        """Two point lights (attenuation [0, 0, 1] and [0, 0, 4]) on a
        Lambert plane: radiance = sum k_d / pi * (pi C / c) / d^2 * cos."""
        kd = np.array([0.8, 0.5, 0.3])
        lights = [
            {"type": "point", "position": [0.5, 1.5, -0.5], "color": [1.0, 2.0, 3.0], "attenuation": [0, 0, 1]},
            {"type": "point", "position": [-1.0, 0.7, 1.0], "color": [2.0, 1.0, 0.5], "attenuation": [0, 0, 4]},
        ]
        color, covered, facts = self.render(_doc(lights, {"model": "lambert", "diffuse": list(kd)}))
        self.assertTrue(covered.all())
        self.assertEqual(facts["mitsuba_passes"], 2)
        p = _plane_hits()
        want = np.zeros((H, W, 3))
        for light in lights:
            d = np.asarray(light["position"]) - p
            r = np.linalg.norm(d, axis=-1)
            cos = d[..., 1] / r
            want += (
                (kd / math.pi)
                * (math.pi * np.asarray(light["color"]) / light["attenuation"][2])
                * (cos / r**2)[..., None]
            )
        np.testing.assert_allclose(color, want, rtol=2e-5, atol=1e-7)

    def test_directional_light_is_irradiance_pi_c(self):
        """A directional light of colour C on a Lambert plane: k_d C cos, the same at every pixel."""
        kd, c = np.array([0.9, 0.6, 0.2]), np.array([0.7, 0.8, 1.2])
        direction = np.array([0.3, -0.8, -0.4])
        lights = [{"type": "directional", "direction": list(direction), "color": list(c)}]
        color, covered, _ = self.render(_doc(lights, {"model": "lambert", "diffuse": list(kd)}))
        cos = 0.8 / np.linalg.norm(direction)
        np.testing.assert_allclose(color[covered], np.broadcast_to(kd * c * cos, (covered.sum(), 3)), rtol=2e-5)

    def _microfacet_plane(self, distribution, alpha, g1):
        """Mitsuba's picture of a cook-torrance plane (a tangent at 30 degrees
        in the plane, ior + extinction, k_d > 0, one point light) and the
        hand calculation k_d / pi + D F G1(l) G1(v) / (4 cos_l cos_v), times
        pi C cos_l / d^2, with the given D and G1."""
        kd, c = np.array([0.1, 0.05, 0.02]), np.array([1.5, 1.5, 1.5])
        eta, k = np.array([0.2, 0.9, 1.1]), np.array([3.9, 2.4, 2.1])
        ax, ay = alpha
        tangent = np.array([math.cos(math.radians(30.0)), 0.0, -math.sin(math.radians(30.0))])
        light = np.array([0.4, 1.2, -0.8])
        material = {
            "model": "cook-torrance",
            "diffuse": list(kd),
            "distribution": distribution,
            "alpha": [ax, ay],
            "ior": list(eta),
            "extinction": list(k),
        }
        doc = _doc(
            [{"type": "point", "position": list(light), "color": list(c), "attenuation": [0, 0, 1]}],
            material,
            {"tangent": list(tangent)},
        )
        color, covered, facts = self.render(doc)
        self.assertTrue(covered.all())
        self.assertEqual(facts["mitsuba_passes"], 2)
        p = _plane_hits()
        to_light = light - p
        r = np.linalg.norm(to_light, axis=-1)
        wl = to_light / r[..., None]
        wv = (EYE - p) / np.linalg.norm(EYE - p, axis=-1, keepdims=True)
        bitangent = np.cross([0.0, 1.0, 0.0], tangent)  # n x t
        frame = np.stack([tangent, bitangent, [0.0, 1.0, 0.0]])  # rows: local x, y, z
        lo, vo = wl @ frame.T, wv @ frame.T
        h = (lo + vo) / np.linalg.norm(lo + vo, axis=-1, keepdims=True)
        d = (_ggx if distribution == "ggx" else _beckmann)(h, ax, ay)
        f_spec = (
            d[..., None]
            * _fresnel_conductor(np.sum(h * vo, axis=-1), eta, k)
            * (g1(lo, ax, ay) * g1(vo, ax, ay))[..., None]
            / (4.0 * lo[..., 2] * vo[..., 2])[..., None]
        )
        want = (kd / math.pi + f_spec) * (math.pi * c) * (lo[..., 2] / r**2)[..., None]
        self.assertGreater(want.max(), 0.5)  # the highlight is in the picture
        return color, want, doc, bitangent

    def test_cook_torrance_anisotropic_ggx_by_hand(self):
        """GGX, alpha = [0.15, 0.5]: Mitsuba equals the formulas (and the
        tangent, written as texture coordinates, reaches it)."""
        color, want, doc, bitangent = self._microfacet_plane("ggx", (0.15, 0.5), _ggx_g1)
        np.testing.assert_allclose(color, want, rtol=2e-4, atol=1e-6)
        doc["objects"][0]["tangent"] = list(bitangent)
        turned, _, _ = self.render(doc)
        self.assertGreater(np.abs(turned - color).max(), 0.05)

    def test_cook_torrance_beckmann_smith_is_rational(self):
        """Beckmann, alpha = [0.3, 0.12] (grazing enough for the shadowing
        to matter): Mitsuba equals the formulas with Walter's rational G1
        (to 3e-4), not those with the exact Lambda (0.15 % off here; each
        G1 is up to 0.31 % off, G = G1 G1 up to about 0.6 %)."""
        g1 = lambda w, ax, ay: _beckmann_g1(w, ax, ay, rational=True)  # noqa: E731
        color, want, _, _ = self._microfacet_plane("beckmann", (0.3, 0.12), g1)
        np.testing.assert_allclose(color, want, rtol=3e-4, atol=1e-6)
        exact = lambda w, ax, ay: _beckmann_g1(w, ax, ay, rational=False)  # noqa: E731
        _, want_exact, _, _ = self._microfacet_plane("beckmann", (0.3, 0.12), exact)
        spec = want_exact > 1e-3
        relative = np.abs(color[spec] / want_exact[spec] - 1.0).max()
        self.assertGreater(relative, 1e-3)
        self.assertLess(relative, 0.0065)
        print(f"\nBeckmann: Mitsuba (rational Smith G) against the exact Lambda: up to {100 * relative:.2f} %")

    def test_scene_files_equal_the_formulas_at_mitsubas_hit_points(self):
        """Two of mitsuba_scenes/ (the Beckmann copper sphere: a named
        conductor under a point and a directional light; the anisotropic GGX
        tube: the tangent written as texture coordinates on a curved mesh)
        rendered by Mitsuba equal the formulas at Mitsuba's own hit points
        and normals (tangent: dp/du made orthogonal to the shading normal)
        to float32 rounding, away from the terminator band; with the exact
        Beckmann Lambda (what glint is to compute) the copper sphere is
        still within 0.3/255."""
        for name in ("m04_ct_beckmann_copper", "m06_ct_ggx_anisotropic_tube"):
            with self.subTest(scene=name):
                path = HERE / "mitsuba_scenes" / f"{name}.toml"
                ms.ensure_meshes([path])
                scene = ms.load_mitsuba_scene(path)
                color, covered, facts = ms.render_mitsuba(scene, self.dir)
                inner = covered & ~facts["terminator"]
                self.assertGreater(inner.sum(), 5000)
                want = _formula_picture(scene, facts["aovs"])
                self.assertGreater(want[inner].max(), 0.8)  # highlights are in the picture
                np.testing.assert_allclose(color[inner], want[inner], rtol=1e-4, atol=2e-6)
                if name.startswith("m04"):
                    exact = _formula_picture(scene, facts["aovs"], exact_beckmann=True)
                    self.assertLess(np.abs(np.clip(exact, 0, 1) - np.clip(color, 0, 1))[inner].max() * 255, 0.3)

    def test_roughness_is_alpha_squared_and_conductor_names(self):
        brdf = ms.brdf_of({"model": "cook-torrance", "roughness": 0.5, "conductor": "Au"}, "lambert", (0, 0, 0), "m")
        self.assertEqual(brdf.alpha, (0.25, 0.25))
        diffuse, spec = ms.bsdf_dicts(brdf)
        self.assertEqual(spec["material"], "Au")
        self.assertEqual(spec["alpha"], 0.25)
        self.assertNotIn("alpha_u", spec)
        brdf = ms.brdf_of(
            {"model": "cook-torrance", "alpha": [0.1, 0.3], "ior": 1.5, "distribution": "beckmann"}, "x", (0, 0, 0), "m"
        )
        _, spec = ms.bsdf_dicts(brdf)
        self.assertEqual((spec["alpha_u"], spec["alpha_v"], spec["distribution"]), (0.1, 0.3, "beckmann"))
        self.assertEqual(spec["k"]["value"], [0.0, 0.0, 0.0])
        self.assertEqual(spec["eta"]["value"], [1.5, 1.5, 1.5])

    def test_tangent_texcoords_give_projected_dpdu(self):
        """dp/du of every triangle (solved from its corners' texture
        coordinates) lies along the tangent projected onto its plane."""
        mesh = uv_sphere(1.0, 12, 6)
        t = np.array([0.2, 1.0, 0.3])
        uvs, uv_tris = ms.tangent_texcoords(mesh, t)
        p = mesh.positions.astype(np.float64)[mesh.triangles]
        uv = uvs[uv_tris]
        dp1, dp2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        du1, du2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
        det = du1[:, 0] * du2[:, 1] - du1[:, 1] * du2[:, 0]
        dpdu = (du2[:, 1, None] * dp1 - du1[:, 1, None] * dp2) / det[:, None]
        n = np.cross(dp1, dp2)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        proj = t / np.linalg.norm(t) - (n @ (t / np.linalg.norm(t)))[:, None] * n
        cos = np.sum(dpdu * proj, axis=1) / (np.linalg.norm(dpdu, axis=1) * np.linalg.norm(proj, axis=1))
        np.testing.assert_allclose(cos, 1.0, atol=1e-5)

    def test_refusals_name_the_field(self):
        point = {"type": "point", "position": [0, 2, 0], "color": [1, 1, 1], "attenuation": [0, 0, 1]}
        lambert = {"model": "lambert", "diffuse": [0.5, 0.5, 0.5]}
        cases = [
            (_doc([{**point, "attenuation": [1, 0, 0]}], lambert), "attenuation"),
            (_doc([point], {"diffuse": [0.5, 0.5, 0.5]}), "blinn-phong"),
            (_doc([point, {"type": "ambient", "color": [0.1, 0.1, 0.1]}], lambert), "ambient"),
            (_doc([{**point, "type": "spot", "exponent": 2.0}], lambert), "lights[0].exponent"),
            (_doc([{**point, "shadows": 1}], lambert), "lights[0].shadows"),
            (_doc([point], lambert, more_objects=[{"mesh": "plane.obj", "material": "m"}]), "lights[0].shadows"),
            (
                _doc(
                    [{**point, "shadows": True}, point], lambert, more_objects=[{"mesh": "plane.obj", "material": "m"}]
                ),
                "lights[1].shadows",
            ),
            (_doc([point], {"model": "cook-torrance", "alpha": 0.2, "specular": [0.04] * 3}), "Schlick"),
            (_doc([point], {"model": "cook-torrance", "alpha": 0.2, "ior": 1.5, "geometry": "v-cavity"}), "geometry"),
            (_doc([point], {"model": "cook-torrance", "alpha": 0.2, "roughness": 0.3, "ior": 1.5}), "exactly one"),
            (_doc([point], {"model": "cook-torrance", "alpha": [0.1, 0.3], "ior": 1.5}), "tangent"),
            (_doc([point], {**lambert, "emission": [0.1, 0, 0]}), "emission"),
        ]
        for doc, word in cases:
            with self.subTest(word=word), self.assertRaises(ms.MitsubaError) as caught:
                ms.load_mitsuba_scene(self.dir / "scene.toml", doc)
            self.assertIn(word, str(caught.exception))

    def test_shadow_switches_are_read(self):
        """`shadows` per light, or for every light in [shading]; with every
        light shadowed a scene of two objects is accepted, and a one-object
        scene is accepted either way."""
        point = {"type": "point", "position": [0, 2, 0], "color": [1, 1, 1], "attenuation": [0, 0, 1]}
        lambert = {"model": "lambert", "diffuse": [0.5, 0.5, 0.5]}
        second = [{"mesh": "plane.obj", "material": "m", "translate": [0, -1, 0]}]
        scene = ms.load_mitsuba_scene(self.dir / "s.toml", _doc([point, {**point, "shadows": True}], lambert))
        self.assertEqual(scene.shadowed, [False, True])
        doc = _doc([point, point], lambert, more_objects=second)
        doc["shading"]["shadows"] = True
        scene = ms.load_mitsuba_scene(self.dir / "s.toml", doc)
        self.assertEqual(scene.shadowed, [True, True])
        self.assertTrue(scene.has_shadows)
        self.assertFalse(ms.load_mitsuba_scene(self.dir / "s.toml", _doc([point], lambert)).has_shadows)

    def test_spot_light_cone_and_orientation_by_hand(self):
        """A spot (cutoff 35 degrees, exponent 0, attenuation [0, 0, 2])
        tilted off the vertical on a Lambert plane: k_d / pi * (pi C / c) /
        d^2 * cos inside the cone around its direction, 0 outside, the edge
        hard (no falloff band); pixels within 1e-4 of the cone in cos are
        left out. A light turned the wrong way (to_world's +z not the
        direction) would light another disk."""
        kd, c = np.array([0.8, 0.7, 0.6]), np.array([3.0, 2.0, 1.0])
        position, direction = np.array([-0.4, 1.6, 0.2]), np.array([0.5, -1.0, -0.4])
        light = {
            "type": "spot",
            "position": list(position),
            "direction": list(direction),
            "cutoff": 35.0,
            "exponent": 0.0,
            "color": list(c),
            "attenuation": [0, 0, 2],
        }
        color, covered, facts = self.render(_doc([light], {"model": "lambert", "diffuse": list(kd)}))
        self.assertTrue(covered.all())
        self.assertEqual(facts["mitsuba_passes"], 1)
        p = _plane_hits()
        to_p = p - position
        r = np.linalg.norm(to_p, axis=-1)
        cos_axis = to_p @ (direction / np.linalg.norm(direction)) / r
        inside = cos_axis >= math.cos(math.radians(35.0))
        want = np.where(
            inside[..., None], kd * (math.pi * c / 2.0) / math.pi * (position[1] / r / r**2)[..., None], 0.0
        )
        clear = np.abs(cos_axis - math.cos(math.radians(35.0))) > 1e-4
        self.assertGreater((inside & clear).sum(), 100)
        self.assertGreater((~inside & clear).sum(), 100)
        np.testing.assert_allclose(color[clear], want[clear], rtol=2e-5, atol=1e-7)

    def test_hard_shadow_of_a_square_by_hand(self):
        """A unit square at y = 1 over the plane y = 0, a point light above:
        on the ground, 0 where the segment to the light crosses the square
        (its shadow, the square projected from the light), the unshadowed
        radiance elsewhere; pixels within 1e-3 of the shadow's edge, and
        those where the camera sees the square, are left out."""
        write_obj(self.dir / "square.obj", plane(1.0, 1))
        kd, c = np.array([0.6, 0.6, 0.6]), np.array([4.0, 4.0, 4.0])
        light = np.array([0.3, 3.0, -0.2])
        occluder = {"mesh": "square.obj", "material": "m", "translate": [0.0, 1.0, 0.0]}
        doc = _doc(
            [{"type": "point", "position": list(light), "color": list(c), "attenuation": [0, 0, 1], "shadows": True}],
            {"model": "lambert", "diffuse": list(kd)},
            more_objects=[occluder],
        )
        color, covered, _ = self.render(doc)
        d = _pixel_rays()
        t_square = (1.0 - EYE[1]) / d[..., 1]
        q = EYE + t_square[..., None] * d
        sees_square = (np.abs(q[..., 0]) <= 0.5 + 1e-3) & (np.abs(q[..., 2]) <= 0.5 + 1e-3)
        p = _plane_hits()
        s = (1.0 - p[..., 1]) / (light[1] - p[..., 1])  # where the segment to the light is at y = 1
        x = p + s[..., None] * (light - p)
        margin = np.maximum(np.abs(x[..., 0]), np.abs(x[..., 2])) - 0.5
        shadow, clear = margin < 0.0, (np.abs(margin) > 1e-3) & ~sees_square
        to_light = light - p
        r = np.linalg.norm(to_light, axis=-1)
        lit = kd * c * (to_light[..., 1] / r / r**2)[..., None]
        want = np.where(shadow[..., None], 0.0, lit)
        self.assertGreater((shadow & clear).sum(), 50)
        self.assertGreater((~shadow & clear).sum(), 500)
        np.testing.assert_allclose(color[clear], want[clear], rtol=2e-5, atol=1e-7)


#: A stand-in for glint in run_scene's shadow path: it "renders" a scene
#: file with Mitsuba, the shadowed scene with its occluder (object 1) moved
#: by SHIFT along x, the unshadowed copy without the occluder at all; its
#: shadow AOV marks where the (moved) occluder darkens the picture.
FAKE_GLINT = """#!{python}
import sys, tomllib
from pathlib import Path
import numpy as np
sys.path.insert(0, {here!r})
import mitsuba_suite as ms
args = sys.argv[1:]
scene, out = Path(args[1]), Path(args[args.index("-o") + 1])
doc = tomllib.loads(scene.read_text())
if any(light.get("shadows") for light in doc["lights"]):
    doc["objects"][1]["translate"][0] += {shift!r}
else:
    doc["objects"] = doc["objects"][:1]
s = ms.load_mitsuba_scene(scene, doc)
color, covered, _ = ms.render_mitsuba(s, out.parent)
rgba = np.concatenate([np.clip(color, 0, 1), np.ones(covered.shape + (1,))], axis=-1)
np.save(out, rgba.astype(np.float32))
np.save(out.parent / "alpha.aov.npy", covered.astype(np.float32))
if "shadow" in args:
    # --aov shadow: 0 where the occluder takes the light (against a render
    # without it), 1 elsewhere and where nothing is drawn.
    clear = dict(doc, objects=doc["objects"][:1])
    free, _, _ = ms.render_mitsuba(ms.load_mitsuba_scene(scene, clear), out.parent)
    lum = lambda c: np.clip(c, 0, 1) @ np.array([0.2126, 0.7152, 0.0722])
    dark = covered & (lum(free) > 4 / 255) & (lum(color) < 0.5 * lum(free))
    np.save(out.parent / "shadow.aov.npy", np.where(dark, 0.0, 1.0).astype(np.float32))
"""

SQUARE_SCENE = """
[image]
width = 96
height = 64

[shading]
interpolation = "phong"

[camera]
eye = [0.3, 2.5, 3.0]
target = [0.0, 0.0, 0.0]
fov_y = 50.0

[[lights]]
type = "point"
position = [0.6, 3.0, -0.4]
color = [4.0, 4.0, 4.0]
attenuation = [0.0, 0.0, 1.0]
shadows = true

[materials.m]
model = "lambert"
diffuse = [0.6, 0.6, 0.6]

[[objects]]
mesh = "plane.obj"
material = "m"

[[objects]]
mesh = "square.obj"
material = "m"
translate = [0.0, 1.0, 0.0]
"""


@unittest.skipUnless(HAVE_MITSUBA, "the mitsuba package is not installed (conformance/install.sh)")
class ShadowPathTests(unittest.TestCase):
    """run_scene on a shadow scene (a square over a plane) with a stand-in
    glint: the unshadowed copy is rendered and the shadowed regions compared;
    a shadow in the right place passes, one moved by 0.15 fails on its IoU."""

    def run_with(self, shift):
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            write_obj(folder / "plane.obj", plane(40.0, 4))
            write_obj(folder / "square.obj", plane(1.0, 1))
            (folder / "scene.toml").write_text(SQUARE_SCENE)
            fake = folder / "glint"
            fake.write_text(FAKE_GLINT.format(python=sys.executable, here=str(HERE), shift=shift))
            fake.chmod(0o755)
            row = ms.run_scene(folder / "scene.toml", folder / "out", fake)
            self.assertTrue((folder / "out" / "scene" / "unshadowed" / "glint.npy").exists())
            return row

    def test_the_same_shadow_passes(self):
        row = self.run_with(0.0)
        self.assertEqual(row["status"], "pass", row.get("failures") or row.get("error"))
        self.assertEqual(row["shadow_iou"], 1.0)
        self.assertGreater(row["shadow_pixels_mitsuba"], ms.SHADOW_PIXELS_MIN)

    def test_a_moved_shadow_fails_on_its_iou(self):
        row = self.run_with(0.15)
        self.assertEqual(row["status"], "fail")
        self.assertLess(row["shadow_iou"], 0.9)
        self.assertTrue(any("shadowed-region IoU" in f for f in row["failures"]), row["failures"])


class ShadowMetricTests(unittest.TestCase):
    """The shadowed region, its IoU and the unshadowed copy of a scene file
    (mitsuba_suite.py's shadow metric, pure NumPy) on hand-made pictures."""

    def test_mask_iou_of_known_overlap(self):
        a = np.zeros((10, 10), dtype=bool)
        b = np.zeros((10, 10), dtype=bool)
        a[0:5] = True  # 50 pixels
        b[2:7] = True  # 50 pixels, 30 shared: union 70
        self.assertAlmostEqual(ms.mask_iou(a, b), 30 / 70)
        self.assertEqual(ms.mask_iou(a, a), 1.0)
        self.assertEqual(ms.mask_iou(a, ~a), 0.0)
        self.assertEqual(ms.mask_iou(np.zeros((3, 3), bool), np.zeros((3, 3), bool)), 1.0)
        with self.assertRaises(ValueError):
            ms.mask_iou(a, b[:5])

    def test_shadowed_region_rule(self):
        """Shadowed: covered, the unshadowed luma > 4/255 and the picture's
        below half of it; luma by Rec. 709 weights of the colour clamped to
        [0, 1]."""
        cases = [  # (unshadowed RGB, picture RGB, covered, shadowed?)
            ((0.5, 0.5, 0.5), (0.2, 0.2, 0.2), True, True),
            ((0.5, 0.5, 0.5), (0.26, 0.26, 0.26), True, False),  # above half
            ((0.5, 0.5, 0.5), (0.0, 0.0, 0.0), False, False),  # not covered
            ((3.5 / 255,) * 3, (0.0, 0.0, 0.0), True, False),  # not lit: unshadowed luma 3.5/255
            ((4.5 / 255,) * 3, (0.0, 0.0, 0.0), True, True),
            ((0.0, 0.5, 0.0), (0.5, 0.0, 0.0), True, True),  # luma 0.1063 < 0.5 * 0.3576
            ((0.0, 0.5, 0.0), (0.0, 0.0, 1.0), True, True),  # 0.0722 < 0.1788
            ((0.5, 0.0, 0.0), (0.0, 0.0, 0.75), True, False),  # 0.0542 >= 0.5 * 0.1063
            ((2.0, 2.0, 2.0), (0.6, 0.6, 0.6), True, False),  # clamped: 0.6 >= 0.5 * 1 (unclamped it would be)
        ]
        unshadowed = np.array([[list(u) + [1.0] for u, _, _, _ in cases]])
        picture = np.array([[list(p) + [1.0] for _, p, _, _ in cases]])
        covered = np.array([[cov for _, _, cov, _ in cases]])
        got = ms.shadowed_region(picture, unshadowed, covered)
        self.assertEqual(got[0].tolist(), [want for _, _, _, want in cases])

    def test_shadow_rows_and_threshold(self):
        """Two pictures whose shadows are squares offset by one column: the
        IoU of the regions, and the 0.99 rule on it."""
        h, w = 40, 40
        unshadowed = np.full((h, w, 3), 0.6)
        glint, mitsuba = unshadowed.copy(), unshadowed.copy()
        glint[10:30, 10:30] = 0.05  # 400 pixels
        mitsuba[10:30, 11:31] = 0.05  # 400 pixels, 380 shared
        covered = np.ones((h, w), dtype=bool)
        row, gm, mm = ms.shadow_rows(mitsuba, covered, glint, covered, unshadowed, covered)
        self.assertEqual(
            (row["shadow_pixels_glint"], row["shadow_pixels_mitsuba"], row["shadow_pixels_both"]), (400, 400, 380)
        )
        self.assertAlmostEqual(row["shadow_iou"], 380 / 420)
        self.assertEqual(len(ms.shadow_failures(row)), 1)
        self.assertIn("IoU", ms.shadow_failures(row)[0])
        self.assertEqual(ms.shadow_failures({**row, "shadow_iou": 0.99}), [])
        self.assertEqual(len(ms.shadow_failures({**row, "shadow_iou": 0.98999})), 1)
        self.assertEqual(len(ms.shadow_failures({**row, "shadow_iou": 1.0, "shadow_pixels_mitsuba": 10})), 1)

    def test_where_they_differ_counts_per_class(self):
        error = np.zeros((4, 4), dtype=np.int16)
        error[0, 0], error[1, 1], error[3, 3] = 9, 3, 2  # 2 is not over 2
        both = np.ones((4, 4), dtype=bool)
        edge = np.zeros((4, 4), dtype=bool)
        edge[0, 0] = True
        aovs = np.zeros((4, 4, 13))
        out = ms.where_they_differ(error, both, {"shadow_edge": edge}, aovs)
        self.assertEqual(out["over"], 2)
        self.assertEqual(out["by_class"], {"shadow_edge": 1, "elsewhere": 1})
        self.assertEqual(
            [(p["x"], p["y"], p["error"], p["in"]) for p in out["worst"]], [(0, 0, 9, ["shadow_edge"]), (1, 1, 3, [])]
        )

    def test_unshadowed_copy_of_a_scene_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp) / "scenes"
            folder.mkdir()
            scene = folder / "s.toml"
            scene.write_text(
                '[shading]\nshadows = true\ninterpolation = "phong"\n\n'
                '[[lights]]\ntype = "point"\nshadows = true  # on\n\n'
                '[[objects]]\nmesh = "../meshes/a.obj"  # the mesh\n'
            )
            text = ms.unshadowed_text(scene)
            self.assertNotIn("shadows", text)
            doc = ms.tomllib.loads(text)
            self.assertEqual(doc["objects"][0]["mesh"], str((Path(tmp) / "meshes" / "a.obj").resolve()))
            self.assertEqual(doc["shading"], {"interpolation": "phong"})
            self.assertEqual(doc["lights"], [{"type": "point"}])
            scene.write_text('lights = [{ type = "point", shadows = true }]\n')
            with self.assertRaises(ms.MitsubaError) as caught:
                ms.unshadowed_text(scene)
            self.assertIn("line of its own", str(caught.exception))


if __name__ == "__main__":
    unittest.main()

"""Tests of the conformance machinery itself (standard library unittest):

    python -m unittest discover -s conformance -p 'test_*.py'

Expected values come from hand calculation, not from the code's own output.
The Mesa tests need the packages of install.sh.
"""

from __future__ import annotations

import math
import struct
import sys
import tempfile
import unittest
import zlib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from compare import (  # noqa: E402
    compare,
    dilate,
    discontinuity_mask,
    label_edges,
    occlusion_edges,
    quantize,
    write_png,
)
from meshes import (  # noqa: E402
    _read_regular_obj,
    ensure_suite_meshes,
    face_normals,
    open_cap,
    plane,
    read_obj,
    sheets,
    torus,
    triangle,
    unshared,
    uv_sphere,
    write_obj,
)
from reference import EyeLight, shade  # noqa: E402
from scene import Material, SceneError, look_at, parse_scene, perspective, world_from_object  # noqa: E402


def _light(position, **kw) -> EyeLight:
    base = dict(
        ambient=np.zeros(3),
        diffuse=np.ones(3),
        specular=np.ones(3),
        spot_direction=np.array([0.0, 0.0, -1.0]),
        spot_cutoff=180.0,
        spot_exponent=0.0,
        attenuation=np.array([1.0, 0.0, 0.0]),
    )
    base.update({k: np.asarray(v, dtype=np.float64) if isinstance(v, (list, tuple)) else v for k, v in kw.items()})
    return EyeLight(position=np.asarray(position, dtype=np.float64), **base)


class ReferenceEquation(unittest.TestCase):
    m = Material(
        emission=(0.01, 0.02, 0.03),
        ambient=(0.1, 0.2, 0.3),
        diffuse=(0.4, 0.3, 0.2),
        specular=(0.5, 0.5, 0.5),
        shininess=2.0,
    )

    def test_head_on_directional_light(self):
        # N = L = V = +z: N.L = N.H = 1, so I = ke + ka Ag + ka A + kd D + ks S.
        light = _light([0, 0, 1, 0], ambient=[0.1, 0.1, 0.1], diffuse=[0.5, 0.5, 0.5], specular=[0.2, 0.2, 0.2])
        got = shade([[0, 0, -3]], [[0, 0, 1]], [True], self.m, [light], (0.2, 0.2, 0.2), local_viewer=False)
        want = np.array(
            [0.01 + 0.02 + 0.01 + 0.2 + 0.1, 0.02 + 0.04 + 0.02 + 0.15 + 0.1, 0.03 + 0.06 + 0.03 + 0.1 + 0.1]
        )
        np.testing.assert_allclose(got[0], want, atol=1e-12)

    def test_blinn_and_phong_specular_at_45_degrees(self):
        # L = normalize(1, 0, 1), N = V = +z: N.L = cos 45; Blinn N.H = cos 22.5,
        # Phong R = (-sin 45, 0, cos 45), R.V = cos 45. Shininess 2.
        light = _light([1, 0, 1, 0], diffuse=[0, 0, 0])
        args = ([[0, 0, -3]], [[0, 0, 1]], [True], self.m, [light], (0, 0, 0))
        blinn = shade(*args, local_viewer=False, clamp=False)[0] - np.array(self.m.emission)
        phong = shade(*args, model="phong", local_viewer=False, clamp=False)[0] - np.array(self.m.emission)
        np.testing.assert_allclose(blinn, 0.5 * math.cos(math.pi / 8) ** 2, atol=1e-12)
        np.testing.assert_allclose(phong, 0.5 * 0.5, atol=1e-12)

    def test_light_behind_the_surface_gives_ambient_only(self):
        light = _light([0, 0, -1, 0], ambient=[1, 1, 1])
        got = shade([[0, 0, -3]], [[0, 0, 1]], [True], self.m, [light], (0, 0, 0), local_viewer=False)
        np.testing.assert_allclose(got[0], np.add(self.m.emission, self.m.ambient), atol=1e-12)

    def test_two_sided_reverses_the_normal_of_back_faces(self):
        light = _light([0, 0, -1, 0], specular=[0, 0, 0])
        got = shade([[0, 0, -3]], [[0, 0, 1]], [False], self.m, [light], (0, 0, 0), local_viewer=False, two_sided=True)
        np.testing.assert_allclose(got[0], np.add(self.m.emission, self.m.diffuse), atol=1e-12)

    def test_point_light_attenuation_and_local_viewer(self):
        # Light 2 units in front of the point: r = 2, att = 1 / (1 + 0.5 * 2 + 0.25 * 4) = 1/3.
        # Local viewer at the origin, also along +z: N.H = 1.
        light = _light([0, 0, -1, 1], attenuation=[1.0, 0.5, 0.25])
        got = shade([[0, 0, -3]], [[0, 0, 1]], [True], self.m, [light], (0, 0, 0), clamp=False)
        want = np.add(self.m.emission, (np.add(self.m.diffuse, self.m.specular)) / 3.0)
        np.testing.assert_allclose(got[0], want, atol=1e-12)

    def test_spot_cone_drops_the_whole_light_and_exponent_inside(self):
        # Spot at (0, 0, -1) pointing down -z: the point (0, 0, -3) is on its axis
        # (spot factor 1); the point (3, 0, -3) is 56 degrees off it, outside 30.
        light = _light([0, 0, -1, 1], ambient=[1, 1, 1], spot_cutoff=30.0, spot_exponent=3.0)
        outside = shade([[3, 0, -3]], [[0, 0, 1]], [True], self.m, [light], (0, 0, 0), clamp=False)
        np.testing.assert_allclose(outside[0], self.m.emission, atol=1e-12)
        # 20 degrees off the axis: factor cos(20)^3 on every term.
        x = 2.0 * math.tan(math.radians(20.0))
        inside = shade([[x, 0, -3]], [[0, 0, 1]], [True], self.m, [light], (0, 0, 0), clamp=False, local_viewer=False)
        n_dot_l = math.cos(math.radians(20.0))
        h = np.array([-math.sin(math.radians(20.0)), 0, n_dot_l]) + [0, 0, 1]
        n_dot_h = h[2] / np.linalg.norm(h)
        want = np.add(self.m.emission, n_dot_l**3 * (np.add(self.m.ambient, np.multiply(self.m.diffuse, n_dot_l))))
        want = want + n_dot_l**3 * np.multiply(self.m.specular, n_dot_h**2)
        np.testing.assert_allclose(inside[0], want, atol=1e-12)

    def test_zero_shininess_is_one_and_clamping(self):
        m = Material(diffuse=(0, 0, 0), ambient=(0, 0, 0), specular=(0.7, 0.7, 0.7), shininess=0.0)
        light = _light([1, 0, 1, 0], specular=[2, 2, 2])
        got = shade([[0, 0, -3]], [[0, 0, 1]], [True], m, [light], (0, 0, 0), local_viewer=False, clamp=False)
        np.testing.assert_allclose(got[0], 1.4, atol=1e-12)
        got = shade([[0, 0, -3]], [[0, 0, 1]], [True], m, [light], (0, 0, 0), local_viewer=False)
        np.testing.assert_allclose(got[0], 1.0, atol=1e-12)


class Matrices(unittest.TestCase):
    def test_rotation_order_is_x_then_y_then_z(self):
        # (0, 1, 0): Rx(90) -> (0, 0, 1); Ry(90) -> (1, 0, 0); scale 2 first, then translate.
        m = world_from_object((1.0, 2.0, 3.0), (90.0, 90.0, 0.0), 2.0)
        np.testing.assert_allclose(m @ [0, 1, 0, 1], [3.0, 2.0, 3.0, 1.0], atol=1e-12)
        # Rz(90) last: (1, 0, 0) -> Ry(0) -> Rz(90) -> (0, 1, 0).
        np.testing.assert_allclose(world_from_object(rotate=(0, 0, 90)) @ [1, 0, 0, 0], [0, 1, 0, 0], atol=1e-12)

    def test_look_at_and_perspective(self):
        view = look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
        np.testing.assert_allclose(view @ [0, 0, 0, 1], [0, 0, -5, 1], atol=1e-12)
        np.testing.assert_allclose(view @ [1, 0, 5, 1], [1, 0, 0, 1], atol=1e-12)
        proj = perspective(90.0, 2.0, 1.0, 10.0)
        near = proj @ [0, 0, -1, 1]
        far = proj @ [0, 0, -10, 1]
        self.assertAlmostEqual(near[2] / near[3], -1.0)
        self.assertAlmostEqual(far[2] / far[3], 1.0)
        corner = proj @ [2, 1, -1, 1]  # tan(45) = 1 at depth 1; aspect 2
        np.testing.assert_allclose(corner[:2] / corner[3], [1, 1], atol=1e-12)


class SceneReading(unittest.TestCase):
    mesh = {"m": plane(2.0, 1)}

    def test_defaults_and_no_implicit_global_ambient(self):
        sc = parse_scene({"lights": [{"type": "point"}], "objects": [{"mesh": "m"}]}, self.mesh)
        self.assertEqual(sc.global_ambient, (0.0, 0.0, 0.0))
        light = sc.lights[0]
        self.assertEqual((light.ambient, light.diffuse, light.specular), ((0, 0, 0), (1, 1, 1), (1, 1, 1)))
        self.assertEqual(sc.objects[0].material, Material())

    def test_ambient_lights_sum_and_color_shorthand(self):
        doc = {
            "lights": [
                {"type": "ambient", "color": [0.1, 0.2, 0.3]},
                {"type": "ambient", "color": [0.1, 0.1, 0.1]},
                {"type": "directional", "direction": [0, -2, 0], "color": [0.5, 0.6, 0.7], "specular": [1, 0, 0]},
            ]
        }
        sc = parse_scene(doc, self.mesh)
        np.testing.assert_allclose(sc.global_ambient, [0.2, 0.3, 0.4])
        light = sc.lights[0]
        self.assertEqual(light.position, (0.0, 1.0, 0.0, 0.0))  # minus the unit direction, w = 0
        self.assertEqual(light.diffuse, (0.5, 0.6, 0.7))
        self.assertEqual(light.specular, (1.0, 0.0, 0.0))

    def test_materials_presets_and_overrides(self):
        doc = {
            "materials": {"shiny": {"preset": "Red_Plastic", "shininess": 64}},
            "objects": [{"mesh": "m", "material": "shiny"}, {"mesh": "m", "material": "gold"}],
        }
        sc = parse_scene(doc, self.mesh)
        self.assertEqual(sc.objects[0].material.diffuse, (0.5, 0.0, 0.0))
        self.assertEqual(sc.objects[0].material.shininess, 64.0)
        self.assertEqual(sc.objects[1].material.shininess, 51.2)

    def test_errors_name_the_field(self):
        for doc, needle in [
            ({"objects": [{"shape": "sphere"}]}, "objects[0]"),
            ({"lights": [{"type": "spot", "cutoff": 95}]}, "lights[0].cutoff"),
            ({"lights": [{"type": "point", "attenuation": [0, 0, 0]}]}, "lights[0].attenuation"),
            ({"image": {"widht": 3}}, "widht"),
            ({"camera": {"eye": [0, 0, 0], "target": [0, 0, 0]}}, "camera"),
            ({"objects": [{"mesh": "m", "material": "no such"}]}, "unknown material preset"),
        ]:
            with self.assertRaises(SceneError) as caught:
                parse_scene(doc, self.mesh)
            self.assertIn(needle, str(caught.exception))


class Meshes(unittest.TestCase):
    def _check_closed_and_outward(self, mesh):
        fn = face_normals(mesh)
        vn = mesh.normals[mesh.triangles].mean(axis=1)
        self.assertTrue(np.all(np.sum(fn * vn, axis=1) > 0.8))
        # Watertight and consistently oriented: every directed edge once, its reverse once.
        t = mesh.triangles.astype(np.int64)
        edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        as_set = {tuple(e) for e in edges.tolist()}
        self.assertEqual(len(as_set), len(edges))
        self.assertTrue(all((b, a) in as_set for a, b in as_set))

    def test_counts_orientation_and_closure(self):
        self.assertEqual(uv_sphere(1.0, 16, 8).triangle_count, 2 * 16 * 7)
        self.assertEqual(torus(1.0, 0.25, 12, 6).triangle_count, 2 * 12 * 6)
        self.assertEqual(plane(2.0, 3).triangle_count, 18)
        self._check_closed_and_outward(torus(1.0, 0.25, 12, 6))
        np.testing.assert_allclose(face_normals(plane(2.0, 3)), np.tile([0, 1, 0], (18, 1)), atol=1e-7)

    def test_sphere_is_outward_and_unit(self):
        s = uv_sphere(2.0, 16, 8)
        np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0, atol=1e-6)
        fn = face_normals(s)
        centroids = s.positions[s.triangles].mean(axis=1)
        self.assertTrue(np.all(np.sum(fn * centroids, axis=1) > 0))

    def test_obj_round_trip_is_exact(self):
        mesh = unshared(torus(1.0, 0.3, 8, 5))
        with tempfile.TemporaryDirectory() as d:
            write_obj(Path(d) / "t.obj", mesh, "test")
            back = read_obj(Path(d) / "t.obj")
        np.testing.assert_array_equal(back.positions[back.triangles], mesh.positions[mesh.triangles])
        np.testing.assert_allclose(back.normals[back.triangles], mesh.normals[mesh.triangles], atol=1e-7)


class MoreMeshes(unittest.TestCase):
    def test_open_cap_is_open_and_outward(self):
        cap = open_cap(1.0, 8, 3, 90.0)
        self.assertEqual(cap.triangle_count, 2 * 8 * 3 - 8)
        fn = face_normals(cap)
        centroids = cap.positions[cap.triangles].mean(axis=1)
        self.assertTrue(np.all(np.sum(fn * centroids, axis=1) > 0))
        # The rim (8 edges at the equator) is used by one triangle each: open.
        # Vertices are welded by position first (the seam and the pole are split).
        _, welded = np.unique(cap.positions, axis=0, return_inverse=True)
        t = welded.reshape(-1)[cap.triangles].astype(np.int64)
        edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        directed = {tuple(e) for e in edges.tolist()}
        boundary = [e for e in directed if (e[1], e[0]) not in directed]
        self.assertEqual(len(boundary), 8)
        rim = np.unique(cap.positions, axis=0)[np.array(boundary).reshape(-1)]
        np.testing.assert_allclose(rim[:, 1], 0.0, atol=1e-6)

    def test_triangle_faces_its_normal(self):
        tri = triangle((0, 0, 0), (1, 0, 0), (0, 1, 0))
        np.testing.assert_allclose(tri.normals, np.tile([0, 0, 1], (3, 1)))

    def test_sheets_separate_meshes_that_only_pass_through_each_other(self):
        a, b = uv_sphere(1.0, 8, 4), uv_sphere(1.0, 8, 4)
        both = type(a)(
            np.concatenate([a.positions, b.positions + [0.5, 0.0, 0.0]]),
            np.concatenate([a.normals, b.normals]),
            np.concatenate([a.triangles, b.triangles + len(a.positions)]),
        )
        labels = sheets(both)
        self.assertEqual(len(set(labels[: a.triangle_count].tolist())), 1)
        self.assertEqual(len(set(labels.tolist())), 2)
        # Unshared (faceted) vertices are welded by position: still one sheet.
        self.assertEqual(len(set(sheets(unshared(torus(1.0, 0.3, 8, 5))).tolist())), 1)
        # Two triangles touching at one corner only are two sheets.
        two = type(a)(
            [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]],
            np.tile([0.0, 0.0, 1.0], (5, 1)),
            [[0, 1, 2], [0, 3, 4]],
        )
        self.assertEqual(sheets(two).tolist(), [0, 1])

    def test_fast_obj_reader_agrees_with_the_general_one(self):
        mesh = unshared(torus(1.0, 0.3, 8, 5))
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "t.obj"
            write_obj(path, mesh, "two\nlines")
            self.assertIsNotNone(_read_regular_obj(path))
            fast = read_obj(path)
            # The same file with a quad and a comment after a statement: the general path.
            text = path.read_text() + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 # corner\nvn 0 0 1\n"
            n = len(mesh.positions)
            text += f"f {n + 1}//{n + 1} {n + 2}//{n + 1} {n + 3}//{n + 1} {n + 4}//{n + 1}\n"
            path.write_text(text)
            self.assertIsNone(_read_regular_obj(path))
            general = read_obj(path)
        self.assertEqual(general.triangle_count, fast.triangle_count + 2)
        np.testing.assert_array_equal(
            general.positions[general.triangles][: fast.triangle_count], fast.positions[fast.triangles]
        )
        np.testing.assert_array_equal(
            general.normals[general.triangles][: fast.triangle_count], fast.normals[fast.triangles]
        )

    def test_only_the_meshes_asked_for_are_written(self):
        with tempfile.TemporaryDirectory() as d:
            written = ensure_suite_meshes(d, only={"plane_one.obj", "near_triangle.obj"})
            self.assertEqual(sorted(p.name for p in written), ["near_triangle.obj", "plane_one.obj"])
            self.assertEqual(ensure_suite_meshes(d, only={"plane_one.obj"}), [])  # up to date
            self.assertEqual(read_obj(Path(d) / "plane_one.obj").triangle_count, 2)


class Comparison(unittest.TestCase):
    def test_metrics_on_a_known_difference(self):
        ref = np.full((4, 5, 4), 0.4, dtype=np.float32)  # 102 / 255, away from a rounding tie
        test = ref.copy()
        test[0, 0, 0] += 2.0 / 255.0  # 2 levels
        test[1, 1, 1] += 10.0 / 255.0  # 10 levels
        cov = np.ones((4, 5), dtype=bool)
        cov_test = cov.copy()
        cov_test[3, 4] = False
        exempt = np.zeros_like(cov)
        m = compare(ref, cov, test, cov_test, exempt)
        self.assertAlmostEqual(m.iou, 19 / 20)
        self.assertAlmostEqual(m.within_1, 17 / 19)
        self.assertAlmostEqual(m.within_2, 18 / 19)
        self.assertEqual(m.max_error, 10)
        self.assertEqual((m.over_8, m.over_8_outside), (1, 1))
        exempt[1, 1] = True
        self.assertEqual(compare(ref, cov, test, cov_test, exempt).over_8_outside, 0)
        self.assertTrue(quantize(np.array([0.5 / 255, 1.49 / 255, 2.0]))[2] == 255)

    def test_edges_and_dilation(self):
        labels = np.zeros((5, 6), dtype=np.int32)
        labels[:, 3:] = 1
        edge = label_edges(labels)
        self.assertTrue(np.all(edge[:, 2:4]) and not edge[:, :2].any() and not edge[:, 4:].any())
        grown = dilate(edge, 1)
        self.assertTrue(np.all(grown[:, 1:5]) and not grown[:, 0].any())

    def test_occlusion_outline_between_two_sheets(self):
        # Left half: a plane facing the eye at depth 2; right half: at depth 4.
        h, w = 6, 8
        xs = (np.arange(w) + 0.5) / w - 0.5
        ys = 0.5 - (np.arange(h) + 0.5) / h
        xx, yy = np.meshgrid(xs, ys)
        depth = np.where(xx < 0, 2.0, 4.0)
        pos = np.stack([xx * depth, yy * depth, -depth], axis=-1)
        normal = np.broadcast_to([0.0, 0.0, 1.0], pos.shape)
        covered = np.ones((h, w), dtype=bool)
        edge = occlusion_edges(pos, normal, covered, depth / w)
        self.assertTrue(np.all(edge[:, 3:5]) and not edge[:, :3].any() and not edge[:, 5:].any())
        # One tilted continuous plane (z = -3 - x) has no outline.
        depth = 3.0 / (1.0 - xx)
        pos = np.stack([xx * depth, yy * depth, -depth], axis=-1)
        normal = np.broadcast_to(np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0), pos.shape)
        self.assertFalse(occlusion_edges(pos, normal, covered, depth / w).any())

    def test_sheet_boundaries_are_exempt(self):
        covered = np.ones((4, 6), dtype=bool)
        sheet = np.zeros((4, 6), dtype=np.int64)
        sheet[:, 3:] = 1
        mask = discontinuity_mask(covered, sheet_id=sheet)
        self.assertTrue(np.all(mask[:, 2:4]) and not mask[:, :2].any() and not mask[:, 4:].any())

    def test_compact_png_decodes_to_the_picture(self):
        rng = np.random.default_rng(3)
        img = (rng.random((5, 7, 3)) * 255).astype(np.uint8)
        img[2] = img[1]
        with tempfile.TemporaryDirectory() as d:
            write_png(Path(d) / "c.png", img, compact=True)
            data = (Path(d) / "c.png").read_bytes()
        length = struct.unpack(">I", data[33:37])[0]
        rows = np.frombuffer(zlib.decompress(data[41 : 41 + length]), dtype=np.uint8).reshape(5, 1 + 21)
        self.assertTrue(np.all(rows[:, 0] == 4))  # Paeth
        out = np.zeros((5, 21), dtype=np.int64)
        for y in range(5):
            for x in range(21):
                a = out[y, x - 3] if x >= 3 else 0
                b = out[y - 1, x] if y else 0
                c = out[y - 1, x - 3] if y and x >= 3 else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                predictor = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                out[y, x] = (int(rows[y, 1 + x]) + predictor) % 256
        np.testing.assert_array_equal(out.reshape(5, 7, 3), img)

    def test_png_writer(self):
        img = np.zeros((2, 3, 3), dtype=np.uint8)
        img[0, 1] = [255, 10, 20]
        with tempfile.TemporaryDirectory() as d:
            write_png(Path(d) / "a.png", img)
            data = (Path(d) / "a.png").read_bytes()
        self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n")
        width, height, depth, color_type = struct.unpack(">IIBB", data[16:26])
        self.assertEqual((width, height, depth, color_type), (3, 2, 8, 2))
        length = struct.unpack(">I", data[33:37])[0]
        raw = zlib.decompress(data[41 : 41 + length])
        rows = np.frombuffer(raw, dtype=np.uint8).reshape(2, 1 + 9)
        self.assertTrue(np.all(rows[:, 0] == 0))
        np.testing.assert_array_equal(rows[:, 1:].reshape(2, 3, 3), img)


class MesaRendering(unittest.TestCase):
    """Needs the Mesa packages (install.sh)."""

    @classmethod
    def setUpClass(cls):
        from mesa import render_mesa

        cls.render = staticmethod(render_mesa)

    def _doc(self, **shading):
        return {
            "image": {"width": 40, "height": 30, "background": [0.25, 0.5, 0.75]},
            "shading": {"interpolation": "phong", **shading},
            "camera": {"eye": [0, 0, 4], "target": [0, -1, 0], "fov_y": 60, "near": 0.5, "far": 10},
            "lights": [{"type": "directional", "direction": [0, 0, -1]}],
            "objects": [{"mesh": "s", "material": {"diffuse": [1, 0, 0], "ambient": [0, 0, 0]}, "scale": 0.5}],
        }

    def test_layout_background_and_row_order(self):
        # The camera looks below the sphere: it appears in the upper half, and
        # glint's row 0 is the top.
        out = self.render(self._doc(), {"s": uv_sphere(1.0, 32, 16)})
        self.assertEqual(out["color"].shape, (30, 40, 4))
        self.assertEqual(out["color"].dtype, np.float32)
        rows = np.nonzero(out["covered"].any(axis=1))[0]
        self.assertTrue(rows.max() < 15, rows)
        np.testing.assert_allclose(out["color"][-1, 0], [0.25, 0.5, 0.75, 1.0])
        self.assertTrue(np.isinf(out["depth"][-1, 0]))
        self.assertEqual(int(out["id_coverage_mismatch"]), 0)
        # The sphere's centre is 4 * 4 / sqrt(17) = 3.881 deep along the view
        # axis (0, -1, -4); its nearest point 0.5 less: 3.381.
        self.assertTrue(3.381 < out["depth"][out["covered"]].min() < 3.40)

    def test_fixed_function_and_shader_agree_head_on(self):
        # A head-on directional light and the infinite viewer on a flat facet:
        # every path gives kd * N.L, the same for Gouraud, flat and Phong.
        facet = {"s": unshared(plane(2.0, 1))}
        doc = self._doc(local_viewer=False)
        doc["objects"][0]["rotate"] = [90.0, 0.0, 0.0]  # plane normal +y -> +z, facing the light
        doc["camera"] = {"eye": [0, 0, 4], "target": [0, 0, 0], "fov_y": 60, "near": 0.5, "far": 10}
        for interpolation in ("flat", "gouraud", "phong"):
            doc["shading"]["interpolation"] = interpolation
            out = self.render(doc, facet)
            self.assertTrue(out["covered"].any())
            lit = out["color"][out["covered"]][:, :3]
            np.testing.assert_allclose(
                lit, np.broadcast_to([1.0, 0.0, 0.0], lit.shape), atol=1e-6, err_msg=interpolation
            )

    def test_fixed_function_refuses_shininess_0_with_an_attenuated_light(self):
        doc = self._doc()
        doc["shading"]["interpolation"] = "gouraud"
        doc["objects"][0]["material"] = {"specular": [1, 1, 1], "shininess": 0}
        doc["lights"] = [{"type": "point", "position": [0, 0, 3], "attenuation": [1, 0, 0.1]}]
        with self.assertRaises(SceneError) as caught:
            self.render(doc, {"s": uv_sphere(1.0, 16, 8)})
        self.assertIn("shininess 0", str(caught.exception))
        # Unattenuated, or per pixel, it is drawn.
        doc["lights"][0]["attenuation"] = [1, 0, 0]
        self.assertTrue(self.render(doc, {"s": uv_sphere(1.0, 16, 8)})["covered"].any())
        doc["lights"][0]["attenuation"] = [1, 0, 0.1]
        doc["shading"]["interpolation"] = "phong"
        self.assertTrue(self.render(doc, {"s": uv_sphere(1.0, 16, 8)})["covered"].any())

    def test_sheet_ids_follow_the_objects(self):
        out = self.render(self._doc(), {"s": uv_sphere(1.0, 32, 16)})
        np.testing.assert_array_equal(out["sheet_id"] >= 0, out["covered"])

    def test_discontinuity_mask_flags_object_outline(self):
        out = self.render(self._doc(), {"s": uv_sphere(1.0, 32, 16)})
        mask = discontinuity_mask(out["covered"], object_id=out["object_id"], surface=out)
        self.assertTrue(mask[out["covered"] & ~dilate(~out["covered"], 2)].sum() == 0)
        self.assertTrue(mask[out["covered"] & dilate(~out["covered"], 1)].all())


class Runner(unittest.TestCase):
    def test_ci_marker_titles_and_meshes_used(self):
        from report import scene_title
        from run import in_ci_subset, suite_meshes_used

        with tempfile.TemporaryDirectory() as d:
            marked = Path(d) / "a.toml"
            marked.write_text(
                '# Emission alone: a sphere. More text.\n# ci\n\n[[objects]]\nmesh = "../meshes/sphere.obj"\n'
            )
            late = Path(d) / "b.toml"
            late.write_text('# A title\n\n# ci\n[[objects]]\nmesh = "elsewhere.obj"\n')
            self.assertTrue(in_ci_subset(marked))
            self.assertFalse(in_ci_subset(late))  # only the leading comment counts
            self.assertEqual(scene_title(marked), "Emission alone: a sphere")
            self.assertEqual(scene_title(late), "A title")
            self.assertEqual(suite_meshes_used([marked, late]), set())  # not under conformance/meshes
        here = Path(__file__).resolve().parent / "scenes"
        scenes = sorted(here.glob("*.toml"))
        self.assertGreaterEqual(len(scenes), 30)
        ci = [p for p in scenes if in_ci_subset(p)]
        self.assertGreaterEqual(3 * len(ci), len(scenes) - 2)  # about a third
        interpolations = set()
        lights = set()
        for path in ci:
            text = path.read_text()
            interpolations |= {i for i in ("flat", "gouraud", "phong") if f'interpolation = "{i}"' in text}
            lights |= {t for t in ("ambient", "directional", "point", "spot") if f'type = "{t}"' in text}
        self.assertEqual(interpolations, {"flat", "gouraud", "phong"})
        self.assertEqual(lights, {"ambient", "directional", "point", "spot"})
        self.assertIn("teapot_10k.obj", suite_meshes_used(ci))
        for path in scenes:
            self.assertTrue(path.read_text().startswith("# "), f"{path.name}: starts with what it tests")


if __name__ == "__main__":
    unittest.main()

"""Cameras: look-at, orthographic, OpenCV and OpenGL conversions, tested by projecting known points."""

from __future__ import annotations

import numpy as np
import pytest

import glint
from conftest import covered_centroid


def rodrigues(r):
    r = np.asarray(r, dtype=np.float64)
    angle = np.linalg.norm(r)
    if angle == 0:
        return np.eye(3)
    k = r / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def opencv_project(K, R, t, points):
    cam = points @ R.T + t
    uvw = cam @ K.T
    return uvw[:, :2] / uvw[:, 2:3], cam[:, 2]


K = np.array([[120.0, 0.0, 40.3], [0.0, 110.0, 21.7], [0.0, 0.0, 1.0]])
R = rodrigues([0.2, -0.4, 0.1])
T = np.array([0.3, -0.2, 6.0])
W, H = 96, 64


def random_points(count=50, seed=1):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, size=(count, 3))


@pytest.mark.parametrize("skew", [0.0, 3.5])
def test_from_opencv_projects_like_opencv(skew):
    k = K.copy()
    k[0, 1] = skew
    camera = glint.Camera.from_opencv(k, R, T, W, H, near=0.5, far=50)
    points = random_points()
    uv, z = opencv_project(k, R, T, points)
    projected = camera.project(points)
    # glint's pixel centres are at +0.5: OpenCV's (u, v) is glint's (u + 0.5, v + 0.5).
    assert np.allclose(projected[:, :2] - 0.5, uv, atol=2e-3)
    assert np.allclose(projected[:, 2], z, atol=1e-4)
    assert (camera.width, camera.height, camera.kind) == (W, H, "matrices")
    assert np.allclose(camera.eye, -R.T @ T, atol=1e-5)


def test_from_opencv_accepts_rodrigues_vectors_and_column_t():
    a = glint.Camera.from_opencv(K, R, T, W, H)
    b = glint.Camera.from_opencv(K, np.array([0.2, -0.4, 0.1]).reshape(3, 1), T.reshape(3, 1), W, H)
    points = random_points(10)
    assert np.allclose(a.project(points), b.project(points), atol=1e-4)


def test_to_opencv_round_trips():
    k = K.copy()
    k[0, 1] = 2.0
    camera = glint.Camera.from_opencv(k, R, T, W, H)
    k2, r2, t2 = camera.to_opencv()
    assert np.allclose(k2, k, rtol=1e-5, atol=1e-3)
    assert np.allclose(r2, R, atol=1e-6)
    assert np.allclose(t2, T, atol=1e-5)
    assert t2.shape == (3,)


def test_look_at_to_opencv_matches_the_pinhole_formula():
    camera = glint.Camera.look_at((0, 1, 5), (0, 0, 0), fov_y=60, width=200, height=100)
    k, r, t = camera.to_opencv()
    f = 0.5 * 100 / np.tan(np.radians(30))
    assert np.allclose(k, [[f, 0, 99.5], [0, f, 49.5], [0, 0, 1]], rtol=1e-5)
    points = random_points(20)
    uv, _ = opencv_project(k, r, t, points)
    assert np.allclose(camera.project(points)[:, :2] - 0.5, uv, atol=2e-3)
    # The target projects to the image centre; the eye is at camera-space origin.
    assert np.allclose(camera.project([[0, 0, 0]])[0, :2], [100, 50], atol=1e-4)
    assert np.allclose(r @ np.array([0, 1, 5]) + t, 0, atol=1e-5)


def test_to_opengl_and_from_opengl_round_trip_and_render_the_same(scene):
    camera = glint.Camera.look_at((1, 2, 4), (0, 0.3, 0), fov_y=35)
    view, projection = camera.to_opengl(width=scene.width, height=scene.height)
    assert view.shape == (4, 4) and projection.shape == (4, 4)
    assert np.allclose(view[3], [0, 0, 0, 1]) and np.allclose(projection[3], [0, 0, -1, 0])
    same = glint.Camera.from_opengl(view, projection)
    assert np.array_equal(glint.render(scene, camera).rgba, glint.render(scene, same).rgba)
    v2, p2 = same.to_opengl()
    assert np.array_equal(v2, view) and np.array_equal(p2, projection)
    # OpenCV -> glint -> OpenCV -> glint keeps the picture.
    k, r, t = camera.to_opencv(scene.width, scene.height)
    via_cv = glint.Camera.from_opencv(k, r, t, scene.width, scene.height, near=0.1, far=100)
    a = glint.render(scene, camera, aovs="object_id").object_id
    b = glint.render(scene, via_cv, aovs="object_id").object_id
    assert np.mean(a != b) < 0.01


def test_orthographic_projection():
    camera = glint.Camera.orthographic((0, 0, 5), (0, 0, 0), view_height=2, width=100, height=100)
    assert camera.kind == "orthographic"
    p = camera.project([[0.5, 0.5, 0], [-1, -1, 2]])
    assert np.allclose(p, [[75, 25, 5], [0, 100, 3]], atol=1e-4)
    with pytest.raises(ValueError, match="orthographic camera has no pinhole intrinsics"):
        camera.to_opencv()
    view, projection = camera.to_opengl()
    assert np.allclose(projection[3], [0, 0, 0, 1])


def test_a_tiny_sphere_lands_on_its_projected_pixel():
    # A world point that OpenCV projects to the integer pixel (20, 10): the
    # centre of glint's pixel (20, 10), i.e. (20.5, 10.5).
    u, v, depth = 20.0, 10.0, 5.0
    point = R.T @ (np.linalg.inv(K) @ np.array([u, v, 1.0]) * depth - T)
    camera = glint.Camera.from_opencv(K, R, T, W, H)
    scene = glint.Scene(samples=4)
    scene.add_shape("icosphere", radius=0.04, subdivisions=3, transform=glint.transform(translate=point))
    frame = glint.render(scene, camera, aovs=("alpha", "depth"))
    assert frame.alpha.shape == (H, W)
    assert np.allclose(covered_centroid(frame), [u + 0.5, v + 0.5], atol=0.15)
    assert np.unravel_index(np.argmax(frame.alpha), frame.alpha.shape) == (10, 20)
    assert abs(frame.depth[10, 20] - (depth - 0.04)) < 0.02
    # Elsewhere in the picture, through a look-at camera.
    look = glint.Camera.look_at((0.5, 1, 4), (0, 0, 0), fov_y=50, width=80, height=60)
    target = np.array([0.4, -0.3, 0.2])
    scene = glint.Scene(samples=4)
    scene.add_shape("icosphere", radius=0.03, subdivisions=3, transform=glint.transform(translate=target))
    frame = glint.render(scene, look, aovs="alpha")
    assert np.allclose(covered_centroid(frame), look.project([target])[0, :2], atol=0.15)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: glint.Camera.look_at((0, 0, 0), (0, 0, 0)), "target: must differ from eye"),
        (lambda: glint.Camera.look_at((0, 5, 0), (0, 0, 0)), "up: [0, 1, 0] is zero or parallel"),
        (lambda: glint.Camera.look_at((0, 0, 5), (0, 0, 0), fov_y=180), "fov_y: must be in (0, 180)"),
        (lambda: glint.Camera.look_at((0, 0, 5), (0, 0, 0), near=0), "near: must be a finite number > 0"),
        (lambda: glint.Camera.look_at((0, 0, 5), (0, 0, 0), near=2, far=1), "far: must be finite and greater"),
        (lambda: glint.Camera.look_at((0, 0, 5), (0, 0, 0), width=10), "width and height: give both or neither"),
        (lambda: glint.Camera.orthographic((0, 0, 5), (0, 0, 0), view_height=0), "view_height: must be"),
        (lambda: glint.Camera.from_opencv(K, np.eye(3) * 2, T, W, H), "R: must be a rotation matrix"),
        (lambda: glint.Camera.from_opencv(K, np.diag([1, 1, -1]), T, W, H), "R: must be a rotation matrix"),
        (lambda: glint.Camera.from_opencv(K.T, R, T, W, H), "K: must be upper triangular"),
        (lambda: glint.Camera.from_opencv(K * [[-1], [1], [1]], R, T, W, H), "K: fx and fy must be > 0"),
        (lambda: glint.Camera.from_opencv(K, R, T[:2], W, H), "t: must have 3 elements"),
        (lambda: glint.Camera.from_opencv(K, R, T, 0, H), "width: must be in 1..=16384"),
        (lambda: glint.Camera.from_opengl(np.eye(4) * 2, np.eye(4)), "view: must be rigid"),
        (lambda: glint.Camera.from_opengl(np.eye(4), np.zeros((4, 4))), "projection: must be invertible"),
        (lambda: glint.Camera.look_at((0, 0, 5), (0, 0, 0)).to_opencv(), "to_opencv needs the image size"),
        (lambda: glint.Camera.look_at((0, 0, 5), (0, 0, 0)).project([[0, 0, 0]]), "project needs the image size"),
    ],
)
def test_bad_cameras_are_value_errors(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert message in str(info.value)


def test_points_behind_the_camera_are_nan():
    camera = glint.Camera.look_at((0, 0, 5), (0, 0, 0), width=10, height=10)
    p = camera.project([[0, 0, 10]])
    assert np.isnan(p[0, 0]) and np.isnan(p[0, 1]) and p[0, 2] == pytest.approx(-5)


def test_with_size_and_repr():
    camera = glint.Camera.look_at((0, 0, 5), (0, 0, 0)).with_size(32, 16)
    assert (camera.width, camera.height) == (32, 16)
    assert "look_at" in repr(camera) and "width=32" in repr(camera)
    assert camera.eye == (0, 0, 5)


def test_fit_camera_and_orbit_cameras():
    scene = glint.Scene(width=48, height=36)
    scene.add_shape("sphere", radius=0.6, transform=glint.transform(translate=(-0.6, 0.6, 0)))
    scene.add_shape("cube", size=0.8, transform=glint.transform(translate=(0.7, 0.4, 0)))
    for width, height in [(48, 36), (20, 40)]:
        camera = glint.fit_camera(scene, width=width, height=height)
        covered = glint.render(scene, camera, width=width, height=height, aovs="alpha").alpha > 0
        # Everything is in view (nothing touches the border) and fills a good part of it.
        border = np.concatenate([covered[0], covered[-1], covered[:, 0], covered[:, -1]])
        assert not border.any()
        assert covered.mean() > 0.05
    cameras = glint.orbit_cameras((0, 0.4, 0), 4.0, 6, elevation=30, width=32, height=24)
    assert len(cameras) == 6
    assert np.allclose(cameras[0].eye, [0, 0.4 + 4 * np.sin(np.radians(30)), 4 * np.cos(np.radians(30))])
    assert np.allclose(cameras[1].eye[0], 4 * np.cos(np.radians(30)) * np.sin(np.radians(60)))
    assert all(np.isclose(np.linalg.norm(np.subtract(c.eye, (0, 0.4, 0))), 4) for c in cameras)
    mesh_camera = glint.fit_camera(glint.Mesh.teapot(2), direction=(1, 0, 0))
    assert mesh_camera.eye[0] > 1
    with pytest.raises(ValueError):
        glint.fit_camera(glint.Scene())
    with pytest.raises(ValueError):
        glint.orbit_cameras((0, 0, 0), 1.0, 0)

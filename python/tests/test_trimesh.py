"""trimesh meshes (optional dependency)."""

from __future__ import annotations

import numpy as np
import pytest

import glint

trimesh = pytest.importorskip("trimesh")


def camera():
    return glint.Camera.look_at((0, 0.5, 3), (0, 0, 0), fov_y=45)


def test_a_trimesh_mesh_renders_like_its_arrays():
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.8)
    a = glint.Scene(width=40, height=30)
    a.add_light(glint.DirectionalLight((-1, -1, -1)))
    index = a.add_mesh(mesh, material="jade")
    assert index == 0
    b = glint.Scene(width=40, height=30)
    b.add_light(glint.DirectionalLight((-1, -1, -1)))
    b.add_mesh(mesh.vertices, mesh.faces, material="jade")
    fa, fb = glint.render(a, camera()), glint.render(b, camera())
    assert np.array_equal(fa.rgba, fb.rgba)
    assert fa.stats["covered_pixels"] > 100


def test_normals_a_trimesh_mesh_holds_are_used():
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.8)
    flat_up = np.tile([0.0, 1.0, 0.0], (len(sphere.vertices), 1))
    mesh = trimesh.Trimesh(sphere.vertices, sphere.faces, vertex_normals=flat_up, process=False)
    scene = glint.Scene(width=24, height=24)
    scene.add_mesh(mesh)
    assert np.allclose(scene.mesh(0).normals, flat_up)
    plain = glint.Scene()
    plain.add_mesh(sphere)
    assert np.allclose(plain.mesh(0).normals, sphere.vertices / 0.8, atol=0.05)


def test_trimesh_vertex_colours_are_used():
    mesh = trimesh.creation.box(extents=(1, 1, 1))
    mesh.visual.vertex_colors = np.tile([255, 0, 0, 255], (len(mesh.vertices), 1)).astype(np.uint8)
    scene = glint.Scene(width=24, height=24)
    scene.add_light(glint.AmbientLight(1))
    scene.add_mesh(mesh, material=glint.Material(ambient=1, diffuse=0))
    color = glint.render(scene, camera()).color
    assert np.allclose(color[12, 12], [1, 0, 0])


def test_trimesh_scene_gives_a_clear_error():
    scene = trimesh.Scene([trimesh.creation.box()])
    with pytest.raises(ValueError, match="trimesh.Scene holds several meshes"):
        glint.Scene().add_mesh(scene)


def test_quickstart_five_lines(tmp_path):
    mesh = trimesh.creation.torus(major_radius=1, minor_radius=0.3)
    scene = glint.Scene(width=64, height=48)
    scene.add_mesh(mesh, material="brass"); scene.add_light(glint.DirectionalLight((-1, -1, -1)))  # noqa: E702
    glint.render(scene, glint.fit_camera(scene)).save(tmp_path / "torus.png")
    assert (tmp_path / "torus.png").stat().st_size > 100

"""The same pixels as the glint command line for the same scene."""

from __future__ import annotations

import subprocess

import numpy as np

import glint

SCENE = """
[image]
width = 64
height = 48
background = [0.05, 0.05, 0.1]
samples = 2
output = "srgb"

[shading]
interpolation = "phong"
model = "blinn-phong"

[camera]
eye = [0.5, 1.8, 4.5]
target = [0.0, 0.5, 0.0]
fov_y = 40.0

[[lights]]
type = "ambient"
color = [0.15, 0.15, 0.15]

[[lights]]
type = "directional"
direction = [-1.0, -1.0, -0.5]
color = [0.7, 0.7, 0.8]

[[lights]]
type = "point"
position = [2.0, 3.0, 1.0]
color = [0.6, 0.5, 0.4]
attenuation = [1.0, 0.05, 0.02]

[[lights]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.1]
cutoff = 25.0
exponent = 6.0

[materials.shiny]
preset = "red plastic"
shininess = 80.0

[[objects]]
shape = "sphere"
radius = 0.6
material = "shiny"
translate = [-0.7, 0.6, 0.0]

[[objects]]
shape = "teapot"
subdivisions = 6
material = "brass"
translate = [0.8, 0.0, -0.3]
rotate = [0.0, -30.0, 0.0]
scale = 0.35

[[objects]]
shape = "plane"
size = 6.0
material = { preset = "white plastic", specular = [0.1, 0.1, 0.1] }
"""


def built_in_python() -> glint.Scene:
    """SCENE, built with the Python API."""
    scene = glint.Scene(width=64, height=48, background=(0.05, 0.05, 0.1), samples=2, output="srgb")
    scene.camera = glint.Camera.look_at((0.5, 1.8, 4.5), (0, 0.5, 0), fov_y=40)
    scene.add_light(glint.AmbientLight(0.15))
    scene.add_light(glint.DirectionalLight((-1, -1, -0.5), (0.7, 0.7, 0.8)))
    scene.add_light(glint.PointLight((2, 3, 1), (0.6, 0.5, 0.4), attenuation=(1, 0.05, 0.02)))
    scene.add_light(glint.SpotLight((0, 4, 0), (0, -1, 0.1), cutoff=25, exponent=6))
    scene.add_shape("sphere", radius=0.6, material=glint.Material.preset("red plastic", shininess=80),
                    transform=glint.transform(translate=(-0.7, 0.6, 0)))
    scene.add_shape("teapot", subdivisions=6, material="brass",
                    transform=glint.transform(translate=(0.8, 0, -0.3), rotate=(0, -30, 0), scale=0.35))
    scene.add_shape("plane", size=6, material=glint.Material.preset("white plastic", specular=0.1))
    return scene


def cli_render(cli, scene_path, out, *args):
    subprocess.run([str(cli), "render", str(scene_path), "-o", str(out), *args], check=True, capture_output=True)


def test_same_pixels_as_the_cli(cli, tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    cli_render(cli, path, tmp_path / "cli.npy", "--aov", "depth,normal,object_id,diffuse")
    expected = np.load(tmp_path / "cli.npy")
    loaded = glint.render(glint.Scene.load(path), aovs=("depth", "normal", "object_id", "diffuse"))
    built = glint.render(built_in_python(), aovs=("depth", "normal", "object_id", "diffuse"))
    for frame in (loaded, built):
        assert np.array_equal(frame.rgba, expected)
        assert np.array_equal(frame.depth, np.load(tmp_path / "depth.aov.npy")[..., 0])
        assert np.array_equal(frame.normal, np.load(tmp_path / "normal.aov.npy"))
        assert np.array_equal(frame.object_id, np.load(tmp_path / "object_id.aov.npy")[..., 0])
        assert np.array_equal(frame.diffuse, np.load(tmp_path / "diffuse.aov.npy"))
    # The PNG too: the same 8-bit pixels.
    cli_render(cli, path, tmp_path / "cli.png")
    built_in = built_in_python()
    glint.render(built_in).save(tmp_path / "py.png")
    assert (tmp_path / "cli.png").read_bytes() == (tmp_path / "py.png").read_bytes()


def test_same_pixels_as_the_cli_with_overrides(cli, tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    for flags, kwargs in [
        (["--interpolation", "gouraud", "--samples", "1"], {"interpolation": "gouraud", "samples": 1}),
        (["--interpolation", "flat", "--model", "phong"], {"interpolation": "flat", "model": "phong"}),
        (["--width", "40", "--height", "30", "--output", "none"], {"width": 40, "height": 30, "output": "none"}),
    ]:
        out = tmp_path / "o.npy"
        cli_render(cli, path, out, *flags)
        assert np.array_equal(glint.render(glint.Scene.load(path), **kwargs).rgba, np.load(out)), flags


def test_demo_scene_same_as_the_cli(cli, tmp_path):
    out = tmp_path / "demo.npy"
    subprocess.run([str(cli), "render", "-o", str(out), "--width", "160", "--height", "120"], check=True,
                   capture_output=True)
    assert np.array_equal(glint.render(glint.Scene.demo(), width=160, height=120).rgba, np.load(out))

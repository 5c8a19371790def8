"""Render a trimesh mesh in five lines (falls back to glint's teapot without trimesh).

    python examples/python/quickstart.py [MESH_FILE] [-o OUT.png]
"""

import argparse

import glint

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("mesh", nargs="?", help="a mesh file trimesh can read (default: a built-in shape)")
parser.add_argument("-o", "--out", default="quickstart.png")
args = parser.parse_args()

try:
    import trimesh

    mesh = trimesh.load(args.mesh, force="mesh") if args.mesh else trimesh.creation.torus(1.0, 0.35)
except ImportError:
    if args.mesh:
        raise SystemExit("reading a mesh file needs trimesh: pip install trimesh") from None
    mesh = glint.Mesh.teapot()

# The five lines:
scene = glint.Scene(width=640, height=480, samples=2, output="srgb")
scene.add_mesh(mesh, material="brass")
scene.add_light(glint.DirectionalLight(direction=(-1, -1, -1)))
frame = glint.render(scene, glint.fit_camera(scene))
frame.save(args.out)

print(f"wrote {args.out} ({frame.width}x{frame.height}, {scene.triangle_count} triangles)")

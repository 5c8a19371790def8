"""A small multi-view dataset: colour, depth, normals and object ids from a turntable.

Renders N views of a scene around its centre with `glint.render_views` (the
scene is prepared once) and writes, per view, `view_NNN.png` (colour),
`view_NNN_depth.npy`, `view_NNN_normal.npy`, `view_NNN_id.npy`, plus
`cameras.npz` with each view's OpenCV K, R, t and OpenGL matrices.

    python examples/python/dataset.py [SCENE.toml] [--views 24] [--out dataset/]
"""

import argparse
import pathlib

import numpy as np

import glint

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("scene", nargs="?", help="a scene file (default: the built-in demo)")
parser.add_argument("--views", type=int, default=24)
parser.add_argument("--width", type=int, default=320)
parser.add_argument("--height", type=int, default=240)
parser.add_argument("--out", default="dataset")
args = parser.parse_args()

scene = glint.Scene.load(args.scene) if args.scene else glint.Scene.demo()
(lo, hi) = scene.bounds()
centre = (np.asarray(lo) + np.asarray(hi)) / 2
radius = 1.2 * np.linalg.norm(np.subtract(hi, lo))
cameras = glint.orbit_cameras(centre, radius, args.views, elevation=25, width=args.width, height=args.height)

out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
frames = glint.render_views(scene, cameras, aovs=("depth", "normal", "object_id"))
Ks, Rs, ts, views, projections = [], [], [], [], []
for i, (camera, frame) in enumerate(zip(cameras, frames)):
    frame.save(out / f"view_{i:03d}.png")
    np.save(out / f"view_{i:03d}_depth.npy", frame.depth)
    np.save(out / f"view_{i:03d}_normal.npy", frame.normal)
    np.save(out / f"view_{i:03d}_id.npy", frame.object_id)
    K, R, t = camera.to_opencv()
    view, projection = camera.to_opengl()
    Ks.append(K), Rs.append(R), ts.append(t), views.append(view), projections.append(projection)
np.savez(out / "cameras.npz", K=np.stack(Ks), R=np.stack(Rs), t=np.stack(ts),
         view=np.stack(views), projection=np.stack(projections))
print(f"wrote {len(frames)} views of {scene.triangle_count} triangles to {out}/")

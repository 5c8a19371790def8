"""Render from a calibrated (OpenCV) camera and check a point lands where OpenCV says.

A camera given as intrinsics K and extrinsics R, t (x right, y down, z
forward; pixel centres at integer coordinates), a sphere at a known world
point, and the pixel it lands on compared with K (R X + t).

    python examples/python/opencv_camera.py [-o OUT.png]
"""

import argparse

import numpy as np

import glint

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("-o", "--out", default="opencv_camera.png")
args = parser.parse_args()

width, height = 640, 480
K = np.array([[600.0, 0.0, 300.0],    # fx, skew, cx (principal point off-centre on purpose)
              [0.0, 600.0, 260.0],    # fy, cy
              [0.0, 0.0, 1.0]])
rvec = np.array([0.15, -0.3, 0.0])   # a Rodrigues vector, as cv2.solvePnP returns
t = np.array([0.2, -0.1, 5.0])
camera = glint.Camera.from_opencv(K, rvec, t, width, height, near=0.1, far=50)

point = np.array([0.3, 0.2, -0.4])
scene = glint.Scene(width=width, height=height, samples=2)
scene.add_shape("plane", size=6, material="white plastic", transform=glint.transform(translate=(0, -1, 0)))
scene.add_shape("teapot", material="gold", transform=glint.transform(translate=(-0.8, -1, 0), scale=0.4))
scene.add_shape("icosphere", radius=0.05, material=glint.Material(emission=(1, 0.2, 0.2), diffuse=0),
                transform=glint.transform(translate=point))
scene.add_light(glint.AmbientLight(0.15))
scene.add_light(glint.DirectionalLight((-0.5, -1, -0.8)))
frame = glint.render(scene, camera, aovs=("object_id",))
frame.save(args.out)

# Where OpenCV projects the point, and where glint drew the sphere.
K2, R, t2 = camera.to_opencv()
x_cam = R @ point + t2
u, v = (K2 @ x_cam)[:2] / x_cam[2]
ys, xs = np.nonzero(frame.object_id == 2)
print(f"OpenCV projects the point to (u, v) = ({u:.2f}, {v:.2f})")
print(f"glint drew the sphere around pixel ({xs.mean():.2f}, {ys.mean():.2f}) (pixel indices)")
print(f"wrote {args.out}")

"""Render many views from several Python threads at once (the GIL is released while rendering).

    python examples/python/threads.py [--threads 4] [--views 32]
"""

import argparse
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import glint

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--threads", type=int, default=4)
parser.add_argument("--views", type=int, default=32)
args = parser.parse_args()

scene = glint.Scene.demo()
scene.width, scene.height, scene.samples = 320, 240, 1
scene.prepare()  # validate and move to world space once, up front
cameras = glint.orbit_cameras((0, 0.8, 0), 7.0, args.views, elevation=20)

start = time.perf_counter()
serial = [glint.render(scene, c).rgba for c in cameras]
one = time.perf_counter() - start

start = time.perf_counter()
with ThreadPoolExecutor(args.threads) as pool:
    threaded = list(pool.map(lambda c: glint.render(scene, c).rgba, cameras))
many = time.perf_counter() - start

assert all(np.array_equal(a, b) for a, b in zip(serial, threaded)), "threads changed the pixels"
print(f"{args.views} views: {one:.2f} s from one thread, {many:.2f} s from {args.threads} threads; "
      f"identical pixels ({glint.thread_count()} worker threads per render)")

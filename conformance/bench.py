"""Milliseconds per frame of the Mesa reference (llvmpipe) on a big sphere.

    python conformance/bench.py [--width 1920] [--height 1080] [--triangles 100000] [--frames 5]

Times the lit pass only (draw calls + glFinish; buffers uploaded and shaders
compiled beforehand), Gouraud (fixed function) and Phong (the GLSL reference
shader), with one directional light and with a directional + point + spot set,
plus the float32 readback of the picture. The sphere fills about 60 % of the
picture's height.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from mesa import context, time_frames  # noqa: E402
from meshes import uv_sphere  # noqa: E402
from scene import parse_scene  # noqa: E402

ONE_LIGHT = [
    {"type": "ambient", "color": [0.1, 0.1, 0.1]},
    {"type": "directional", "direction": [-0.6, -0.7, -0.8]},
]
THREE_LIGHTS = ONE_LIGHT + [
    {"type": "point", "position": [2.0, 1.5, 2.0], "attenuation": [1.0, 0.1, 0.05], "color": [0.9, 0.7, 0.4]},
    {
        "type": "spot",
        "position": [-0.3, 3.0, 1.5],
        "direction": [0.1, -1.0, -0.5],
        "cutoff": 18.0,
        "exponent": 6.0,
        "color": [0.3, 0.6, 1.0],
    },
]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--width", type=int, default=1920)
    parser.add_argument("--height", type=int, default=1080)
    parser.add_argument("--triangles", type=int, default=100_000)
    parser.add_argument("--frames", type=int, default=5)
    args = parser.parse_args(argv)
    # 2 * segments * (rings - 1) triangles, segments about 2 * (rings - 1):
    # the band count nearest that shape that divides the count exactly.
    half = max(args.triangles // 2, 3)
    bands = min(
        (k for k in range(1, half + 1) if half % k == 0 and half // k >= 3), key=lambda k: abs(half / k - 2 * k)
    )
    rings, segments = bands + 1, half // bands
    sphere = uv_sphere(1.0, segments, rings)
    ctx = context()
    threads = os.environ.get("LP_NUM_THREADS", "default")
    print(f"Mesa {ctx.version} via {ctx.backend}, {ctx.renderer}, LP_NUM_THREADS={threads}, {os.cpu_count()} CPUs")
    print(
        f"{args.width}x{args.height}, UV sphere {segments}x{rings}: {sphere.triangle_count} triangles, "
        f"best / median of {args.frames} frames"
    )
    for lights_name, lights in (("1 light", ONE_LIGHT), ("3 lights", THREE_LIGHTS)):
        for interpolation in ("gouraud", "phong"):
            doc = {
                "image": {"width": args.width, "height": args.height},
                "shading": {"interpolation": interpolation, "local_viewer": True},
                "camera": {"eye": [0.0, 0.0, 6.0], "fov_y": 30.0, "near": 1.0, "far": 20.0},
                "lights": lights,
                "objects": [{"mesh": "sphere", "material": "brass"}],
            }
            t = time_frames(parse_scene(doc, {"sphere": sphere}), args.frames)
            print(
                f"  {interpolation:<8} {lights_name:<9} {t['best_ms']:8.1f} ms best  {t['median_ms']:8.1f} ms median"
                f"   (readback {t['readback_ms']:.1f} ms)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

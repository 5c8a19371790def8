"""What shadows cost: the same frame with and without them, side by side.

    python bench/shadows.py [--glint PATH] [--rounds N] [--min-time S] [--quick] [--area]

The scene of issue 17's budget: bench/run.py's 100k-triangle UV sphere (radius
1, brass) over a ground plane at y = -1 (10 x 10, two triangles), at
1920x1080, under bench/run.py's one light and eight lights. Each cell is timed
with `shadows` off and on (`[shading] shadows = true`: every light casts
them), at one thread and at two, alternating off and on `--rounds` times; a
time is the median of all frames (`glint bench`: per-frame work only, the
scene prepared once, so the shadow hierarchy's construction is not in it; it
is reported apart, from `glint bench`'s `prepare_ms`). Prints one line per
cell and the ratio on / off.

--area times issue 17's area-light cells instead: the same scene under one
point light without shadows (the reference), one rect light of the same
placement without shadows, and with soft shadows at 16 and at 64
`shadow_samples`; each time over the point light's.
"""

from __future__ import annotations

import argparse
import copy
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from run import CAMERA, EIGHT_LIGHTS, ONE_LIGHT, ROOT, bench_glint, sphere_mesh  # noqa: E402

GROUND = {
    "shape": "plane",
    "size": 10.0,
    "material": "white plastic",
    "translate": [0.0, -1.0, 0.0],
}


def scene(mesh: Path, lights: list, shadows: bool, width: int, height: int) -> dict:
    camera = copy.deepcopy(CAMERA)
    # Raised a little so that the ground and the shadow on it are in view.
    camera["eye"] = [0.0, 1.2, 3.6]
    return {
        "image": {"width": width, "height": height},
        "shading": {"interpolation": "phong", "local_viewer": True, "shadows": shadows},
        "camera": camera,
        "lights": lights,
        "objects": [{"mesh": str(mesh), "material": "brass"}, GROUND],
    }


#: The point light of the area cells, over the sphere and to its left.
POINT = {"type": "point", "position": [-1.5, 3.0, 1.5], "color": [1.0, 1.0, 1.0]}


def rect(shadows: bool, samples: int) -> dict:
    """A 1.5 x 1 rect light where POINT is, facing down (u x v = -y)."""
    return {
        "type": "rect",
        "position": POINT["position"],
        "u": [1.5, 0.0, 0.0],
        "v": [0.0, 0.0, 1.0],
        "color": [6.0, 6.0, 6.0],
        "shadows": shadows,
        "shadow_samples": samples,
    }


def area_cells(args, mesh: Path, width: int, height: int, rounds: int) -> None:
    cells = [
        ("point light, no shadows", [POINT]),
        ("rect light, no shadows, 16 samples", [rect(False, 16)]),
        ("rect light, no shadows, 64 samples", [rect(False, 64)]),
        ("rect light, soft shadows, 16 samples", [rect(True, 16)]),
        ("rect light, soft shadows, 64 samples", [rect(True, 64)]),
    ]
    print(f"{width}x{height}, 100k-triangle sphere over the ground plane")
    print("| light | threads | ms | / point light |")
    print("| --- | --- | --- | --- |")
    for threads in (1, 2):
        times: dict[str, list[float]] = {name: [] for name, _ in cells}
        for _ in range(rounds):
            for name, lights in cells:
                doc = scene(mesh, lights, False, width, height)
                times[name] += bench_glint(args.glint, doc, args.frames, threads, args.min_time)["frames_ms"]
        base = statistics.median(times[cells[0][0]])
        for name, _ in cells:
            t = statistics.median(times[name])
            print(f"| {name} | {threads} | {t:.1f} | {t / base:.2f} |", flush=True)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--glint", type=Path, default=ROOT / "target" / "release" / "glint")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--min-time", type=float, default=1.0)
    parser.add_argument("--quick", action="store_true", help="640x360, one round")
    parser.add_argument("--area", action="store_true", help="the area-light cells")
    args = parser.parse_args(argv)
    if not args.glint.exists():
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "glint-cli"], cwd=ROOT, check=True)
    width, height = (640, 360) if args.quick else (1920, 1080)
    rounds = 1 if args.quick else args.rounds
    mesh = sphere_mesh(args.glint, "100k")
    if args.area:
        area_cells(args, mesh, width, height, rounds)
        return 0
    print(f"| lights | threads | off (ms) | on (ms) | on / off | prepare off / on (ms) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, lights in (("1", ONE_LIGHT), ("8", EIGHT_LIGHTS)):
        for threads in (1, 2):
            times: dict[bool, list[float]] = {False: [], True: []}
            prepare: dict[bool, list[float]] = {False: [], True: []}
            for _ in range(rounds):
                for shadows in (False, True):
                    doc = scene(mesh, lights, shadows, width, height)
                    result = bench_glint(args.glint, doc, args.frames, threads, args.min_time)
                    times[shadows] += result["frames_ms"]
                    if "prepare_ms" in result:
                        prepare[shadows].append(result["prepare_ms"])
            off, on = (statistics.median(times[s]) for s in (False, True))
            prep = " / ".join(f"{statistics.median(prepare[s]):.1f}" if prepare[s] else "-" for s in (False, True))
            print(f"| {name} | {threads} | {off:.1f} | {on:.1f} | {on / off:.2f} | {prep} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

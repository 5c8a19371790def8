"""glint against Mesa's llvmpipe, same scenes, same machine, same run.

    python bench/run.py                    # the matrix, printed as a table
    python bench/run.py --report           # also rewrite docs/performance.md and its plot
    python bench/run.py --quick            # a smaller matrix (CI smoke, a minute)
    python bench/run.py --glint A --glint B  # compare glint binaries side by side (no Mesa)

The scene: a UV sphere (glint's own
mesh, exported with `glint mesh` and read by both renderers) covering about
22 % of a 1920x1080 frame, brass, under 1 or 8 lights (directional, point and
spot), Gouraud (Mesa: fixed function) or Phong (Mesa: the conformance suite's
GLSL per-pixel shader). Both time the per-frame work only: glint's `bench`
command (transform, clip, raster, shade, resolve into its float framebuffer),
Mesa's draw + glFinish into a float framebuffer (no readback). Each cell runs
`--rounds` rounds, glint then Mesa, each of at least `--frames` frames and
`--min-time` seconds after a warm-up frame; a renderer's time is the median
of all its frames. Alternating the two spreads a burst of load from outside
the process over both rather than onto whichever ran during it, and the
minimum time gives millisecond frames as long a sample of the machine as
slow ones. One untimed run of each renderer comes first. llvmpipe uses all
cores (its default).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "conformance"))

MESH_DIR = ROOT / "bench" / "meshes"
OUT_DIR = ROOT / "bench" / "out"

# Sphere radius 1 seen from z = 3.57 with a 45 degree vertical field of view
# covers 22 % of a 16:9 frame.
CAMERA = {
    "eye": [0.0, 0.0, 3.57],
    "target": [0.0, 0.0, 0.0],
    "fov_y": 45.0,
    "near": 0.5,
    "far": 20.0,
}

ONE_LIGHT = [
    {"type": "ambient", "color": [0.1, 0.1, 0.1]},
    {"type": "directional", "direction": [-1.0, -1.0, -1.0]},
]
EIGHT_LIGHTS = [
    {"type": "ambient", "color": [0.1, 0.1, 0.1]},
    {"type": "directional", "direction": [-1.0, -1.0, -1.0], "color": [0.6, 0.6, 0.6]},
    {"type": "directional", "direction": [1.0, -0.5, -1.0], "color": [0.3, 0.3, 0.5]},
    {"type": "directional", "direction": [0.0, 1.0, -1.0], "color": [0.2, 0.2, 0.2]},
    {"type": "point", "position": [2.0, 2.0, 3.0], "attenuation": [1.0, 0.1, 0.01]},
    {"type": "point", "position": [-2.0, 1.0, 3.0], "color": [0.5, 0.2, 0.2]},
    {
        "type": "point",
        "position": [0.0, -3.0, 2.0],
        "color": [0.2, 0.5, 0.2],
        "attenuation": [1.0, 0.0, 0.05],
    },
    {
        "type": "spot",
        "position": [0.0, 3.0, 3.0],
        "direction": [0.0, -1.0, -1.0],
        "cutoff": 30.0,
        "exponent": 4.0,
    },
    {
        "type": "spot",
        "position": [3.0, 0.0, 3.0],
        "direction": [-1.0, 0.0, -1.0],
        "cutoff": 20.0,
        "exponent": 2.0,
    },
]

# UV spheres with 2 * segments * (rings - 1) triangles.
SPHERES = {"10k": (100, 51), "100k": (317, 159), "1M": (1000, 501)}


def sphere_mesh(glint: Path, size: str) -> Path:
    segments, rings = SPHERES[size]
    path = MESH_DIR / f"sphere_{segments}x{rings}.obj"
    if not path.exists():
        MESH_DIR.mkdir(parents=True, exist_ok=True)
        subprocess.run(
            [
                str(glint),
                "mesh",
                "sphere",
                "--segments",
                str(segments),
                "--rings",
                str(rings),
                "-o",
                str(path),
            ],
            check=True,
        )
    return path


# The model cells' materials: Blinn-Phong is the `brass` preset; Cook-Torrance
# (issue 14's cells: GGX, Smith, Schlick, measured against glint's own
# Blinn-Phong of the same scene) is brass-coloured metal of about the same
# highlight.
MATERIALS = {
    "blinn-phong": "brass",
    "cook-torrance": {
        "model": "cook-torrance",
        "diffuse": [0.1, 0.07, 0.03],
        "specular": [0.78, 0.57, 0.11],
        "distribution": "ggx",
        "geometry": "smith",
        "alpha": 0.25,
    },
}


def scene_doc(
    mesh: Path,
    lights: list,
    interpolation: str,
    width: int,
    height: int,
    model: str = "blinn-phong",
) -> dict:
    material = MATERIALS[model]
    doc = {
        "image": {"width": width, "height": height},
        "shading": {"interpolation": interpolation, "local_viewer": True},
        "camera": CAMERA,
        "lights": lights,
        "objects": [
            {
                "mesh": str(mesh),
                "material": "metal" if isinstance(material, dict) else material,
            }
        ],
    }
    if isinstance(material, dict):
        doc["materials"] = {"metal": material}
    return doc


def bench_glint(
    glint: Path, doc: dict, frames: int, threads: int | None, min_time: float = 0.0
) -> dict:
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    path = OUT_DIR / "scene.json"
    path.write_text(json.dumps(doc))
    cmd = [
        str(glint),
        "bench",
        str(path),
        "--frames",
        str(frames),
        "--min-time",
        str(min_time),
    ]
    if threads:
        cmd += ["--threads", str(threads)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    # glint reports its own peak resident set (VmHWM), loading included.
    result = json.loads(out.strip().splitlines()[-1])
    return result


class Mesa:
    """The conformance suite's headless llvmpipe renderer, opened once."""

    def __init__(self) -> None:
        from mesa import context

        self.ctx = context()
        self.meshes: dict[str, object] = {}

    def describe(self) -> str:
        threads = os.environ.get("LP_NUM_THREADS", "default (all cores)")
        return f"{self.ctx.renderer}, {self.ctx.version}, LP_NUM_THREADS={threads}"

    def bench(self, doc: dict, frames: int, min_time: float = 0.0) -> list[float]:
        """Milliseconds of each of at least `frames` frames and `min_time`
        seconds, after a warm-up."""
        from mesa import time_frames
        from meshes import read_obj
        from scene import parse_scene

        mesh_path = doc["objects"][0]["mesh"]
        if mesh_path not in self.meshes:
            # One big mesh in memory at a time.
            self.meshes = {mesh_path: read_obj(mesh_path)}
        return time_frames(parse_scene(doc, self.meshes), frames, min_time)["times_ms"]


def matrix(quick: bool) -> list[tuple[str, int, str, int, int, str]]:
    """(sphere, lights, interpolation, width, height, model) cells: Mesa
    renders the Blinn-Phong ones; the Cook-Torrance ones (glint only) follow
    the Blinn-Phong cell of the same scene they are measured against."""
    cells = []
    sizes = ["10k", "100k"] if quick else ["10k", "100k", "1M"]
    for size in sizes:
        for lights in (1, 8):
            for interpolation in ("gouraud", "phong"):
                cells.append((size, lights, interpolation, 1920, 1080, "blinn-phong"))
        if size != "10k":
            cells.append((size, 8, "phong", 1920, 1080, "cook-torrance"))
    cells.append(("100k", 8, "phong", 640, 480, "blinn-phong"))
    return cells


def measure_cell(
    glint: Path, mesa: Mesa | None, doc: dict, frames: int, rounds: int, min_time: float
) -> dict:
    """`rounds` alternating runs of glint and Mesa on one scene: medians of
    all their frames, glint's stage medians (the median over its runs) and
    its peak memory."""
    glint_frames: list[float] = []
    mesa_frames: list[float] = []
    stage_runs: list[dict] = []
    rss = None
    threads = None
    for _ in range(rounds):
        g = bench_glint(glint, doc, frames, None, min_time)
        glint_frames += g["frames_ms"]
        stage_runs.append(g["stages_ms_median"])
        threads = g["threads"]
        if g["peak_rss_mb"] is not None:
            rss = max(rss or 0.0, g["peak_rss_mb"])
        if mesa:
            mesa_frames += mesa.bench(doc, frames, min_time)
    stages = {k: statistics.median(run[k] for run in stage_runs) for k in stage_runs[0]}
    return {
        "glint_ms": statistics.median(glint_frames),
        "glint_threads": threads,
        "mesa_ms": statistics.median(mesa_frames) if mesa_frames else None,
        "peak_rss_mb": rss,
        "stages": stages,
    }


def run_matrix(
    glint: Path,
    mesa: Mesa | None,
    frames: int,
    rounds: int,
    min_time: float,
    quick: bool,
) -> list[dict]:
    rows = []
    for k, (size, nlights, interpolation, width, height, model) in enumerate(
        matrix(quick)
    ):
        doc = scene_doc(
            sphere_mesh(glint, size),
            ONE_LIGHT if nlights == 1 else EIGHT_LIGHTS,
            interpolation,
            width,
            height,
            model,
        )
        # Mesa has no Cook-Torrance: those cells are glint's alone.
        cell_mesa = mesa if model == "blinn-phong" else None
        if k == 0:
            # Untimed: the first runs of a session pay for what later ones
            # find ready (page cache, Mesa's threads, clock speed).
            measure_cell(glint, cell_mesa, doc, frames, 1, min_time)
        cell = measure_cell(glint, cell_mesa, doc, frames, rounds, min_time)
        g, m = cell["glint_ms"], cell["mesa_ms"]
        # Against glint's own Blinn-Phong of the same scene (the row before).
        same = [
            r["glint_ms"]
            for r in rows
            if (r["triangles"], r["lights"], r["interpolation"], r["size"], r["model"])
            == (size, nlights, interpolation, f"{width}x{height}", "blinn-phong")
        ]
        row = {
            "triangles": size,
            "lights": nlights,
            "interpolation": interpolation,
            "size": f"{width}x{height}",
            "model": model,
            **cell,
            "ratio": g / m if m else None,
            "vs_blinn_phong": g / same[0] if model != "blinn-phong" and same else None,
        }
        rows.append(row)
        ratio = f"{row['ratio']:.3f}" if row["ratio"] else "-"
        mesa_ms = f"{m:8.1f}" if m else "       -"
        own = (
            f"   glint/own blinn-phong {row['vs_blinn_phong']:.2f}"
            if row["vs_blinn_phong"]
            else ""
        )
        print(
            f"{size:>5} {nlights} lights {interpolation:<8} {model:<13} {width}x{height}: "
            f"glint {g:7.1f} ms   mesa {mesa_ms} ms   glint/mesa {ratio}{own}",
            flush=True,
        )
    return rows


def sweep(
    glint: Path, frames: int, rounds: int, min_time: float
) -> dict[str, list[tuple[float, float]]]:
    """glint's time against triangles, pixels, lights and threads."""
    out: dict[str, list[tuple[float, float]]] = {
        "triangles": [],
        "pixels": [],
        "lights": [],
        "threads": [],
    }
    for size, (segments, rings) in SPHERES.items():
        doc = scene_doc(sphere_mesh(glint, size), EIGHT_LIGHTS, "phong", 1920, 1080)
        ms = bench_glint(glint, doc, frames, None, min_time)["ms_median"]
        out["triangles"].append((2 * segments * (rings - 1), ms))
    mesh = sphere_mesh(glint, "100k")
    for width, height in (
        (640, 360),
        (1280, 720),
        (1920, 1080),
        (2560, 1440),
        (3840, 2160),
    ):
        doc = scene_doc(mesh, EIGHT_LIGHTS, "phong", width, height)
        out["pixels"].append(
            (
                width * height / 1e6,
                bench_glint(glint, doc, frames, None, min_time)["ms_median"],
            )
        )
    for n in (1, 2, 4, 8, 16):
        lights = [ONE_LIGHT[0]] + [
            {
                "type": "point",
                "position": [2.0 * ((i % 3) - 1), 2.0, 3.0],
                "color": [0.3, 0.3, 0.3],
            }
            for i in range(n)
        ]
        doc = scene_doc(mesh, lights, "phong", 1920, 1080)
        out["lights"].append(
            (n, bench_glint(glint, doc, frames, None, min_time)["ms_median"])
        )
    # The thread counts alternate, as glint and Mesa do in the matrix.
    doc = scene_doc(sphere_mesh(glint, "1M"), EIGHT_LIGHTS, "phong", 1920, 1080)
    counts = range(1, (os.cpu_count() or 2) + 1)
    by_count: dict[int, list[float]] = {n: [] for n in counts}
    for _ in range(rounds):
        for threads in counts:
            by_count[threads] += bench_glint(glint, doc, frames, threads, min_time)[
                "frames_ms"
            ]
    out["threads"] = [(n, statistics.median(times)) for n, times in by_count.items()]
    return out


def plot(curves: dict[str, list[tuple[float, float]]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {
        "triangles": ("triangles (8 lights, Phong, 1080p)", True),
        "pixels": ("megapixels (100k triangles, 8 lights, Phong)", False),
        "lights": ("point lights (100k triangles, Phong, 1080p)", False),
        "threads": ("threads (1M triangles, 8 lights, Phong, 1080p)", False),
    }
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.6))
    for ax, (key, (label, logx)) in zip(axes, labels.items()):
        xs, ys = zip(*curves[key])
        ax.plot(xs, ys, "o-", color="#b5651d")
        ax.set_xlabel(label, fontsize=9)
        ax.set_ylabel("ms per frame")
        ax.set_ylim(bottom=0)
        if logx:
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
    fig.suptitle("glint scaling", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def table(rows: list[dict]) -> str:
    lines = [
        "| triangles | lights | interpolation | model | size | glint ms | Mesa ms | glint / Mesa | glint / own Blinn-Phong | glint stages: vertex / setup / binning / tiles ms | glint peak RSS |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        mesa = f"{r['mesa_ms']:.1f}" if r["mesa_ms"] else "-"
        ratio = f"{r['ratio']:.3f}" if r["ratio"] else "-"
        rss = f"{r['peak_rss_mb']:.0f} MB" if r["peak_rss_mb"] else "-"
        st = r.get("stages")
        stages = (
            " / ".join(f"{st[k]:.1f}" for k in ("vertex", "setup", "binning", "tiles"))
            if st
            else "-"
        )
        own = f"{r['vs_blinn_phong']:.2f}" if r.get("vs_blinn_phong") else "-"
        lines.append(
            f"| {r['triangles']} | {r['lights']} | {r['interpolation']} | {r.get('model', 'blinn-phong')} | {r['size']} "
            f"| {r['glint_ms']:.1f} | {mesa} | {ratio} | {own} | {stages} | {rss} |"
        )
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--glint",
        action="append",
        type=Path,
        help="glint binary (repeat to compare binaries)",
    )
    parser.add_argument(
        "--frames", type=int, default=30, help="timed frames per run (after a warm-up)"
    )
    parser.add_argument(
        "--rounds", type=int, default=3, help="alternating glint and Mesa runs per cell"
    )
    parser.add_argument(
        "--min-time",
        type=float,
        default=0.5,
        help="seconds of timed frames per run, at least",
    )
    parser.add_argument(
        "--quick", action="store_true", help="10k and 100k only, no sweep"
    )
    parser.add_argument(
        "--report",
        action="store_true",
        help="rewrite the table and plot in docs/performance.md",
    )
    parser.add_argument("--no-mesa", action="store_true")
    args = parser.parse_args(argv)
    binaries = args.glint or [ROOT / "target" / "release" / "glint"]
    if not args.glint and not binaries[0].exists():
        subprocess.run(
            ["cargo", "build", "--release", "-q", "-p", "glint-cli"],
            cwd=ROOT,
            check=True,
        )

    if len(binaries) > 1:
        # Side by side: the same cells, each binary in turn, in one run.
        for cell in matrix(args.quick):
            size, nlights, interpolation, width, height, model = cell
            lights = ONE_LIGHT if nlights == 1 else EIGHT_LIGHTS
            doc = scene_doc(
                sphere_mesh(binaries[0], size),
                lights,
                interpolation,
                width,
                height,
                model,
            )
            per_binary: list[list[float]] = [[] for _ in binaries]
            for _ in range(args.rounds):
                for b, times in zip(binaries, per_binary):
                    times += bench_glint(b, doc, args.frames, None, args.min_time)[
                        "frames_ms"
                    ]
            times = [statistics.median(t) for t in per_binary]
            cols = "   ".join(
                f"{b.name if b.name != 'glint' else str(b)}: {t:7.1f} ms"
                for b, t in zip(binaries, times)
            )
            print(
                f"{size:>5} {nlights} lights {interpolation:<8} {model:<13} {width}x{height}: {cols}",
                flush=True,
            )
        return 0

    glint = binaries[0]
    mesa = None if args.no_mesa else Mesa()
    print(f"machine: {machine()}")
    if mesa:
        print(f"mesa: {mesa.describe()}")
    started = time.time()
    rows = run_matrix(glint, mesa, args.frames, args.rounds, args.min_time, args.quick)
    print(table(rows))
    if args.report:
        curves = sweep(glint, args.frames, args.rounds, args.min_time)
        plot(curves, ROOT / "docs" / "images" / "performance-scaling.png")
        write_report(rows, curves, mesa.describe() if mesa else "not run")
    print(f"({time.time() - started:.0f} s)")
    return 0


def write_report(rows: list[dict], curves: dict, mesa: str) -> None:
    path = ROOT / "docs" / "performance.md"
    text = path.read_text() if path.exists() else ""
    begin, end = "<!-- bench:begin -->", "<!-- bench:end -->"
    sweep_lines = ["| sweep | points (x: ms) |", "| --- | --- |"]
    for key, points in curves.items():
        sweep_lines.append(
            f"| {key} | " + ", ".join(f"{x:g}: {y:.1f}" for x, y in points) + " |"
        )
    generated = "\n".join(
        [
            begin,
            f"Measured {time.strftime('%Y-%m-%d')} on {machine()}; Mesa: {mesa}.",
            "",
            table(rows),
            "",
            "![glint scaling](images/performance-scaling.png)",
            "",
            "\n".join(sweep_lines),
            end,
        ]
    )
    if begin in text and end in text:
        text = (
            text[: text.index(begin)] + generated + text[text.index(end) + len(end) :]
        )
    else:
        text = text + "\n" + generated + "\n"
    path.write_text(text)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Proves that no picture changed between two glint binaries.

    python3 scripts/same_pictures.py --old OLD_BIN --new NEW_BIN [--jobs N] [--quick] [--only TEXT]

Both binaries render the same scenes under the same option sets, each to
`.npy` (32-bit float, the exact values), and every file written is compared
byte for byte: the colour picture and, under the AOV option set, every AOV
file. The scenes:

- every scene in conformance/scenes/*.toml (its meshes are the suite's, made
  as conformance/run.py makes them, with the old binary, in
  conformance/meshes/; both binaries read the same files);
- the built-in demo scene (`glint render` without a SCENE);
- the benchmark's scenes, as bench/run.py builds them: UV spheres written by
  `glint mesh` (each binary writes its own, and the two OBJ files must be the
  same bytes too), 1 and 8 lights, Gouraud and Phong, 1920x1080, plus its
  640x480 cell.

--quick leaves out the scenes of a million triangles or more; --only TEXT
keeps the scenes whose name (as printed) contains TEXT. Every render
also has to succeed; a render that fails, or fails for one binary only, is a
failure. The renders go to a temporary directory, deleted at the end.

Prints one line per difference (scene, option set, file, how many values
differ and by how much), then "N passed, N failed" (one case is one scene
under one option set). Exit status 0 when nothing differs, 1 otherwise, 2 on
bad arguments.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "conformance" / "scenes"

AOVS = "depth,normal,alpha,object_id,emission,ambient,diffuse,specular"

#: (name, extra `glint render` arguments). The scene as written, then each
#: flag that picks a different code path: supersampling, the three
#: interpolations, the specular models, the sRGB encoding, and every AOV (the
#: deferred path, whose colour must match the plain one's too).
OPTION_SETS: list[tuple[str, list[str]]] = [
    ("as written", []),
    ("--samples 1", ["--samples", "1"]),
    ("--samples 2", ["--samples", "2"]),
    ("--samples 4", ["--samples", "4"]),
    ("--interpolation flat", ["--interpolation", "flat"]),
    ("--interpolation gouraud", ["--interpolation", "gouraud"]),
    ("--interpolation phong", ["--interpolation", "phong"]),
    ("--model phong", ["--model", "phong"]),
    ("--model lambert", ["--model", "lambert"]),
    ("--output srgb", ["--output", "srgb"]),
    (f"--aov {AOVS}", ["--aov", AOVS]),
]

#: Scenes of this many triangles or more are left out by --quick.
QUICK_TRIANGLES = 1_000_000 - 10_000


def load_module(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@dataclass
class Scene:
    """What to render: `path` None is the built-in demo. `per_binary` gives
    each binary its own scene file (the benchmark's, which name the mesh that
    binary wrote)."""

    name: str
    path: Path | None
    per_binary: dict[str, Path] | None = None

    def file_for(self, which: str) -> Path | None:
        return self.per_binary[which] if self.per_binary else self.path


def triangles(glint: Path, scene: Path) -> int:
    done = subprocess.run([str(glint), "info", str(scene), "--json"], capture_output=True, text=True)
    if done.returncode != 0:
        return 0  # the render fails too, and says why
    return int(json.loads(done.stdout)["triangles"])


def suite_meshes(scenes: list[Path]) -> set[str]:
    """The suite mesh files (conformance/meshes/) that the scenes name."""
    names = set()
    for path in scenes:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
        for obj in doc.get("objects", []):
            mesh = obj.get("mesh")
            if isinstance(mesh, str) and (path.parent / mesh).resolve().parent == (ROOT / "conformance" / "meshes"):
                names.add(Path(mesh).name)
    return names


def conformance_scenes(old: Path, quick: bool) -> list[Scene]:
    paths = sorted(SCENES.glob("*.toml"))
    sys.path.insert(0, str(ROOT / "conformance"))
    from meshes import ensure_suite_meshes  # needs NumPy, as the suite does

    ensure_suite_meshes(glint=old, only=suite_meshes(paths))
    scenes = []
    for path in paths:
        if quick and triangles(old, path) >= QUICK_TRIANGLES:
            continue
        scenes.append(Scene(f"conformance/scenes/{path.name}", path))
    return scenes


def bench_scenes(binaries: dict[str, Path], tmp: Path, quick: bool) -> tuple[list[Scene], list[str]]:
    """The benchmark matrix's scenes, each binary with the sphere its own
    `glint mesh` wrote; and one line per mesh whose bytes differ."""
    bench = load_module("glint_bench_run", ROOT / "bench" / "run.py")
    scenes, differences = [], []
    meshes: dict[tuple[str, str], Path] = {}
    for size, nlights, interpolation, width, height, model in bench.matrix(quick):
        segments, rings = bench.SPHERES[size]
        per_binary = {}
        for which, glint in binaries.items():
            mesh = tmp / "bench" / which / f"sphere_{segments}x{rings}.obj"
            if (which, size) not in meshes:
                mesh.parent.mkdir(parents=True, exist_ok=True)
                done = subprocess.run(
                    [str(glint), "mesh", "sphere", "--segments", str(segments), "--rings", str(rings), "-o", str(mesh)],
                    capture_output=True,
                    text=True,
                )
                if done.returncode != 0:
                    sys.exit(f"same_pictures.py: {glint} mesh sphere failed: {done.stderr.strip()}")
                meshes[(which, size)] = mesh
            lights = bench.ONE_LIGHT if nlights == 1 else bench.EIGHT_LIGHTS
            doc = bench.scene_doc(mesh, lights, interpolation, width, height, model)
            path = tmp / "bench" / which / f"{size}_{nlights}_{interpolation}_{model}_{width}x{height}.json"
            path.write_text(json.dumps(doc))
            per_binary[which] = path
        scenes.append(
            Scene(f"bench {size} {nlights} lights {interpolation} {model} {width}x{height}", None, per_binary)
        )
    for size in sorted({size for _, size in meshes}):
        old, new = meshes[("old", size)], meshes[("new", size)]
        if old.read_bytes() != new.read_bytes():
            differences.append(f"DIFF glint mesh for bench {size}: {old.name} differs")
    return scenes, differences


def is_float32_npy(data: bytes) -> bool:
    """Whether the bytes are a .npy file of little-endian float32 values
    (its header, up to the first newline, names the dtype)."""
    return data.startswith(b"\x93NUMPY") and b"'descr': '<f4'" in data[: data.find(b"\n")]


def describe(old: bytes, new: bytes) -> str:
    """How two .npy files differ: the count of differing values and the
    largest difference, when both are float32 arrays of one shape."""
    try:
        import io

        import numpy as np

        a, b = np.load(io.BytesIO(old)), np.load(io.BytesIO(new))
    except Exception:  # not both readable: the bytes are all there is to say
        return f"{len(old)} and {len(new)} bytes"
    if a.dtype != np.float32 or b.dtype != np.float32:
        return f"dtypes {a.dtype} and {b.dtype}"
    if a.shape != b.shape:
        return f"shapes {a.shape} and {b.shape}"
    differ = ~((a == b) | (np.isnan(a) & np.isnan(b)))
    if not differ.any():
        return "same values, different bytes"
    where = np.argwhere(differ)[0]
    with np.errstate(invalid="ignore"):
        largest = float(np.nanmax(np.abs(a.astype(np.float64) - b.astype(np.float64))[differ]))
    return f"{int(differ.sum())} of {a.size} values differ, largest by {largest:.3g}, first at index {tuple(int(i) for i in where)}"


def run_case(binaries: dict[str, Path], scene: Scene, option: tuple[str, list[str]], tmp: Path, index: int) -> list[str]:
    """Renders one scene under one option set with both binaries and
    compares every file they wrote; returns the differences (empty: same)."""
    label, extra = option
    where = f"{scene.name} [{label}]"
    dirs = {}
    results = {}
    try:
        for which, glint in binaries.items():
            out = tmp / f"case{index}" / which
            out.mkdir(parents=True)
            dirs[which] = out
            cmd = [str(glint), "render"]
            path = scene.file_for(which)
            if path is not None:
                cmd.append(str(path))
            cmd += ["-o", str(out / "color.npy"), *extra]
            results[which] = subprocess.run(cmd, capture_output=True, text=True)
        old, new = results["old"], results["new"]
        if old.returncode != 0 or new.returncode != 0:
            said = lambda done: f" ({done.stderr.strip() or 'no message'})" if done.returncode else ""  # noqa: E731
            return [f"FAIL {where}: old exit {old.returncode}{said(old)}, new exit {new.returncode}{said(new)}"]
        files = {which: sorted(p.name for p in d.iterdir()) for which, d in dirs.items()}
        if files["old"] != files["new"]:
            return [f"DIFF {where}: old wrote {files['old']}, new wrote {files['new']}"]
        if "color.npy" not in files["old"]:
            return [f"FAIL {where}: no color.npy written"]
        differences = []
        for name in files["old"]:
            a = (dirs["old"] / name).read_bytes()
            b = (dirs["new"] / name).read_bytes()
            if not is_float32_npy(a):
                differences.append(f"FAIL {where}: {name}: not a float32 .npy file")
            elif a != b:
                differences.append(f"DIFF {where}: {name}: {describe(a, b)}")
        return differences
    finally:
        shutil.rmtree(tmp / f"case{index}", ignore_errors=True)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog="Exit status: 0 same, 1 different.")
    parser.add_argument("--old", type=Path, required=True, help="the glint binary before the change")
    parser.add_argument("--new", type=Path, required=True, help="the glint binary after the change")
    parser.add_argument("--jobs", type=int, default=1, help="cases rendered at once (default 1)")
    parser.add_argument("--quick", action="store_true", help="leave out the million-triangle scenes")
    parser.add_argument(
        "--only", metavar="TEXT", help="only the scenes whose name contains TEXT (e.g. 05_, demo, bench)"
    )
    args = parser.parse_args(argv)
    binaries = {"old": args.old.resolve(), "new": args.new.resolve()}
    for which, glint in binaries.items():
        if not (glint.is_file() and os.access(glint, os.X_OK)):
            parser.error(f"--{which} {glint}: not an executable file")
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")

    tmp = Path(tempfile.mkdtemp(prefix="same_pictures."))
    try:
        scenes = conformance_scenes(binaries["old"], args.quick)
        scenes.append(Scene("demo (no SCENE)", None))
        extra, differences = bench_scenes(binaries, tmp, args.quick)
        scenes += extra
        if args.only:
            scenes = [scene for scene in scenes if args.only in scene.name]
        for line in differences:
            print(line, flush=True)
        cases = [(scene, option) for scene in scenes for option in OPTION_SETS]
        print(
            f"same_pictures.py: {len(scenes)} scenes x {len(OPTION_SETS)} option sets = {len(cases)} cases, "
            f"old {binaries['old']}, new {binaries['new']}",
            flush=True,
        )
        passed = failed = 0
        with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            futures = [pool.submit(run_case, binaries, scene, option, tmp, i) for i, (scene, option) in enumerate(cases)]
            for future in futures:
                lines = future.result()
                for line in lines:
                    print(line, flush=True)
                if lines:
                    failed += 1
                else:
                    passed += 1
        failed += len(differences)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

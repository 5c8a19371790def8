"""The conformance suite: every scene rendered by glint and by Mesa, compared.

    python conformance/run.py [SCENE.toml ...] [--subset ci] [--glint PATH] [--out DIR] [--mesa-only] [--report]

Scenes default to conformance/scenes/*.toml; the suite's OBJ meshes are written
first (conformance/meshes/, see meshes.py). For each scene, under OUT/NAME/:
mesa.npy, mesa_alpha.npy (coverage), mesa_depth.npy and mesa.png (the
reference), and unless --mesa-only, glint.npy (from `glint render SCENE -o
glint.npy`, the picture users get), alpha.aov.npy and depth.aov.npy (the
coverage and depth, from a second render `glint render SCENE -o
glint_aov_pass.npy --aov depth,alpha`, whose colour must be the same bytes
as glint.npy), glint.png, diff.png (the
difference amplified 32 times; magenta: covered by one renderer only; dim blue:
exempt discontinuity pixels), exempt.png (the pixels excused from the 8/255
rule) and metrics.json. OUT/report.json collects them.

--subset ci runs the scenes marked with a `# ci` line in their leading
comment (a third of the suite, every interpolation and light type: what CI
runs). --report also writes docs/conformance.md and its pictures under
docs/images/conformance/ (see report.py).

The glint binary is --glint, else $GLINT, else target/release/glint
(`cargo build --release -p glint-cli`). Exit status: 0 when every scene passes
(with --mesa-only: when every Mesa render succeeds), 1 otherwise (also when
no glint binary is found without --mesa-only).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import tomllib
from dataclasses import asdict
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from compare import compare, difference_image, discontinuity_mask, write_png  # noqa: E402
from mesa import context, render_mesa  # noqa: E402
from meshes import MESH_DIR, ensure_suite_meshes  # noqa: E402
from report import GALLERY, scene_title, write_report  # noqa: E402
from scene import SceneError, load_scene  # noqa: E402

REPO = HERE.parent


def glint_binary(explicit: str | None) -> Path | None:
    """--glint (only it, when given), else $GLINT, else target/release/glint;
    None when that is not an executable file."""
    candidates = [explicit] if explicit else [os.environ.get("GLINT"), str(REPO / "target" / "release" / "glint")]
    for candidate in candidates:
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return Path(candidate)
    return None


def glint_render(binary: Path, scene_path: Path, out: Path, *extra: str) -> float:
    """`glint render SCENE -o OUT EXTRA...`; the wall time in ms."""
    t0 = time.perf_counter()
    done = subprocess.run(
        [str(binary), "render", str(scene_path), "-o", str(out), *extra],
        capture_output=True,
        text=True,
        timeout=600,
    )
    ms = (time.perf_counter() - t0) * 1e3
    if done.returncode != 0:
        raise RuntimeError(f"glint render {' '.join(extra)} failed ({done.returncode}): {done.stderr.strip()}")
    return ms


def render_glint(binary: Path, scene_path: Path, out_dir: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """glint's colour as users get it (a plain render, no AOVs), its coverage
    (alpha AOV > 0) and depth AOV from a second render, and the first
    render's wall time in ms. The second render's colour must be the same
    bytes as the first's: AOVs change what is computed, never the picture."""
    color_path = out_dir / "glint.npy"
    ms = glint_render(binary, scene_path, color_path)
    aov_color_path = out_dir / "glint_aov_pass.npy"
    glint_render(binary, scene_path, aov_color_path, "--aov", "depth,alpha")
    if color_path.read_bytes() != aov_color_path.read_bytes():
        raise RuntimeError(f"glint's colour with --aov depth,alpha differs from its plain render ({aov_color_path})")
    color = np.load(color_path).astype(np.float32)
    h, w = color.shape[:2]
    alpha = np.load(out_dir / "alpha.aov.npy").reshape(h, w)
    depth = np.load(out_dir / "depth.aov.npy").reshape(h, w)
    return color, alpha > 0.0, depth, ms


def in_ci_subset(scene_path: Path) -> bool:
    """Whether the scene's leading comment has a line `# ci`."""
    for line in scene_path.read_text().splitlines():
        if not line.startswith("#"):
            return False
        if line.strip() == "# ci":
            return True
    return False


def suite_meshes_used(scenes: list[Path]) -> set[str]:
    """The names of the suite's mesh files (conformance/meshes/) that the
    scenes refer to."""
    names = set()
    for path in scenes:
        try:
            with open(path, "rb") as f:
                doc = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError):
            continue  # reported when the scene is run
        for obj in doc.get("objects", []):
            mesh = obj.get("mesh") if isinstance(obj, dict) else None
            if isinstance(mesh, str):
                target = (path.parent / mesh).resolve()
                if target.parent == MESH_DIR.resolve():
                    names.add(target.name)
    return names


def glint_version(binary: Path) -> str:
    done = subprocess.run([str(binary), "--version"], capture_output=True, text=True, timeout=60)
    return done.stdout.strip() or f"{binary} (no --version)"


def run_scene(scene_path: Path, out_root: Path, binary: Path | None, pictures: dict | None = None) -> dict:
    """Render and compare one scene; `pictures`, when given, receives the
    glint, Mesa and difference pictures (for the report's gallery)."""
    name = scene_path.stem
    out_dir = out_root / name
    out_dir.mkdir(parents=True, exist_ok=True)
    row: dict = {"scene": name, "title": scene_title(scene_path), "ci": in_ci_subset(scene_path)}
    doc, sc = load_scene(scene_path)
    row["interpolation"], row["triangles"] = sc.interpolation, sum(o.mesh.triangle_count for o in sc.objects)
    t0 = time.perf_counter()
    ref = render_mesa(sc)
    row["mesa_ms"] = (time.perf_counter() - t0) * 1e3
    # The id pass must cover exactly the lit pass's pixels (ftransform() invariance).
    row["id_coverage_mismatch"] = int(ref["id_coverage_mismatch"])
    np.save(out_dir / "mesa.npy", ref["color"])
    np.save(out_dir / "mesa_alpha.npy", ref["coverage"])  # like glint's alpha AOV
    np.save(out_dir / "mesa_depth.npy", ref["depth"])
    write_png(out_dir / "mesa.png", ref["color"][..., :3])
    if binary is None:
        return row
    try:
        test, test_covered, test_depth, row["glint_ms"] = render_glint(binary, scene_path.resolve(), out_dir)
    except (RuntimeError, OSError, ValueError, subprocess.TimeoutExpired) as err:
        row["error"] = str(err)
        return row
    if test.shape != ref["color"].shape:
        row["error"] = f"glint's picture is {test.shape}, Mesa's {ref['color'].shape}"
        return row
    write_png(out_dir / "glint.png", test[..., :3])
    exempt = discontinuity_mask(
        ref["covered"],
        object_id=ref["object_id"],
        sheet_id=ref["sheet_id"],
        triangle_id=ref["triangle_id"],
        surface=ref,
        other_covered=test_covered,
        edge_in_pixel=ref.get("edge_in_pixel"),
        flat=sc.interpolation == "flat",
    )
    if not ref["covered"].any():
        row["error"] = "the reference covers no pixel: the scene tests nothing (camera or mesh misplaced?)"
        return row
    m = compare(ref["color"], ref["covered"], test, test_covered, exempt)
    diff = difference_image(ref["color"], ref["covered"], test, test_covered, exempt)
    write_png(out_dir / "diff.png", diff)
    if pictures is not None:
        pictures.update(glint=test[..., :3], mesa=ref["color"][..., :3], diff=diff)
    write_png(out_dir / "exempt.png", exempt.astype(np.uint8) * 255)
    row.update(asdict(m))
    # Eye-space depth agreement away from edges: catches camera mismatches.
    inner = ref["covered"] & test_covered & ~exempt
    if inner.any():
        rel = np.abs(test_depth[inner].astype(np.float64) - ref["depth"][inner]) / ref["depth"][inner]
        row["depth_max_relative_error"] = float(rel.max())
    row["passed"], row["failures"] = m.passed, m.failures()
    (out_dir / "metrics.json").write_text(json.dumps(row, indent=2) + "\n")
    return row


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", type=Path, help="scene files [default: conformance/scenes/*.toml]")
    parser.add_argument("--glint", help="the glint binary [default: $GLINT, else target/release/glint]")
    parser.add_argument("--out", type=Path, default=HERE / "out", help="output directory [default: conformance/out]")
    parser.add_argument("--mesa-only", action="store_true", help="render the references only")
    parser.add_argument(
        "--subset", choices=("all", "ci"), default="all", help="ci: the scenes marked `# ci` [default: all]"
    )
    parser.add_argument("--report", action="store_true", help="also write docs/conformance.md and its pictures")
    args = parser.parse_args(argv)
    scenes = args.scenes or sorted((HERE / "scenes").glob("*.toml"))
    if args.subset == "ci":
        scenes = [path for path in scenes if in_ci_subset(path)]
    if args.report and args.mesa_only:
        parser.error("--report needs glint's pictures: drop --mesa-only")
    binary = glint_binary(args.glint)
    ensure_suite_meshes(glint=binary, only=suite_meshes_used(scenes))
    if args.mesa_only:
        binary = None
    if binary is None and not args.mesa_only:
        print(
            "glint binary not found (cargo build --release -p glint-cli, or --glint PATH); "
            "rendering the Mesa side only",
            file=sys.stderr,
        )
    ctx = context()
    print(f"reference: Mesa {ctx.version} via {ctx.backend}, {ctx.renderer}")
    rows, ok = [], True
    gallery: dict[str, dict] = {}
    for path in scenes:
        pictures = gallery.setdefault(path.stem, {}) if args.report and path.stem in GALLERY else None
        try:
            row = run_scene(path, args.out, binary, pictures)
        except (SceneError, ValueError, OSError) as err:
            row = {"scene": path.stem, "title": scene_title(path), "ci": in_ci_subset(path), "error": str(err)}
        rows.append(row)
        if row.get("id_coverage_mismatch"):
            print(f"warning: {row['scene']}: the id pass covers {row['id_coverage_mismatch']} pixels differently")
        if "error" in row:
            ok = False
            print(f"ERROR {row['scene']}: {row['error']}")
        elif "passed" in row:
            ok &= row["passed"]
            print(
                f"{'PASS ' if row['passed'] else 'FAIL '} {row['scene']:<40} IoU {row['iou']:.5f}  "
                f"<=1: {100 * row['within_1']:7.3f} %  <=2: {100 * row['within_2']:7.3f} %  "
                f"max {row['max_error']:3d}/255 ({row['max_error_float']:.2f})  "
                f">8 off-edge: {row['over_8_outside']}  depth {row.get('depth_max_relative_error', float('nan')):.1e}"
                + ("" if row["passed"] else "  -- " + "; ".join(row["failures"]))
            )
        else:
            ok &= binary is None
            print(
                f"MESA  {row['scene']:<40} {row['triangles']} triangles, {row['mesa_ms']:.0f} ms -> "
                f"{args.out / row['scene'] / 'mesa.png'}"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "report.json").write_text(json.dumps(rows, indent=2) + "\n")
    compared = [r for r in rows if "passed" in r]
    if compared:
        print(f"{sum(r['passed'] for r in compared)} passed, {sum(not r['passed'] for r in compared)} failed")
    if binary is None and not args.mesa_only:
        return 1  # nothing was compared
    if args.report:
        doc = REPO / "docs" / "conformance.md"
        write_report(
            rows,
            ctx,
            glint_version(binary),
            doc,
            REPO / "docs" / "images" / "conformance",
            {k: v for k, v in gallery.items() if v},
            "python conformance/run.py --report",
        )
        print(f"wrote {doc}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

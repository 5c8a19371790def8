"""docs/conformance.md: the suite's results as a document, with pictures.

`run.py --report` calls `write_report` after running the scenes. The document
says what is compared and how (the Mesa version and renderer as the context
reports them), the thresholds, a table with every scene's numbers, the known
differences, and for a few scenes (GALLERY) the glint picture, the Mesa
picture and the amplified difference side by side, written as small PNGs
under docs/images/conformance/ (downscaled to at most 320 pixels wide: colours
box-filtered, differences by their block maximum so that a single pixel
stays visible).
"""

from __future__ import annotations

import platform
import re
from importlib import metadata
from pathlib import Path

import numpy as np

from compare import IOU_MIN, OUTLIER_LIMIT, WITHIN_2_MIN, write_png

#: Scenes shown as pictures in the report.
GALLERY = [
    "16_eight_lights_gouraud",
    "25_two_sided_bowl_phong",
    "36_flat_torus_faceted",
    "40_teapot_1m_phong_1080p",
    "46_zero_pow_zero_back_face_gouraud",
]

#: Scenes that fail because glint differs from OpenGL, with the diagnosis.
KNOWN_GLINT_DIFFERENCES = {
    "46_zero_pow_zero_back_face_gouraud": "0^0",
    "47_zero_pow_zero_phong_rv": "0^0",
}

GALLERY_WIDTH = 320


#: The closing section: the other comparison, against Mitsuba 3 (mitsuba_suite.py),
#: whose picture lives in docs/images/mitsuba/ (not rewritten by the report).
MITSUBA_SECTION = [
    "## Against Mitsuba 3",
    "",
    "The BRDF models without an OpenGL counterpart (Lambert as a reflectance function, Cook-Torrance with GGX or "
    "Beckmann, isotropic and anisotropic, conductors and dielectric Fresnel) are compared with Mitsuba 3 "
    "(`scalar_rgb`, the `direct` integrator, one centred sample per pixel) by `python conformance/mitsuba_suite.py "
    "--glint PATH` on the scenes of `conformance/mitsuba_scenes/`, with the thresholds above. A point light of colour "
    "C with attenuation [0, 0, c] is a Mitsuba point light of intensity pi C / c, a directional light an irradiance "
    "of pi C; each light and each lobe (diffuse, microfacet) is a render of its own, and the renders are added. "
    "Scenes glint cannot read yet are reported as skipped, not passed. What matches what, the tangent frames, the "
    "measured errors and what cannot be compared: "
    '[conformance/README.md, "Against Mitsuba 3"](../conformance/README.md#against-mitsuba-3-mitsuba_suitepy).',
    "",
    "![glint | Mitsuba | difference x32](images/mitsuba/m01_lambert_point_lights.png)",
]


def scene_title(path: Path, limit: int = 120) -> str:
    """The first sentence of the scene file's leading comment, at most
    `limit` characters."""
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        text = line.lstrip("#").strip()
        if text == "ci":
            continue
        lines.append(text)
    text = " ".join(lines)
    match = re.match(r"(.+?\.)(\s|$)", text)
    sentence = (match.group(1) if match else text).rstrip(".")
    if len(sentence) > limit:
        sentence = sentence[: sentence.rfind(" ", 0, limit - 3)].rstrip(",;:") + " ..."
    return sentence


def _downscale(image: np.ndarray, factor: int, how: str) -> np.ndarray:
    if factor <= 1:
        return image
    h, w = (image.shape[0] // factor) * factor, (image.shape[1] // factor) * factor
    blocks = image[:h, :w].reshape(h // factor, factor, w // factor, factor, -1)
    return blocks.mean(axis=(1, 3)) if how == "mean" else blocks.max(axis=(1, 3))


def write_gallery_images(name: str, pictures: dict, image_dir: Path) -> list[str]:
    """glint, Mesa and difference PNGs of one scene; returns their file names."""
    glint, mesa, diff = pictures["glint"], pictures["mesa"], pictures["diff"]
    factor = max(1, -(-glint.shape[1] // GALLERY_WIDTH))
    names = []
    for kind, image, how in (("glint", glint, "mean"), ("mesa", mesa, "mean"), ("diff", diff, "max")):
        small = _downscale(image.astype(np.float32) / (255.0 if image.dtype == np.uint8 else 1.0), factor, how)
        file_name = f"{name}.{kind}.png"
        write_png(image_dir / file_name, np.clip(small, 0.0, 1.0), compact=True)
        names.append(file_name)
    return names


def _pct(x: float) -> str:
    return f"{100 * x:.3f}"


def _versions() -> str:
    out = []
    for package in ("numpy", "PyOpenGL"):
        try:
            out.append(f"{package} {metadata.version(package)}")
        except metadata.PackageNotFoundError:
            out.append(f"{package} (not installed)")
    return ", ".join(out)


def write_report(
    rows: list[dict],
    ctx,
    glint_version: str,
    doc_path: Path,
    image_dir: Path,
    gallery: dict[str, dict],
    command: str,
) -> None:
    """Write the Markdown report and its pictures."""
    image_dir.mkdir(parents=True, exist_ok=True)
    for old in image_dir.glob("*.png"):
        old.unlink()
    compared = [r for r in rows if "passed" in r]
    passed = sum(r["passed"] for r in compared)
    failed = [r for r in rows if not r.get("passed")]
    rel_images = Path("images") / image_dir.name

    md: list[str] = []
    add = md.append
    add("# Conformance: glint against Mesa's OpenGL")
    add("")
    add(
        f"Generated by `{command}` (do not edit by hand). The suite and how it works: "
        "[conformance/README.md](../conformance/README.md)."
    )
    add("")
    add(
        f"**{passed} of {len(rows)} scenes pass.** "
        + (
            "Every failure is listed under [Where glint differs](#where-glint-differs) with its diagnosis."
            if failed
            else "No scene fails."
        )
    )
    add("")
    add("## What is compared")
    add("")
    add(
        "Every scene under `conformance/scenes/` is rendered twice: by glint (`glint render SCENE -o glint.npy`, "
        "float32 RGBA, the picture users get; coverage and depth come from a second render with `--aov "
        "depth,alpha`, whose colour must be the same bytes) and by Mesa's software OpenGL, headless, from Python "
        "(PyOpenGL), "
        "into a float32 framebuffer object. Both are handed the same OBJ meshes (explicit normals; glint's own "
        "teapot and large sphere are written by `glint mesh`), the same look-at camera and perspective, the same "
        "lights and materials."
    )
    add("")
    add("| | |")
    add("| --- | --- |")
    add(f"| reference | `{ctx.renderer}` |")
    add(f"| OpenGL | `{ctx.version}`, GLSL `{ctx.glsl}`, vendor `{ctx.vendor}` |")
    add(f"| context | {'EGL, surfaceless platform' if ctx.backend == 'egl' else 'OSMesa'} (no display, no GPU) |")
    add(f"| glint | `{glint_version}` |")
    add(f"| machine | {platform.machine()}, Python {platform.python_version()}, {_versions()} |")
    add("")
    add(
        "- **Gouraud and flat**: OpenGL's fixed-function lighting itself (`glLightfv`, `glMaterialfv`, "
        "`glLightModelfv`, `glShadeModel`, `GL_NORMALIZE`, vertex buffers). Flat scenes use meshes whose "
        "vertices are unshared and carry the face normal, under directional lights and the infinite viewer: "
        "there `GL_FLAT` (which lights the provoking vertex) and glint's flat (the face normal at the centroid) "
        "agree."
    )
    add(
        "- **Phong**: a GLSL fragment shader that evaluates the OpenGL 2.1 section 2.14.1 equation per pixel "
        "(Blinn's N.H or Phong's R.V), checked against a float64 NumPy evaluation of the equation at 300 pixels "
        "per case by `conformance/check_shader.py` (agreement 1e-8 to 4e-5)."
    )
    add(
        "- Mesa's depth/id pass gives the object, triangle and sheet seen at every pixel and its eye-space "
        "position, for the discontinuity mask below."
    )
    add("")
    add("## Thresholds")
    add("")
    add("Over the pixels both renderers cover, on the 8-bit values `round(255 v)` of every RGBA channel:")
    add("")
    add(f"- coverage IoU (intersection over union of the covered pixels) >= {IOU_MIN};")
    add(f"- at least {100 * WITHIN_2_MIN:.1f} % of the covered pixels within 2/255;")
    add(
        f"- no pixel off by more than {OUTLIER_LIMIT}/255 except next to a colour discontinuity: within one pixel "
        "of a silhouette (a coverage edge of either picture or an object outline), an occlusion outline (a depth "
        "jump, or where two sheets of one mesh pass through each other, as the teapot's spout and body), or in "
        "flat scenes a triangle edge. Lighting discontinuities (a spot cone's edge, the terminator) are not "
        "exempt."
    )
    add("")
    add(
        "Columns: IoU; the share of covered pixels within 1/255 and 2/255; the largest difference (8-bit, in "
        f"1/255); pixels off by more than {OUTLIER_LIMIT}/255 outside the exempt mask (and, in brackets, how many "
        "covered pixels the mask exempts); wall-clock milliseconds of each renderer for the whole scene, loading "
        "the meshes included (glint: the process; Mesa: upload, both passes and read-back). `ci`: in the CI "
        "subset (`run.py --subset ci`)."
    )
    add("")
    add("## Every scene")
    add("")
    add(
        "| scene | what it tests | shading | triangles | size | IoU | <= 1 (%) | <= 2 (%) | max | > 8 off-edge "
        "(exempt) | result | glint ms | Mesa ms |"
    )
    add("| --- | --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |")
    for r in rows:
        name = r["scene"] + (" `ci`" if r.get("ci") else "")
        title = r.get("title", "").replace("|", "\\|")
        if "passed" not in r:
            add(f"| {name} | {title} | {r.get('interpolation', '')} | | | | | | | | ERROR: {r.get('error', '')} | | |")
            continue
        result = "pass" if r["passed"] else "**FAIL**"
        add(
            f"| {name} | {title} | {r['interpolation']} | {r['triangles']:,} | {r['width']}x{r['height']} | "
            f"{r['iou']:.5f} | {_pct(r['within_1'])} | {_pct(r['within_2'])} | {r['max_error']} | "
            f"{r['over_8_outside']} ({r['exempt']:,}) | {result} | {r.get('glint_ms', 0):.0f} | "
            f"{r.get('mesa_ms', 0):.0f} |"
        )
    add("")
    add("## Pictures")
    add("")
    add(
        "Left to right: glint, Mesa, and the difference amplified 32 times (magenta: covered by one renderer only; "
        "dim blue: exempt pixels that agree within 8/255). Downscaled; differences by their block maximum."
    )
    add("")
    for name in GALLERY:
        if name not in gallery:
            continue
        files = write_gallery_images(name, gallery[name], image_dir)
        row = next(r for r in rows if r["scene"] == name)
        verdict = "pass" if row.get("passed") else "FAIL"
        add(f"**{name}** ({verdict}, max {row.get('max_error', '?')}/255)")
        add("")
        add("| glint | Mesa | difference x32 |")
        add("| --- | --- | --- |")
        add("| " + " | ".join(f"![{f}]({(rel_images / f).as_posix()})" for f in files) + " |")
        add("")
    add("## Where glint differs")
    add("")
    glint_failures = [r for r in failed if KNOWN_GLINT_DIFFERENCES.get(r["scene"]) == "0^0"]
    if glint_failures:
        add(
            "### 0^0: shininess 0 where the specular cosine is not positive "
            f"({', '.join(r['scene'] for r in glint_failures)})"
        )
        add("")
        add(
            "glint treats `x^0` as 0 when `x <= 0` (`wide::pow` in `crates/glint/src/wide/`, and before it "
            '`positive_pow` in `shade/`, whose comment says "glint (like Mesa) gives no highlight when x <= 0"). '
            "OpenGL takes `0^0 = 1`: ARB_vertex_program's LIT (with which Mesa implements fixed-function "
            'lighting) says "since 0^0 is defined to be 1, RoughApproxPower(0.0, 0.0) will produce 1.0", '
            "and Mesa's fixed function gives `k_s S` there (scene 46 is fixed function; "
            "`check_shader.py` checks Mesa and the reference against float64 on that configuration). With "
            "shininess 0, wherever `N.L > 0` but `N.H <= 0` (back faces lit one-sided, or vertices just beyond "
            "a silhouette in Gouraud) or `R.V <= 0` (the Phong model, on ordinary front faces), glint drops the "
            "whole specular term. Minimal repro: `conformance/scenes/46_zero_pow_zero_back_face_gouraud.toml` "
            "(a plane seen from below, cull none, one-sided, a grazing directional light from above, infinite "
            "viewer, `shininess = 0`: Mesa 0.5 = k_s S + ambient everywhere, glint the ambient only). Fix: "
            "`pow(x, 0) = 1` for every `x >= 0` (with `B` still gating on `N.L > 0`). The scenes stay in the "
            "suite, failing, until glint is fixed."
        )
        add("")
    other = [r for r in failed if r["scene"] not in KNOWN_GLINT_DIFFERENCES]
    if other:
        add("### Not yet diagnosed")
        add("")
        for r in other:
            add(f"- {r['scene']}: {r.get('error') or '; '.join(r.get('failures', []))}")
        add("")
    add("### By design (compared where glint and OpenGL agree)")
    add("")
    add(
        "- **Flat shading.** glint lights a flat triangle once with its face normal at its centroid; `GL_FLAT` "
        "lights its last vertex with that vertex's normal and position. The flat scenes give every triangle "
        "unshared vertices carrying the face normal and use only directional lights and the infinite viewer, "
        "where position does not matter; with point or spot lights, or the local viewer, the two differ by "
        "design and are not compared."
    )
    add(
        "- **Mirroring transforms.** For an object whose transform has a negative determinant glint reverses the "
        "winding of its triangles so that front faces stay front faces; the reference flips `glFrontFace` for "
        "such objects to match (scene 32)."
    )
    add(
        "- **Lighting discontinuities.** A pixel centre within float rounding of a hard lighting edge (about "
        "3e-7 in the spot cosine; glint's depth AOV is off the analytic depth by about 1e-6 relative where "
        "llvmpipe's is off by 5e-8) lands on either side of it in the two renderers. With bright hard edges, 6 "
        "of 45 scenes failed on 1 to 4 such pixels, at each of which Mesa matched float64 at its own "
        "interpolated point, within 6e-7 of the cutoff (or 1.5e-5 of N.L = 0). The per-pixel (Phong) scenes "
        "therefore keep every step at a lighting discontinuity under 8/255 "
        "(a dim hard cone, exponents that fade the bright cones to their edge, small k_s for shininess 0 and 1); "
        "a misplaced edge still fails the 2/255 share. Gouraud scenes keep bright hard cones (the cone test is "
        "per vertex there)."
    )
    add("")
    add("### The reference's own limits (refused, never approximated)")
    add("")
    add(
        "- Mesa's fixed function computes the specular term of a shininess-0 material lit by an attenuated or "
        "spot light as `k_s S (N.L)^(N.L)` instead of `k_s S` (its shininess-0 shortcut in `ffvertex_prog.c` "
        "overwrites the LIT exponent with N.L on the attenuated path; measured on Mesa 22.3.6: a factor 0.7071 "
        "at N.L = 0.5). Gouraud/flat scenes with that combination are refused; scene 19 uses unattenuated lights "
        "for its shininess-0 sphere, scene 18 compares the attenuated case per pixel."
    )
    add(
        "- Gouraud/flat with the Phong (R.V) model (fixed function has none), more than 8 lights in Gouraud/flat, "
        "shininess above 128 in fixed function, built-in `shape`s (written with `glint mesh` instead), MTL "
        "materials."
    )
    add("")
    for line in MITSUBA_SECTION:
        add(line)
    add("")
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    doc_path.write_text("\n".join(md) + "\n")

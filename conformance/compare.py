"""Pixel-by-pixel comparison of a glint picture with the Mesa reference.

Metrics, over the pixels both renderers cover:

- `iou`: coverage intersection over union;
- `within_1`, `within_2`: share of commonly covered pixels whose 8-bit values
  (round(255 v), as a real framebuffer would store them) differ by at most
  1 and 2 on every RGBA channel;
- `max_error`: the largest such difference, in 1/255 units, and `max_error_float`
  the largest unquantized difference (also in 1/255 units);
- `over_8_outside`: pixels off by more than 8/255 that are not next to a colour
  discontinuity (see `discontinuity_mask`).

Thresholds (the suite's pass rule): iou >= 0.999, within_2 >= 99.9 %, over_8_outside == 0.

Run as a script it compares two `.npy` pictures (float32 H x W x 4):
    python conformance/compare.py REF.npy TEST.npy [--ref-alpha A.npy] [--test-alpha B.npy] [--diff diff.png]
coverage then comes from the alpha pictures (> 0), or from the colour's alpha.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
import zlib
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

IOU_MIN = 0.999
WITHIN_2_MIN = 0.999
OUTLIER_LIMIT = 8  # in 1/255 units


# ---------------------------------------------------------------------------
# Neighbourhoods


def _shifted(a: np.ndarray, dy: int, dx: int, fill) -> np.ndarray:
    """`a` moved so that out[y, x] = a[y + dy, x + dx], `fill` outside."""
    out = np.full_like(a, fill)
    h, w = a.shape[:2]
    ys, yd = (slice(dy, h), slice(0, h - dy)) if dy >= 0 else (slice(0, h + dy), slice(-dy, h))
    xs, xd = (slice(dx, w), slice(0, w - dx)) if dx >= 0 else (slice(0, w + dx), slice(-dx, w))
    out[yd, xd] = a[ys, xs]
    return out


_NEIGHBOURS = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)]


def label_edges(labels: np.ndarray) -> np.ndarray:
    """Pixels with a differently labelled pixel among their 8 neighbours."""
    edge = np.zeros(labels.shape, dtype=bool)
    for dy, dx in _NEIGHBOURS:
        other = _shifted(labels, dy, dx, labels.flat[0] if labels.size else 0)
        inside = _shifted(np.ones(labels.shape, dtype=bool), dy, dx, False)
        edge |= inside & (other != labels)
    return edge


def occlusion_edges(
    position: np.ndarray,
    face_normal: np.ndarray,
    covered: np.ndarray,
    footprint: np.ndarray,
    perspective: bool = True,
    tolerance: float = 3.0,
) -> np.ndarray:
    """Occlusion outlines: pixels next to a neighbour that lies on another
    sheet of surface.

    For neighbours p and q (eye-space points P with the geometric normals n of
    their triangles), the plane of p's triangle is followed to q's eye ray and
    vice versa; on one continuous surface at least one of the two planes meets
    the other pixel's ray close to its point (to within the tessellation's
    dihedral angles and the curvature, times the pixel's footprint), while
    across an occlusion outline both miss it by about the depth gap. A pair is
    a discontinuity when both miss by more than `tolerance` footprints (the
    size of a pixel at that depth, in eye-space units).
    """
    p = np.where(covered[..., None], position.astype(np.float64), np.nan)
    n = face_normal.astype(np.float64)
    f = footprint.astype(np.float64)
    edge = np.zeros(covered.shape, dtype=bool)

    def miss(p_from, n_from, p_to):
        """Distance along p_to's eye ray from p_to to the plane (p_from, n_from)."""
        if perspective:
            ray = p_to / np.linalg.norm(p_to, axis=-1, keepdims=True)
        else:
            ray = np.broadcast_to([0.0, 0.0, -1.0], p_to.shape)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.abs(np.sum(n_from * (p_from - p_to), axis=-1) / np.sum(n_from * ray, axis=-1))

    for dy, dx in [(0, 1), (1, 0), (1, 1), (1, -1)]:
        q, nq, fq = _shifted(p, dy, dx, np.nan), _shifted(n, dy, dx, 0.0), _shifted(f, dy, dx, np.nan)
        with np.errstate(invalid="ignore"):
            jump = np.fmin(miss(p, n, q), miss(q, nq, p)) > tolerance * np.fmax(f, fq)
        jump &= ~np.isnan(q[..., 0]) & ~np.isnan(p[..., 0])
        edge |= jump | _shifted(jump, -dy, -dx, False)  # both pixels of the pair
    return edge


def dilate(mask: np.ndarray, radius: int) -> np.ndarray:
    """`mask` grown by `radius` pixels (square neighbourhood)."""
    out = mask.copy()
    for _ in range(radius):
        grown = out.copy()
        for dy, dx in _NEIGHBOURS:
            grown |= _shifted(out, dy, dx, False)
        out = grown
    return out


def discontinuity_mask(
    covered: np.ndarray,
    *,
    object_id: np.ndarray | None = None,
    sheet_id: np.ndarray | None = None,
    triangle_id: np.ndarray | None = None,
    surface: dict | None = None,
    other_covered: np.ndarray | None = None,
    edge_in_pixel: np.ndarray | None = None,
    flat: bool = False,
    radius: int = 0,
) -> np.ndarray:
    """Pixels within one pixel of a colour discontinuity: a coverage edge (of
    either picture), an object outline, an occlusion outline (a depth jump,
    or the boundary between two sheets of one mesh, `sheet_id`, where they
    pass through each other), and for flat shading any triangle edge. "Within one pixel" is the 3 x 3
    neighbourhood; `radius` grows the mask further. `surface` holds the
    reference's `surface_position`, `face_normal`, `footprint` and
    `perspective` (see `occlusion_edges`)."""
    mask = label_edges(covered)
    if other_covered is not None:
        mask |= label_edges(other_covered)
    if object_id is not None:
        mask |= label_edges(object_id)
    if sheet_id is not None:
        mask |= label_edges(sheet_id)
    if surface is not None:
        mask |= occlusion_edges(
            surface["surface_position"],
            surface["face_normal"],
            covered,
            surface["footprint"],
            bool(surface["perspective"]),
        )
    if flat and triangle_id is not None:
        mask |= label_edges(triangle_id)
    if edge_in_pixel is not None:
        mask |= edge_in_pixel
    return dilate(mask, radius)


# ---------------------------------------------------------------------------
# Metrics


@dataclass
class Metrics:
    """The comparison of one scene (see the module docs)."""

    width: int
    height: int
    covered_ref: int
    covered_test: int
    covered_both: int
    iou: float
    within_1: float
    within_2: float
    max_error: int
    max_error_float: float
    over_8: int
    over_8_outside: int
    exempt: int

    def failures(self) -> list[str]:
        """The thresholds this comparison misses, in words; empty when it passes."""
        out = []
        if self.iou < IOU_MIN:
            out.append(f"coverage IoU {self.iou:.5f} < {IOU_MIN}")
        if self.within_2 < WITHIN_2_MIN:
            out.append(f"{100 * self.within_2:.3f} % of pixels within 2/255 < {100 * WITHIN_2_MIN:.1f} %")
        if self.over_8_outside:
            out.append(f"{self.over_8_outside} pixels off by more than {OUTLIER_LIMIT}/255 away from any discontinuity")
        return out

    @property
    def passed(self) -> bool:
        return not self.failures()


def quantize(image: np.ndarray) -> np.ndarray:
    """8-bit values round(255 v) of a picture clamped to [0, 1], as int16."""
    return np.rint(np.clip(image.astype(np.float64), 0.0, 1.0) * 255.0).astype(np.int16)


def compare(
    ref: np.ndarray, ref_covered: np.ndarray, test: np.ndarray, test_covered: np.ndarray, exempt: np.ndarray
) -> Metrics:
    """Compare `test` with `ref` (H x W x 4 float pictures) over the pixels
    both cover; `exempt` marks the pixels excused from the 8/255 rule."""
    if ref.shape != test.shape:
        raise ValueError(f"pictures differ in size: {ref.shape} vs {test.shape}")
    both = ref_covered & test_covered
    union = ref_covered | test_covered
    n_both = int(both.sum())
    n_union = int(union.sum())
    qdiff = np.abs(quantize(ref) - quantize(test)).max(axis=-1)
    fdiff = np.abs(ref.astype(np.float64) - test.astype(np.float64)).max(axis=-1) * 255.0
    d = qdiff[both]
    over = both & (qdiff > OUTLIER_LIMIT)
    return Metrics(
        width=ref.shape[1],
        height=ref.shape[0],
        covered_ref=int(ref_covered.sum()),
        covered_test=int(test_covered.sum()),
        covered_both=n_both,
        iou=n_both / n_union if n_union else 1.0,
        within_1=float(np.mean(d <= 1)) if n_both else 1.0,
        within_2=float(np.mean(d <= 2)) if n_both else 1.0,
        max_error=int(d.max()) if n_both else 0,
        max_error_float=float(fdiff[both].max()) if n_both else 0.0,
        over_8=int(over.sum()),
        over_8_outside=int((over & ~exempt).sum()),
        exempt=int((exempt & both).sum()),
    )


# ---------------------------------------------------------------------------
# Pictures


def _paeth_filtered(rows: np.ndarray, bpp: int) -> np.ndarray:
    """PNG filter type 4 (Paeth) of every row of `rows` (H x W*bpp bytes),
    each row prefixed by its filter byte."""
    raw = rows.astype(np.int16)
    a = np.zeros_like(raw)
    a[:, bpp:] = raw[:, :-bpp]  # left
    b = np.zeros_like(raw)
    b[1:] = raw[:-1]  # up
    c = np.zeros_like(raw)
    c[1:, bpp:] = raw[:-1, :-bpp]  # up-left
    p = a + b - c
    pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
    predictor = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
    filtered = ((raw - predictor) % 256).astype(np.uint8)
    return np.concatenate([np.full((len(rows), 1), 4, dtype=np.uint8), filtered], axis=1)


def write_png(path: str | Path, image: np.ndarray, compact: bool = False) -> None:
    """Write an 8-bit H x W x 3 (RGB) or H x W x 4 (RGBA) picture, or a float
    one in [0, 1] (rounded), as PNG: signature, IHDR, one zlib IDAT, IEND.
    Rows are stored unfiltered, or with `compact` Paeth-filtered and
    compressed harder (smaller files, for pictures that are committed)."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = quantize(a).astype(np.uint8)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    h, w, channels = a.shape
    color_type = {3: 2, 4: 6}[channels]

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    flat = a.reshape(h, w * channels)
    if compact:
        rows = _paeth_filtered(flat, channels)
    else:
        rows = np.concatenate([np.zeros((h, 1), dtype=np.uint8), flat], axis=1)  # filter 0
    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows.tobytes(), 9 if compact else 6))
    png += chunk(b"IEND", b"")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_bytes(png)


def difference_image(
    ref: np.ndarray,
    ref_covered: np.ndarray,
    test: np.ndarray,
    test_covered: np.ndarray,
    exempt: np.ndarray | None = None,
    amplify: float = 32.0,
) -> np.ndarray:
    """An 8-bit RGB picture of |test - ref| (quantized, per channel) times
    `amplify` where both cover; magenta where only one covers; exempt pixels
    (discontinuities) shown dimmed blue where they agree within 8/255."""
    both = ref_covered & test_covered
    qd = np.abs(quantize(ref) - quantize(test))[..., :3].astype(np.float64)
    out = np.clip(qd * amplify, 0, 255)
    out[~both] = 0
    if exempt is not None:
        calm = both & exempt & (qd.max(axis=-1) <= OUTLIER_LIMIT) & (out.max(axis=-1) < 40)
        out[calm] = np.maximum(out[calm], [0, 0, 40])
    out[ref_covered ^ test_covered] = [255, 0, 255]
    return out.astype(np.uint8)


def _main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description="Compare two float RGBA .npy pictures (the conformance metrics).")
    parser.add_argument("ref")
    parser.add_argument("test")
    parser.add_argument("--ref-alpha", help="coverage of REF (alpha AOV .npy); default: REF's alpha channel")
    parser.add_argument("--test-alpha", help="coverage of TEST (alpha AOV .npy); default: TEST's alpha channel")
    parser.add_argument("--diff", help="write the amplified difference picture here (.png)")
    args = parser.parse_args(argv)
    ref = np.load(args.ref).astype(np.float32)
    test = np.load(args.test).astype(np.float32)

    def coverage(path, image):
        alpha = np.load(path) if path else image[..., 3]
        return np.asarray(alpha).reshape(image.shape[:2]) > 0.0

    ref_cov, test_cov = coverage(args.ref_alpha, ref), coverage(args.test_alpha, test)
    exempt = discontinuity_mask(ref_cov, other_covered=test_cov)
    m = compare(ref, ref_cov, test, test_cov, exempt)
    if args.diff:
        write_png(args.diff, difference_image(ref, ref_cov, test, test_cov, exempt))
    print(json.dumps({**asdict(m), "passed": m.passed, "failures": m.failures()}, indent=2))
    return 0 if m.passed else 1


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))

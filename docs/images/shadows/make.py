"""docs/images/shadows/shadows.png: shadows.toml rendered twice, left with
every `shadows = true` turned off (OpenGL's local illumination), right as
written, side by side with a white gap.

    python docs/images/shadows/make.py [--glint PATH]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT / "conformance"))
from compare import write_png  # noqa: E402


def render(glint: Path, scene: Path, out: Path) -> np.ndarray:
    subprocess.run([str(glint), "render", str(scene), "-o", str(out)], check=True)
    return np.load(out)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--glint", type=Path, default=ROOT / "target" / "release" / "glint")
    args = parser.parse_args()
    scene = HERE / "shadows.toml"
    with tempfile.TemporaryDirectory() as tmp:
        off = Path(tmp) / "off.toml"
        off.write_text(scene.read_text().replace("shadows = true", "shadows = false"))
        left = render(args.glint, off, Path(tmp) / "off.npy")
        right = render(args.glint, scene, Path(tmp) / "on.npy")
    gap = np.ones((left.shape[0], 8, 4), dtype=np.float32)
    # The .npy rows are top first, as the picture's; sRGB already encoded.
    write_png(HERE / "shadows.png", np.concatenate([left, gap, right], axis=1), compact=True)


if __name__ == "__main__":
    main()

"""docs/images/area/area.png: area.toml rendered twice, left with its rect
light replaced by a point light of the same power at its centre (hard
shadows), right as written (soft shadows), side by side with a white gap.

    python docs/images/area/make.py [--glint PATH]
"""

from __future__ import annotations

import argparse
import json
import math
import re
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


def point_light_version(text: str) -> str:
    """The rect light between the `# light:` and `# end of light` lines as a
    point light at its centre, of colour radiance x area / pi and inverse
    square attenuation (a Lambertian point straight below then gets the
    same irradiance from both, far from the light)."""
    block = re.search(r"(?ms)^# light:.*?^# end of light$", text)
    if block is None:
        raise SystemExit("area.toml: no `# light:` ... `# end of light` block")
    numbers = dict(re.findall(r"(?m)^(position|u|v|color) = (\[.*\])$", block.group(0)))
    position, u, v, color = (np.array(json.loads(numbers[k])) for k in ("position", "u", "v", "color"))
    area = float(np.linalg.norm(np.cross(u, v)))
    c = color * area / math.pi
    point = (
        "# light: a point light of the rect's power\n[[lights]]\ntype = \"point\"\n"
        f"position = {position.tolist()}\ncolor = {[round(float(x), 4) for x in c]}\n"
        "attenuation = [0.0, 0.0, 1.0]\nshadows = true\n# end of light"
    )
    return text[: block.start()] + point + text[block.end() :]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--glint", type=Path, default=ROOT / "target" / "release" / "glint")
    args = parser.parse_args()
    scene = HERE / "area.toml"
    with tempfile.TemporaryDirectory() as tmp:
        point = Path(tmp) / "point.toml"
        point.write_text(point_light_version(scene.read_text()))
        left = render(args.glint, point, Path(tmp) / "point.npy")
        right = render(args.glint, scene, Path(tmp) / "area.npy")
    gap = np.ones((left.shape[0], 8, 4), dtype=np.float32)
    # The .npy rows are top first, as the picture's; sRGB already encoded.
    write_png(HERE / "area.png", np.concatenate([left, gap, right], axis=1), compact=True)


if __name__ == "__main__":
    main()

"""The examples in examples/python run and say what they should."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def run(name, *args, cwd):
    result = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd, check=True,
                            capture_output=True, text=True)
    return result.stdout


def test_quickstart(tmp_path):
    out = run("quickstart.py", "-o", "q.png", cwd=tmp_path)
    assert "wrote q.png (640x480" in out and (tmp_path / "q.png").exists()


def test_dataset(tmp_path):
    out = run("dataset.py", "--views", "3", "--width", "64", "--height", "48", "--out", "d", cwd=tmp_path)
    assert "wrote 3 views" in out
    cameras = np.load(tmp_path / "d" / "cameras.npz")
    assert cameras["K"].shape == (3, 3, 3) and cameras["view"].shape == (3, 4, 4)
    assert np.load(tmp_path / "d" / "view_002_depth.npy").shape == (48, 64)


def test_opencv_camera(tmp_path):
    out = run("opencv_camera.py", cwd=tmp_path)
    u, v = map(float, re.search(r"\(u, v\) = \(([-\d.]+), ([-\d.]+)\)", out).groups())
    x, y = map(float, re.search(r"around pixel \(([-\d.]+), ([-\d.]+)\)", out).groups())
    assert abs(u - x) < 0.5 and abs(v - y) < 0.5


def test_threads(tmp_path):
    out = run("threads.py", "--threads", "4", "--views", "4", cwd=tmp_path)
    assert "identical pixels" in out

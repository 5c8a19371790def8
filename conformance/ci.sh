#!/usr/bin/env bash
# CI for the conformance suite, from a clean machine: installs Mesa's
# software OpenGL and the pinned Python packages (install.sh), tests the
# suite's own machinery, validates the reference against float64 NumPy
# (check_shader.py), builds the CLI, compares glint with Mesa on
# the CI third of the scenes (those marked `# ci`: every interpolation and
# every light type), then with Mitsuba 3 on every scene of mitsuba_scenes/
# (mitsuba_suite.py; a scene glint cannot read yet is printed as SKIP and
# does not fail). Exit status 0 only when all of it passes.
#
#   bash conformance/ci.sh            # the CI subset
#   bash conformance/ci.sh --all      # every scene (python conformance/run.py)
#
# The CLI is the dev build (target/debug/glint, the one the test suite has
# just built: a second, release build would double CI's compile time). Its
# pictures are the release build's bit for bit: every operation is an IEEE
# one that no optimization level changes (Rust contracts no multiply-add
# and has no fast-math), and scripts/same_pictures.py compares builds.
# GLINT=PATH uses that binary instead (a release build, say); PYTHON
# selects the interpreter (default python3, >= 3.11).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

python="${PYTHON:-python3}"
subset=(--subset ci)
if [[ "${1:-}" == "--all" ]]; then
    subset=()
elif [[ $# -gt 0 ]]; then
    echo "usage: bash conformance/ci.sh [--all]" >&2
    exit 2
fi

echo "== conformance: install (Mesa llvmpipe, EGL/OSMesa, Python packages with Mitsuba 3)"
PYTHON="$python" bash conformance/install.sh

echo "== conformance: unit tests of the suite"
"$python" -m unittest discover -s conformance -p 'test_*.py'

echo "== conformance: the reference against float64 (check_shader.py)"
"$python" conformance/check_shader.py

glint="${GLINT:-}"
if [[ -z "$glint" ]]; then
    echo "== conformance: cargo build -p glint-cli"
    cargo build --quiet -p glint-cli
    glint="target/debug/glint"
fi

echo "== conformance: glint against Mesa (run.py ${subset[*]:-all scenes})"
"$python" conformance/run.py "${subset[@]}" --glint "$glint"

echo "== conformance: glint against Mitsuba 3 (mitsuba_suite.py, every scene of mitsuba_scenes/)"
"$python" conformance/mitsuba_suite.py --glint "$glint"

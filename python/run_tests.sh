#!/usr/bin/env bash
# Build the glint Python package into a virtual environment under target/
# and run its pytest suite. Fast when nothing changed: the venv and its
# packages are kept, cargo rebuilds only what changed, and the pure-Python
# files are installed in place (editable), so edits need no reinstall.
#
#   bash python/run_tests.sh            # dev build (what CI runs)
#   bash python/run_tests.sh --release  # optimized build
#   bash python/run_tests.sh -- -k camera -x   # arguments after -- go to pytest
set -euo pipefail
cd "$(dirname "$0")/.."

profile=dev
pytest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --release) profile=release; shift ;;
    --) shift; pytest_args=("$@"); break ;;
    *) pytest_args+=("$1"); shift ;;
  esac
done

python=${PYTHON:-python3}
venv=target/python-venv
stamp="$venv/.glint-deps-3"
if [ ! -x "$venv/bin/python" ]; then
  echo "== creating $venv"
  "$python" -m venv "$venv"
fi
if [ ! -f "$stamp" ]; then
  echo "== installing build and test dependencies into $venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet "maturin>=1.9.4,<2" "numpy>=1.21" pytest trimesh plyfile numpy-stl pygltflib
  touch "$stamp"
fi

echo "== maturin develop ($profile)"
if [ "$profile" = release ]; then
  flags=(--release)
  cli=target/release/glint
else
  flags=()
  cli=target/debug/glint
fi
log="$venv/maturin-develop.log"
if ! VIRTUAL_ENV="$PWD/$venv" PATH="$PWD/$venv/bin:$PATH" \
  "$venv/bin/maturin" develop ${flags[@]+"${flags[@]}"} > "$log" 2>&1; then
  cat "$log" >&2
  echo "maturin develop failed (log: $log)" >&2
  exit 1
fi

# The CLI-equivalence tests compare against the glint binary of the same
# profile.
if [ "$profile" = release ]; then
  cargo build --quiet --release -p glint-cli
else
  cargo build --quiet -p glint-cli
fi

echo "== pytest python/tests"
# -rs: a skipped test prints its reason.
GLINT_CLI="$PWD/$cli" "$venv/bin/python" -m pytest -q -rs python/tests ${pytest_args[@]+"${pytest_args[@]}"}

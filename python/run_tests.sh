#!/usr/bin/env bash
# Build the glint Python module and run its pytest suite in a virtual
# environment under target/. Fast when nothing changed: the venv and its
# packages are kept, cargo rebuilds only what changed, and the package is
# imported from python/ in place (the compiled module copied beside its
# pure-Python files, as an editable install puts it), so edits need no
# reinstall. Wheels are maturin's (pyproject.toml); the tests need none.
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
stamp="$venv/.glint-deps-6"
if [ ! -x "$venv/bin/python" ]; then
  echo "== creating $venv"
  "$python" -m venv "$venv"
fi
if [ ! -f "$stamp" ]; then
  echo "== installing test dependencies into $venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet "numpy>=1.21" pytest trimesh plyfile numpy-stl pygltflib tqdm "dask[distributed]"
  touch "$stamp"
fi

# The dev build is the one scripts/test.sh has made for the Rust tests,
# with their feature set (--workspace with the tests: building the module
# alone would compile glint again with other dependency features); the
# CLI-equivalence tests compare against the glint binary of the same build.
if [ "$profile" = release ]; then
  echo "== cargo build --release (the Python module and the CLI)"
  cargo build --release --workspace --lib --bins --quiet
  out=target/release
else
  echo "== cargo build (the Python module and the CLI, with the tests' features)"
  cargo build --workspace --lib --bins --tests --quiet
  out=target/debug
fi
# Replace the module in one step (never a half-copied file), dropping any
# other build's (maturin's would be named for one CPython version).
rm -f python/glint/_glint.*.so
cp "$out/lib_glint.so" python/glint/.tmp_glint.abi3.so
mv python/glint/.tmp_glint.abi3.so python/glint/_glint.abi3.so

echo "== pytest python/tests"
# -rs: a skipped test prints its reason.
PYTHONPATH="$PWD/python${PYTHONPATH:+:$PYTHONPATH}" GLINT_CLI="$PWD/$out/glint" \
  "$venv/bin/python" -m pytest -q -rs python/tests ${pytest_args[@]+"${pytest_args[@]}"}

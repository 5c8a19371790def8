#!/usr/bin/env bash
# Every check glint has, in the order a contributor wants them to fail:
# formatting, lints, then all tests (unit, integration, doc, CLI), the
# Python package's tests, and the conformance suites against Mesa and Mitsuba 3. Exit
# status 0 and the closing line "all checks passed" only when every one of
# them ran and passed; a suite that cannot run fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --workspace --all-targets --quiet -- -D warnings

echo "== cargo test"
cargo test --workspace --quiet

if [ "$(uname -m)" = x86_64 ]; then
  # One binary runs on every x86-64 CPU: the pipeline picks AVX2 + FMA at
  # run time where the CPU has them, else the SSE2 baseline, where each
  # fused multiply-add is the exact emulation of crates/glint/src/wide/fma.rs
  # (ARCHITECTURE.md, "One binary for every x86-64 CPU"). The tests above
  # ran the path this machine picks; the library's and the CLI's tests once
  # more with the baseline forced (the same build, no second target
  # directory), where the pictures must not change.
  echo "== cargo test -p glint -p glint-cli, the baseline path forced (GLINT_CPU=baseline)"
  GLINT_CPU=baseline cargo test -p glint -p glint-cli --quiet
fi

echo "== python package (pytest)"
bash python/run_tests.sh

echo "== conformance: glint against Mesa llvmpipe (the CI subset; --all: bash conformance/ci.sh --all) and Mitsuba 3"
if [ "$(id -u)" = 0 ] || python3 -c "import OpenGL, numpy, mitsuba" 2>/dev/null; then
  bash conformance/ci.sh
else
  # Everything else passed, but glint was not compared with OpenGL: that is
  # not "all checks passed", so say so and fail.
  echo "NOT all checks passed: the conformance suite could not run (conformance/install.sh needs root once," \
    "for apt: Mesa's llvmpipe; run it, then this again)" >&2
  exit 1
fi

echo "all checks passed"

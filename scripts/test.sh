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

# One build of everything the checks below run, with one feature set: the
# test binaries, the CLI and the Python module. Building a single package
# (`cargo build -p glint-cli`, maturin's `-p glint-py`) resolves the
# dependencies' features without the dev-dependencies' (serde's `alloc`,
# for one), and so compiles glint once more for each: keep to --workspace
# with the tests.
echo "== cargo build --workspace --lib --bins --tests"
cargo build --workspace --lib --bins --tests --quiet

echo "== cargo test"
cargo test --workspace --quiet

if [ "$(uname -m)" = x86_64 ]; then
  # One binary runs on every x86-64 CPU: the pipeline picks AVX2 + FMA at
  # run time where the CPU has them, else the SSE2 baseline, where each
  # fused multiply-add is the exact emulation of crates/glint/src/wide/fma.rs
  # (ARCHITECTURE.md, "One binary for every x86-64 CPU"). The tests above
  # ran the path this machine picks; the library's and the CLI's tests once
  # more with the baseline forced (the same build, no second target
  # directory; --workspace, so the same feature set; not the doc tests,
  # which rustdoc would compile again), where the pictures must not change.
  echo "== cargo test --lib --bins --tests, the baseline path forced (GLINT_CPU=baseline)"
  GLINT_CPU=baseline cargo test --workspace --lib --bins --tests --quiet
fi

echo "== python package (pytest)"
bash python/run_tests.sh

echo "== conformance: glint against Mesa llvmpipe (the CI subset; --all: bash conformance/ci.sh --all) and Mitsuba 3"
if [ "$(id -u)" = 0 ] || python3 -c "import OpenGL, numpy, mitsuba" 2>/dev/null; then
  # The CLI the tests ran (the dev build; conformance/ci.sh says why it
  # renders the release build's bits).
  GLINT=target/debug/glint bash conformance/ci.sh
else
  # Everything else passed, but glint was not compared with OpenGL: that is
  # not "all checks passed", so say so and fail.
  echo "NOT all checks passed: the conformance suite could not run (conformance/install.sh needs root once," \
    "for apt: Mesa's llvmpipe; run it, then this again)" >&2
  exit 1
fi

echo "all checks passed"

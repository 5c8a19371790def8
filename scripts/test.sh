#!/usr/bin/env bash
# Every check glint has, in the order a contributor wants them to fail:
# formatting, lints, then all tests (unit, integration, doc, CLI), the
# Python package's tests, and the conformance suite against Mesa.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy --all-targets -- -D warnings"
cargo clippy --workspace --all-targets --quiet -- -D warnings

echo "== cargo test"
cargo test --workspace --quiet

echo "== python package (pytest)"
bash python/run_tests.sh

echo "all checks passed"

#!/usr/bin/env bash
# Builds everything and runs the default test suite: every test but those
# labelled "slow" (refined evaluations that hold the validation rows of
# docs/validation.md, a few minutes). `bash scripts/test.sh slow` runs the
# slow ones after the default ones (CI does). The label is matched exactly:
# "-LE slow" would also match "sanitizer_slow", which only the sanitizer run
# leaves out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" -LE '^slow$'
if [ "${1:-}" = slow ]; then
  ctest --test-dir build --output-on-failure -j"$(nproc)" -L '^slow$'
fi

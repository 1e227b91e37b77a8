#!/usr/bin/env bash
# Builds everything and runs the default test suite (tests labelled "slow"
# are left out; run them with: ctest --test-dir build -L '^slow$'). The
# label is matched exactly: "-LE slow" also matched "sanitizer_slow" and so
# left out the TEHD and command-line study tests that only the sanitizer run
# should skip.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" -LE '^slow$'

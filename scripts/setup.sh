#!/usr/bin/env bash
# Installs egmopt's Debian 12 packages (only if one is missing), then configures
# and builds a Release build in ./build. Safe to run again: quick when done.
# EGM_WERROR=ON (set by .ci/run) makes warnings in our own code errors.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install_packages.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DEGM_WERROR="${EGM_WERROR:-OFF}" >/dev/null
cmake --build build -j"$(nproc)"

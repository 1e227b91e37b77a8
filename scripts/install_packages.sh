#!/usr/bin/env bash
# Installs egmopt's Debian 12 packages, plus any named on the command line
# (scripts/quality.sh adds clang), that are not installed yet (apt-get, as
# root or through sudo); does nothing when all are.
set -euo pipefail

PACKAGES=(cmake g++ make pkg-config
  libeigen3-dev libsuitesparse-dev libnlopt-dev libnlopt-cxx-dev coinor-libipopt-dev
  libtbb-dev libcli11-dev libgtest-dev libbenchmark-dev
  libtomlplusplus-dev nlohmann-json3-dev libpng-dev libboost-dev "$@")

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

#!/usr/bin/env bash
# Sets genu up on a fresh Debian 12 machine: installs every package it needs, configures and
# builds the release tree in build/, then runs the main job on the embedded defaults.
#   ./setup.sh            install, build, run
#   ./setup.sh --no-run   install and build only
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(
  build-essential cmake ninja-build git pkg-config clang-format
  libeigen3-dev libtbb-dev libhdf5-dev libceres-dev libnlopt-cxx-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev libtinyxml2-dev libopenmpi-dev openmpi-bin
  python3 python3-sympy python3-numpy python3-h5py python3-pandas gnuplot-nox
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"

if [ "${1:-}" != "--no-run" ]; then
  # The main job: the embedded default (reference subject, PCR implant, deep knee bend).
  # A run that ends abnormally (exit 1) is still a result: its status and reason are in the
  # file. Only bad input (2) or a crash fails the setup.
  mkdir -p out
  rc=0
  ./build/genu simulate -o out/default_dkb.h5 || rc=$?
  if [ "$rc" -gt 1 ]; then exit "$rc"; fi
  ./build/genu report out/default_dkb.h5 -o out/default_dkb_report
  echo "setup: the default run is in out/default_dkb.h5 (build/genu outcomes out/default_dkb.h5);"
  echo "       its report is out/default_dkb_report/index.html"
fi

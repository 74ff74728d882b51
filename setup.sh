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
  nodejs chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm: Debian's package, unless the installed nodejs brings its own (NodeSource's does, and
# conflicts with Debian's npm).
command -v npm > /dev/null || missing+=(npm)
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The viewer's bundle (three.js, uPlot; esbuild and puppeteer-core for its build and browser
# test) from the npm registry, pinned by viewer/package-lock.json, built into viewer/dist before
# CMake runs so that genu embeds it (docs/viewer.md). Without it genu still builds, and
# `genu view` says how to build the bundle.
if (cd viewer && npm ci --no-audit --no-fund --loglevel=error && npm run --silent build); then
  echo "setup: the viewer bundle is in viewer/dist"
else
  echo "setup: the viewer bundle could not be built (npm); genu builds without it and" \
       "genu view says how to build it"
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
  if ./build/genu view out/default_dkb.h5 -o out/default_dkb_view > /dev/null; then
    echo "       and its browser page out/default_dkb_view/index.html (genu view)"
  fi
fi

#!/bin/sh
# Installs the Debian 12 packages dgkit builds and tests with. Idempotent: installs only what
# is missing (a few seconds when everything is there). Run as root.
# clang-format-14: the lint.clang_format test; pandoc: man pages from docs/*.md; man-db, bash-completion: their tests; dpkg-dev and file:
# `cpack -G DEB` (dpkg-shlibdeps).
set -eu
PKGS="cmake g++ make pkg-config ccache
libeigen3-dev libgeographiclib-dev nlohmann-json3-dev libssl-dev zlib1g-dev
libopencv-dev libtbb-dev libcli11-dev libcairo2-dev chromium
libosmium2-dev libprotozero-dev libcgal-dev libembree-dev libexpat1-dev libbz2-dev liblz4-dev
libpcl-dev
libgmp-dev libmpfr-dev libboost-dev
libgtest-dev libbenchmark-dev python3-pandas python3-opencv
clang-14 libclang-rt-14-dev clang-format-14
libtorch-dev libgloo-dev libopenblas0-openmp python3-torch
pybind11-dev python3-dev python3-numpy python3-pytest
libpugixml-dev libproj-dev libzstd-dev libdeflate-dev libprotobuf-dev protobuf-compiler
libavformat-dev libavcodec-dev libavutil-dev libswscale-dev
pandoc man-db bash-completion dpkg-dev file"

# Node.js and npm for the JavaScript side of the tests (the machine's own when it has them).
command -v node >/dev/null 2>&1 || PKGS="$PKGS nodejs"
command -v npm >/dev/null 2>&1 || PKGS="$PKGS npm"
ROOT=$(cd "$(dirname "$0")/.." && pwd)

# tests/js: the independent readers and the browser driver of the tests (@mcap/core,
# @foxglove/schemas, protobufjs, fzstd, playwright-core), pinned by its package-lock.json.
npm_packages() {
  if [ -f "$ROOT/tests/js/node_modules/.package-lock.json" ] &&
     cmp -s "$ROOT/tests/js/package-lock.json" "$ROOT/tests/js/node_modules/.dgkit-lock"; then
    return 0
  fi
  echo "install-deps: npm ci in tests/js"
  (cd "$ROOT/tests/js" && npm ci --no-audit --no-fund --loglevel=error) &&
    cp "$ROOT/tests/js/package-lock.json" "$ROOT/tests/js/node_modules/.dgkit-lock"
}

missing=""
for p in $PKGS; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
if [ -z "$missing" ]; then
  echo "install-deps: all $(echo $PKGS | wc -w) packages present"
  npm_packages
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "install-deps: missing:$missing; run as root" >&2; exit 1
  fi
else
  SUDO=""
fi
echo "install-deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
# Try without refreshing the package lists first (fast on a machine that has them).
if ! $SUDO apt-get install -y -q --no-install-recommends $missing; then
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends $missing
fi
npm_packages

#!/bin/sh
# CI hook: builds the libFuzzer targets with clang (build/fuzz) and runs each briefly on its
# seed corpus, with a fixed seed on a fresh work folder (repeatable; nothing is written into
# the source tree: new inputs go to $FUZZ_WORK). Exits non-zero on a build failure or a finding.
#   scripts/fuzz-ci.sh [SECONDS]   (default 20 per target)
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SECS=${1:-20}
BUILD=${FUZZ_BUILD:-$ROOT/build/fuzz}
WORK=${FUZZ_WORK:-$BUILD/ci-work}
CC=${CC_FUZZ:-clang-14} CXX=${CXX_FUZZ:-clang++-14} cmake -S "$ROOT" -B "$BUILD" \
  -DDGKIT_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDGKIT_BUILD_TESTS=OFF -DDGKIT_BUILD_BENCH=OFF
cmake --build "$BUILD" --target dgkit_fuzz -j"${FUZZ_JOBS:-$(nproc)}"
rm -rf "$WORK"
FUZZ_BUILD=$BUILD FUZZ_WORK=$WORK FUZZ_SEED=${FUZZ_SEED:-1} exec "$ROOT/scripts/fuzz.sh" all "$SECS"

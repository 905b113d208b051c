#!/bin/sh
# CI hook (#17 item 4): dgkit without its heaviest dependencies. Configures build/nodeps (the
# `nodeps` preset: DGKIT_WITH_TORCH, _CGAL and _EMBREE OFF, no benchmarks) with LibTorch, CGAL and
# Embree made unfindable (CMAKE_DISABLE_FIND_PACKAGE_*: a find_package of one of them outside its
# option fails configure), checks that the cache names none of them, builds core, convert, align,
# map, align_map (PCL: `dgalign map` needs the road graph, not the rasteriser), metrics,
# dgconvert, dgalign, dgeval, and runs their tests (unit, command-line, completion, install +
# downstream project). Prints its time. Same compiler flags as the release preset, so
# after a release build ccache serves most objects.
#   scripts/nodeps-ci.sh
set -eu
cd "$(dirname "$0")/.."
build=build/nodeps
jobs=$(nproc 2>/dev/null || echo 2)
t0=$(date +%s)
mkdir -p build
# --fresh: a new cache each time, so the unused-variable list below is this configure's.
cmake --preset nodeps --fresh -DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_CGAL=ON -DCMAKE_DISABLE_FIND_PACKAGE_embree=ON > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
grep '^-- dgkit:' "$build.configure.log"
# CMake lists a -D variable nobody read: find_package(X) reads CMAKE_DISABLE_FIND_PACKAGE_X, so
# each of the three must be in that list.
for p in Torch CGAL embree; do
  grep -q "^    CMAKE_DISABLE_FIND_PACKAGE_$p\$" "$build.configure.log" ||
    { echo "nodeps-ci: configure called find_package($p)" >&2; exit 1; }
done
# (VTK_DIR is set by PCLConfig.cmake itself, a path it never loads: configure disables VTK.)
if grep -E '^(Torch|CGAL|embree|Caffe2)_DIR:' "$build/CMakeCache.txt"; then
  echo "nodeps-ci: configure looked for a package it must not need (above)" >&2
  exit 1
fi
cmake --build "$build" -j"$jobs"
for t in dgtrain dgraster dgsynth; do
  [ ! -e "$build/tools/$t" ] || { echo "nodeps-ci: $build/tools/$t was built" >&2; exit 1; }
done
"$build/tools/dgalign" map --help > /dev/null || { echo "nodeps-ci: dgalign map was not built" >&2; exit 1; }
# Everything but the .deb (package.deb runs in the full build).
(cd "$build" && ctest -j"$jobs" --output-on-failure -E '^package\.')
echo "nodeps-ci: configure, build and tests in $(($(date +%s) - t0)) s"

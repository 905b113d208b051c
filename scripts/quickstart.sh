#!/bin/sh
# The README's two commands:
#   scripts/quickstart.sh demo   install what is missing, build, convert the bundled KITTI
#                                sample, validate it and print the constant-velocity ADE table
#   scripts/quickstart.sh test   install what is missing, build, run the whole test suite
set -eu
cd "$(dirname "$0")/.."
mode=${1:-demo}
case "$mode" in demo|test) ;; *) echo "usage: $0 demo|test" >&2; exit 2 ;; esac

scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j"$jobs"

if [ "$mode" = test ]; then
  ctest --preset release -j"$jobs"
  exit 0
fi

bin=build/release/tools
out=out/demo
mkdir -p "$out"
rm -rf "$out/kitti"
echo "== dgconvert kitti (real OXTS packets, synthetic images: samples/kitti/README.md)"
$bin/dgconvert kitti samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o "$out/kitti"
$bin/dgconvert validate "$out/kitti"
echo "== dgconvert info"
$bin/dgconvert info "$out/kitti"
echo "== dgeval --ade, constant-velocity baseline"
$bin/dgeval predict --baseline cv --dataset "$out/kitti" -o "$out/cv_kitti.csv"
$bin/dgeval --ade --dataset "$out/kitti" --pred "$out/cv_kitti.csv" --by env

echo "== the other two sources (synthetic samples) and a cross-domain table"
rm -rf "$out/robotcar" "$out/carla"
$bin/dgconvert robotcar samples/robotcar/2014-12-09-13-21-02 -o "$out/robotcar" --env robotcar
$bin/dgconvert carla samples/carla/Town01_route0 -o "$out/carla" --env carla
for d in robotcar carla; do
  $bin/dgeval predict --baseline cv --dataset "$out/$d" -o "$out/cv_$d.csv" >/dev/null
done
$bin/dgeval compare CV,"$out/kitti","$out/cv_kitti.csv" CV,"$out/robotcar","$out/cv_robotcar.csv" \
  CV,"$out/carla","$out/cv_carla.csv" --bootstrap 200

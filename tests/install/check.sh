#!/bin/sh
# Checks of the installed dgkit (tests/install.cmake), one per ctest entry:
#   check.sh STEP PREFIX WORK SRC [BUILD]
# PREFIX holds `cmake --install BUILD --prefix PREFIX` (the install.prefix fixture); WORK is a
# fresh folder of this step. Every step prints what it compared; any mismatch exits non-zero.
set -eu
step=$1 prefix=$2 work=$3 src=$4 build=${5:-}
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

case $step in
downstream)
  # A dataset made by the installed dgconvert, read by a project built against the installed
  # package (tests/downstream: find_package(dgkit COMPONENTS core metrics)); its constant-
  # velocity ADE/FDE must equal the installed dgeval's.
  "$prefix/bin/dgconvert" kitti "$src/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync" -o ds >/dev/null
  cmake -S "$src/tests/downstream" -B build -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
    ${CXX_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CXX_LAUNCHER} >configure.log 2>&1 ||
    { cat configure.log; fail "configuring the downstream project"; }
  found=$(sed -n 's/^dgkit_DIR:PATH=//p' build/CMakeCache.txt)
  case $found in "$prefix"/*) ;; *) fail "downstream found dgkit in '$found', not under $prefix" ;; esac
  cmake --build build >build.log 2>&1 || { cat build.log; fail "building the downstream project"; }
  out=$(build/cv_ade ds)
  echo "$out"
  csv=$("$prefix/bin/dgeval" --ade --dataset ds --baseline cv --format csv | sed -n 's/^all,\([^,]*\),\([^,]*\),.*/\1 \2/p')
  [ -n "$csv" ] || fail "no 'all' row from dgeval"
  set -- $csv
  case $out in
    *"1 sequences, 154 frames; cv ade $1 fde $2 scored "[1-9]*) echo "same as dgeval: ade $1 fde $2" ;;
    *) fail "downstream printed '$out', dgeval says ade $1 fde $2 (154 frames expected)" ;;
  esac
  ;;
robotcar-models)
  # The installed dgconvert finds the RobotCar SDK models in PREFIX/share/dgkit, without --models.
  "$prefix/bin/dgconvert" robotcar "$src/samples/robotcar/2014-12-09-13-21-02" -o rc >/dev/null
  grep -q "\"models\": *\"$prefix/share/dgkit/robotcar/models\"" rc/dataset.json ||
    fail "rc/dataset.json does not name $prefix/share/dgkit/robotcar/models: $(grep -o '"models": *"[^"]*"' rc/dataset.json)"
  "$prefix/bin/dgconvert" validate rc >/dev/null
  # --models still overrides it.
  cp -r "$src/convert/data/robotcar/models" mine
  "$prefix/bin/dgconvert" robotcar "$src/samples/robotcar/2014-12-09-13-21-02" --models mine -o rc2 >/dev/null
  grep -q '"models": *"mine"' rc2/dataset.json || fail "--models mine not recorded in rc2/dataset.json"
  echo "models from $prefix/share/dgkit/robotcar/models; --models overrides"
  ;;
man)
  # `man TOOL` reads the installed page of every installed tool.
  for exe in "$prefix"/bin/dg*; do
    t=${exe##*/}
    page=$(MANPATH="$prefix/share/man" MANWIDTH=100 man -P cat "$t" 2>/dev/null) || fail "man $t"
    printf '%s\n' "$page" | grep -q "^NAME" || fail "man $t: no NAME section"
    printf '%s\n' "$page" | grep -q "^SYNOPSIS" || fail "man $t: no SYNOPSIS section"
    printf '%s\n' "$page" | grep -q "^ *$t" || fail "man $t: the page does not name $t"
    printf '%s\n' "$page" | sed -n 1p | grep -q "^$t(1) " || fail "man $t: header '$(printf '%s\n' "$page" | sed -n 1p)'"
    echo "man $t: $(printf '%s\n' "$page" | sed -n '1p' | tr -s ' ')"
  done
  ;;
completion)
  # bash-completion's loader finds each installed tool's completion (XDG_DATA_DIRS/share) and
  # it completes the tool's subcommands.
  for exe in "$prefix"/bin/dg*; do
    t=${exe##*/}
    bash -c '
      . /usr/share/bash-completion/bash_completion || exit 1
      XDG_DATA_DIRS=$2/share BASH_COMPLETION_USER_DIR=/nonexistent
      __load_completion "$1" || { echo "no completion found for $1" >&2; exit 1; }
      complete -p "$1"
      fn=$(complete -p "$1" | sed -n "s/.*-F \([^ ]*\) .*/\1/p")
      COMP_WORDS=("$1" "--h"); COMP_CWORD=1; COMPREPLY=()
      "$fn"
      [[ " ${COMPREPLY[*]} " == *" --help "* ]] || { echo "$1 --h<TAB>: ${COMPREPLY[*]}" >&2; exit 1; }
      shopt -s extdebug
      src=$(declare -F "$fn" | cut -d" " -f3-)
      [[ $src == "$2/share/bash-completion/completions/$1" ]] || { echo "$1: completion loaded from $src" >&2; exit 1; }
    ' sh "$t" "$prefix" || fail "completion of $t"
  done
  ;;
deb)
  # cpack -G DEB from the build folder: the packages, their declared dependencies and contents.
  cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work" >cpack.log 2>&1 || { cat cpack.log; fail cpack; }
  tools=$(ls dgkit_*.deb) dev=$(ls libdgkit-dev_*.deb)
  dpkg-deb -I "$tools" > tools.info
  dpkg-deb -c "$tools" > tools.list
  dpkg-deb -I "$dev" > dev.info
  dpkg-deb -c "$dev" > dev.list
  grep -q '^ Depends: .*libopencv-imgcodecs' tools.info || fail "$tools: no OpenCV in Depends: $(grep Depends tools.info)"
  grep -q '^ Depends: .*libc6' tools.info || fail "$tools: no libc6 in Depends"
  for f in usr/bin/dgconvert usr/bin/dgeval usr/bin/dgalign usr/share/man/man1/dgconvert.1 \
           usr/share/bash-completion/completions/dgconvert usr/share/dgkit/robotcar/models/stereo_narrow_left.txt; do
    grep -q " \./$f\$" tools.list || fail "$tools has no /$f"
  done
  grep -q '^ Depends: dgkit (= [0-9.]*-1), .*libeigen3-dev' dev.info || fail "$dev: Depends: $(grep Depends dev.info)"
  for f in include/dgkit/core/dataset.hpp include/dgkit/core/version.hpp cmake/dgkit/dgkitConfig.cmake \
           cmake/dgkit/dgkitConfigVersion.cmake cmake/dgkit/dgkit-core-targets.cmake libdgkit_core.a; do
    grep -q "/$f\$" dev.list || fail "$dev has no $f"
  done
  # python3-dgkit, when the build has the Python module (PYDEB=1: tests/install.cmake): unpacked
  # into a scratch root, Debian's python3 imports the package from there, not from the build.
  py=""
  if [ "${PYDEB:-0}" = 1 ]; then
    py=$(ls python3-dgkit_*.deb) || fail "no python3-dgkit package"
    dpkg-deb -I "$py" > py.info
    grep -q '^ Depends: .*python3-numpy' py.info || fail "$py: Depends: $(grep Depends py.info)"
    grep -q '^ Depends: .*libopencv-imgcodecs' py.info || fail "$py: no OpenCV in Depends (dpkg-shlibdeps)"
    dpkg-deb -x "$py" root
    site="$work/root/usr/lib/python3/dist-packages"
    ls "$site"/dgkit/_dgkit*.so > /dev/null 2>&1 || fail "$py has no usr/lib/python3/dist-packages/dgkit/_dgkit*.so"
    (cd / && env -u PYTHONPATH PYTHONPATH="$site" /usr/bin/python3 -c "
import dgkit, dgkit.raster, dgkit.torch, dgkit.viewer
assert dgkit.__file__.startswith('$site/'), dgkit.__file__
assert 'validates' in dgkit.open_dataset.__doc__
print('$py: python3 imports dgkit', dgkit.__version__, 'from the package')") || fail "import dgkit from $py"
  fi
  # The packages resolve against this system's package database (nothing is installed).
  apt-get install -s -q "./$tools" "./$dev" ${py:+"./$py"} > apt.log 2>&1 || { cat apt.log; fail "apt-get install -s"; }
  grep -q "^Inst dgkit " apt.log || fail "apt-get -s would not install dgkit: $(cat apt.log)"
  [ -z "$py" ] || grep -q "^Inst python3-dgkit " apt.log || fail "apt-get -s would not install python3-dgkit"
  grep "Depends" tools.info dev.info ${py:+py.info}
  echo "$tools: $(wc -l < tools.list) entries; $dev: $(wc -l < dev.list) entries; apt-get -s resolves ${py:+$py and }both"
  ;;
*) echo "check.sh: unknown step $step" >&2; exit 2 ;;
esac

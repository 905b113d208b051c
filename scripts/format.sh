#!/bin/sh
# Formats the tree's C++ with .clang-format (clang-format 14, Debian 12's package clang-format-14:
# another version formats some constructs differently).
#   scripts/format.sh           rewrite every source file in place
#   scripts/format.sh --check   change nothing; list the files that differ, exit 1 if any do
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CF=${CLANG_FORMAT:-clang-format-14}
command -v "$CF" >/dev/null 2>&1 || { echo "format: $CF not found (apt-get install clang-format-14)" >&2; exit 2; }
mode=${1:-apply}
case $mode in apply|--check) ;; *) echo "usage: scripts/format.sh [--check]" >&2; exit 2 ;; esac
cd "$ROOT"
list=$(find core convert align map rasterize sample synth train metrics view tools python bench fuzz tests \
  -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) | LC_ALL=C sort)
bad=0
for f in $list; do
  if [ "$mode" = apply ]; then
    "$CF" -i --style=file "$f"
  elif ! "$CF" --style=file "$f" | cmp -s "$f" -; then
    echo "format: $f differs from .clang-format (run scripts/format.sh)"
    bad=1
  fi
done
exit $bad

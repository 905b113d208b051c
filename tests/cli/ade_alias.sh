#!/bin/sh
# ade_alias.sh DGEVAL ARGS...: runs `DGEVAL ade ARGS...` and its alias `DGEVAL --ade ARGS...` in
# the current folder and compares their exit codes, stdout and stderr byte for byte (with -o, the
# file written too). Prints "same: exit N, B bytes of stdout, E of stderr"; a difference exits 1.
set -u
exe=$1
shift
out=
prev=
for a in "$@"; do
  if [ "$prev" = "-o" ] || [ "$prev" = "--output" ]; then out=$a; fi
  prev=$a
done
run() {  # run TAG MODE...: stdout, stderr and exit code into TAG.out, TAG.err, TAG.rc (and TAG.file)
  tag=$1
  shift
  [ -n "$out" ] && rm -f "$out"
  "$exe" "$@" > "$tag.out" 2> "$tag.err"
  echo $? > "$tag.rc"
  if [ -n "$out" ] && [ -f "$out" ]; then mv "$out" "$tag.file"; fi
}
run sub ade "$@"
run alias --ade "$@"
for part in rc out err file; do
  [ -e "sub.$part" ] || [ -e "alias.$part" ] || continue
  cmp -s "sub.$part" "alias.$part" || { echo "ade and --ade differ in $part:" >&2; diff "sub.$part" "alias.$part" >&2; exit 1; }
done
[ -n "$out" ] && mv sub.file "$out"
echo "same: exit $(cat sub.rc), $(wc -c < sub.out) bytes of stdout, $(wc -c < sub.err) of stderr"

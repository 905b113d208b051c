#!/bin/sh
# Runs one broken-input case of tests/broken/<command>/<case>/ (see tests/broken/README.md) in
# the current (fresh) folder and checks the contract for bad input:
#   - the exit status is the case's `exit` file (default 1: bad data), never a crash or signal;
#   - stderr matches the ERE in `expect` (the file, the record and what was wrong), is one
#     "<tool>: error: ..." line, and holds no sanitizer, std::terminate or assertion report;
#   - nothing is written outside run/out (the command's -o), the inputs are unchanged, and no
#     temporary file (*.dgkit-tmp) is left anywhere.
# Layout: in/ = a copy of the case folder (inputs; `setup`, run there with sh, may derive more
# inputs from $SRC, the source tree), run/ = the command's working folder. `cmd` is one sh
# command line run in run/ with $BIN (the tools), $IN and $SRC set.
#   run_case.sh CASE_DIR BIN_DIR SRC_DIR
set -eu
case_dir=$1
BIN=$2
SRC=$3
name=$(basename "$(dirname "$case_dir")")/$(basename "$case_dir")
top=$(pwd)
rm -rf in run && cp -a "$case_dir" in && mkdir run
IN=$top/in
export BIN SRC IN
if [ -f in/setup ]; then (cd in && sh ./setup) || { echo "$name: setup failed" >&2; exit 1; }; fi

# Every path (with a symlink's target) and the checksum of every regular file, out/ left out.
snapshot() {
  (cd "$top" && {
    find in run -path run/out -prune -o -printf '%y %p -> %l\n'
    find in run -path run/out -prune -o -type f -exec cksum {} +
  } | LC_ALL=C sort)
}
before=$(snapshot)
expected_exit=1
[ -f in/exit ] && expected_exit=$(cat in/exit)
rc=0
(cd run && sh -c "$(cat "$IN/cmd")") >stdout.txt 2>stderr.txt || rc=$?
after=$(snapshot)

fail=""
[ "$rc" = "$expected_exit" ] || fail="${fail}exit status $rc, expected $expected_exit
"
if ! grep -Eq -- "$(cat in/expect)" stderr.txt; then
  fail="${fail}stderr does not match: $(cat in/expect)
"
fi
if grep -Eq 'AddressSanitizer|LeakSanitizer|runtime error:|terminate called|Assertion .* failed|Segmentation fault|internal error' stderr.txt; then
  fail="${fail}a crash or sanitizer report on stderr
"
fi
if [ "$(grep -c ': error: ' stderr.txt)" -ne 1 ]; then
  fail="${fail}expected one '<tool>: error: ' line on stderr
"
fi
if [ "$before" != "$after" ]; then
  fail="${fail}files changed outside run/out:
$(printf '%s\n' "$before" >b.txt && printf '%s\n' "$after" >a.txt && diff b.txt a.txt || true)
"
fi
tmp=$(find in run -name '*.dgkit-tmp' | head -n 3)
[ -z "$tmp" ] || fail="${fail}temporary files left: $tmp
"
if [ -n "$fail" ]; then
  printf '%s: %s--- stderr ---\n%s\n' "$name" "$fail" "$(cat stderr.txt)" >&2
  exit 1
fi
echo "$name: exit $rc: $(head -c 300 stderr.txt)"

#!/bin/sh
# Kill test: runs COMMAND once to completion (the reference), then, for each kill point f, starts
# it afresh, kills it with SIGKILL after f times the reference's wall time, and runs it again to
# completion (adding RERUN_ARG, e.g. --resume); finally one run killed at every point in turn on
# the same output before it completes. After every completed rerun the output must equal the
# reference (diff -r, or COMPARE) and hold no temporary file (*.dgkit-tmp). A kill of the first
# series that finds the run finished is retried at half the delay (up to 7 times, so that a
# machine faster than during the reference cannot make it miss). Fails unless at least half of
# the first series' kills hit a running process. The successive kills resume ever shorter runs
# and are not counted: a miss there is expected and still checked by the final comparison.
#   kill_rerun.sh [-t TEMPLATE] [-r RERUN_ARG [-w FILE]] [-c COMPARE] [-n COUNT | -f "FRACTIONS"] OUT -- COMMAND...
# Kill points: COUNT (default 5) fractions drawn uniformly from [0.02, 0.98) with the seed
# $DGKIT_KILL_SEED (default: from the clock), which every message prints so that a failing
# draw can be replayed; -f gives fixed fractions instead. TEMPLATE: a folder copied to OUT
# before each run (when COMMAND writes into its input, e.g. dgraster batch); without it OUT is
# removed. COMPARE: a shell command run with the reference and OUT as $1 and $2 (default
# diff -r). -w FILE: add RERUN_ARG only when OUT/FILE exists (dgtrain --resume needs last.pt:
# a kill before the first checkpoint is rerun afresh).
# Prints one summary line.
set -eu
template= rerun= when= compare= fractions= count=5
while getopts t:r:w:c:f:n: opt; do
  case $opt in
    t) template=$OPTARG ;;
    r) rerun=$OPTARG ;;
    w) when=$OPTARG ;;
    c) compare=$OPTARG ;;
    f) fractions=$OPTARG ;;
    n) count=$OPTARG ;;
    *) exit 2 ;;
  esac
done
seed=${DGKIT_KILL_SEED:-$(($(date +%s%N) % 2147483647))}
kind=fixed
if [ -z "$fractions" ]; then
  kind=random
  fractions=$(awk -v seed="$seed" -v n="$count" 'BEGIN { srand(seed); for (i = 0; i < n; ++i) printf "%.4f ", 0.02 + 0.96 * rand() }')
fi
draw="seed $seed, points $(echo $fractions)"
[ "$kind" = random ] || draw="points $(echo $fractions)"
shift $((OPTIND - 1))
out=$1
shift
[ "$1" = "--" ] && shift

fresh() {
  rm -rf "$out"
  if [ -n "$template" ]; then cp -a "$template" "$out"; fi
}
log=$out.log
# Runs a command to completion, quietly unless it fails.
complete() { "$@" >"$log" 2>&1 || { st=$?; cat "$log" >&2; echo "kill_rerun: exit $st ($draw): $*" >&2; exit 1; }; }
rerun_arg() { if [ -z "$when" ] || [ -e "$out/$when" ]; then echo "$rerun"; fi; }
now_ms() { echo $(($(date +%s%N) / 1000000)); }

# Starts COMMAND (plus extra args), kills it after $1 ms. Counts kills that hit a live process.
killed=0 tried=0
run_killed() {
  ms=$1
  shift
  "$@" >/dev/null 2>&1 &
  pid=$!
  sleep "$(awk "BEGIN{print $ms/1000}")"
  kill -9 "$pid" 2>/dev/null || true
  st=0
  { wait "$pid"; } 2>/dev/null || st=$?  # (no "Killed" notice from the shell)
  tried=$((tried + 1))
  if [ "$st" -eq 137 ]; then killed=$((killed + 1)); fi
}

check() {
  if [ -n "$compare" ]; then
    sh -c "$compare" check "$ref" "$out" >"$log" 2>&1 || { cat "$log" >&2; echo "kill_rerun: $out differs from the reference after $1 ($draw)" >&2; exit 1; }
  else
    diff -r "$ref" "$out" >&2 || { echo "kill_rerun: $out differs from the reference after $1 ($draw)" >&2; exit 1; }
  fi
  left=$(find "$out" -name '*.dgkit-tmp' | head -n 3)
  if [ -n "$left" ]; then
    echo "kill_rerun: temporary files left after $1 ($draw): $left" >&2
    exit 1
  fi
}

ref=$out.reference
fresh
t0=$(now_ms)
complete "$@"
total=$(($(now_ms) - t0))
rm -rf "$ref"
mv "$out" "$ref"

for f in $fractions; do
  ms=$(awk "BEGIN{printf \"%d\", $total * $f}")
  # A kill that found the run already finished (the machine was faster than during the
  # reference) is retried at half the delay, up to three times: the check must not depend on
  # how busy the machine is.
  for attempt in 1 2 3 4 5 6 7 8; do
    fresh
    before=$killed
    run_killed "$ms" "$@"
    if [ "$killed" -gt "$before" ] || [ "$attempt" -eq 8 ]; then break; fi
    tried=$((tried - 1))
    ms=$((ms / 2))
  done
  # shellcheck disable=SC2046
  complete "$@" $(rerun_arg)
  check "a kill at ${ms} ms"
done

first_killed=$killed first_tried=$tried
fresh
for f in $fractions; do
  ms=$(awk "BEGIN{printf \"%d\", $total * $f}")
  # shellcheck disable=SC2046
  if [ ! -e "$out" ]; then run_killed "$ms" "$@"; else run_killed "$ms" "$@" $(rerun_arg); fi
done
# shellcheck disable=SC2046
complete "$@" $(rerun_arg)
check "successive kills"

if [ $((2 * first_killed)) -lt "$first_tried" ]; then
  echo "kill_rerun: only $first_killed of $first_tried kills hit a running process (the run takes ${total} ms; $draw)" >&2
  exit 1
fi
echo "kill_rerun: $first_killed of $first_tried kills landed at $kind points ($draw), every rerun identical to the reference"

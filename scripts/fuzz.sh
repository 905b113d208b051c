#!/bin/sh
# Runs libFuzzer targets (built with -DDGKIT_FUZZ=ON, see fuzz/CMakeLists.txt) on their seed
# corpora, one at a time on one core.
#   scripts/fuzz.sh TARGET SECONDS    e.g. scripts/fuzz.sh oxts_line 600
#   scripts/fuzz.sh all SECONDS       every target in turn, SECONDS each
# Environment: FUZZ_BUILD (default build/fuzz), FUZZ_WORK (default build/fuzz/work): new corpus
# entries go to $FUZZ_WORK/<target>/corpus (the seeds in fuzz/corpus/ are not modified), crash,
# leak and timeout inputs to $FUZZ_WORK/<target>/, logs to $FUZZ_WORK/<target>.log.
# Exits non-zero if any target found something.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${FUZZ_BUILD:-$ROOT/build/fuzz}
WORK=${FUZZ_WORK:-$BUILD/work}
ALL="oxts_line kitti_timestamps robotcar carla_json carla_recorder manifest dataset predictions"

if [ $# -ne 2 ]; then
  echo "usage: $0 TARGET|all SECONDS   (targets: $ALL)" >&2
  exit 2
fi
case "$1" in all) TARGETS=$ALL ;; *) TARGETS=$1 ;; esac
SECS=$2

max_len() {
  case "$1" in
    oxts_line) echo 1024 ;;
    kitti_timestamps) echo 4096 ;;
    carla_json) echo 8192 ;;
    carla_recorder) echo 65536 ;;
    manifest) echo 65536 ;;
    *) echo 16384 ;;
  esac
}

status=0
for t in $TARGETS; do
  exe=$BUILD/fuzz/fuzz_$t
  if [ ! -x "$exe" ]; then
    echo "fuzz: $exe not built (cmake -DDGKIT_FUZZ=ON ...; see fuzz/CMakeLists.txt)" >&2
    exit 2
  fi
  mkdir -p "$WORK/$t/corpus"
  echo "fuzz: $t for ${SECS}s"
  if ! "$exe" "$WORK/$t/corpus" "$ROOT/fuzz/corpus/$t" \
      -max_total_time="$SECS" -max_len="$(max_len "$t")" -rss_limit_mb=2048 -timeout=10 \
      -artifact_prefix="$WORK/$t/" -print_final_stats=1 >"$WORK/$t.log" 2>&1; then
    echo "fuzz: $t FOUND A PROBLEM (see $WORK/$t.log, inputs in $WORK/$t/)" >&2
    tail -n 40 "$WORK/$t.log" >&2
    status=1
  else
    grep -E '^stat::number_of_executed_units|^stat::average_exec_per_sec|^#[0-9]+.*DONE' \
      "$WORK/$t.log" || true
  fi
done
exit $status

#!/bin/sh
# Runs libFuzzer targets (built with -DDGKIT_FUZZ=ON, see fuzz/CMakeLists.txt) on their seed
# corpora, one at a time on one core.
#   scripts/fuzz.sh TARGET SECONDS    e.g. scripts/fuzz.sh oxts_line 600
#   scripts/fuzz.sh all SECONDS       every target in turn, SECONDS each
# Environment: FUZZ_BUILD (default build/fuzz), FUZZ_WORK (default build/fuzz/work): new corpus
# entries go to $FUZZ_WORK/<target>/corpus (the seeds in fuzz/corpus/ are only read), crash,
# leak and timeout inputs to $FUZZ_WORK/<target>/, logs to $FUZZ_WORK/<target>.log.
# FUZZ_SEED (default 1) makes a run on a fresh FUZZ_WORK repeatable; FUZZ_SEED=0 lets libFuzzer
# pick one. Leak detection is on (ASan's default), each input may take 10 s and 2 GB at most.
# Prints one summary line per target; exits non-zero if any target found something.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${FUZZ_BUILD:-$ROOT/build/fuzz}
WORK=${FUZZ_WORK:-$BUILD/work}
SEED=${FUZZ_SEED:-1}
ALL="oxts_line kitti_timestamps kitti_calib robotcar carla_json carla_recorder manifest dataset
predictions osm osm_pbf traj_tum traj_kitti frame_tags train_config"

if [ $# -ne 2 ]; then
  echo "usage: $0 TARGET|all SECONDS   (targets: $(echo $ALL))" >&2
  exit 2
fi
case "$1" in all) TARGETS=$ALL ;; *) TARGETS=$1 ;; esac
SECS=$2

max_len() {
  case "$1" in
    oxts_line) echo 1024 ;;
    kitti_timestamps) echo 4096 ;;
    carla_json) echo 8192 ;;
    carla_recorder | manifest | osm | osm_pbf) echo 65536 ;;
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
  if [ ! -d "$ROOT/fuzz/corpus/$t" ]; then
    echo "fuzz: no seed corpus $ROOT/fuzz/corpus/$t" >&2
    exit 2
  fi
  mkdir -p "$WORK/$t/corpus"
  if ! ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1} \
      "$exe" "$WORK/$t/corpus" "$ROOT/fuzz/corpus/$t" -seed="$SEED" \
      -max_total_time="$SECS" -max_len="$(max_len "$t")" -rss_limit_mb=2048 -timeout=10 \
      -artifact_prefix="$WORK/$t/" -print_final_stats=1 >"$WORK/$t.log" 2>&1; then
    echo "fuzz: $t FOUND A PROBLEM (see $WORK/$t.log, inputs in $WORK/$t/)" >&2
    tail -n 40 "$WORK/$t.log" >&2
    status=1
  else
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$WORK/$t.log")
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$WORK/$t.log")
    final=$(grep -E '^#[0-9]+' "$WORK/$t.log" | tail -n 1 | cut -c1-100)
    echo "fuzz: $t clean: ${execs:-?} executions in ${SECS} s (${rate:-?}/s), corpus $(ls "$WORK/$t/corpus" | wc -l) files; $final"
  fi
done
exit $status

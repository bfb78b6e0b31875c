#!/usr/bin/env bash
# Fuzzes every parser of user files with libFuzzer (+ ASan + UBSan): builds fuzz/ with clang into
# build-fuzz/, seeds each target from the fixtures, runs each for SECONDS, and fails on any
# crash, leak or timeout (reproducers land in build-fuzz/crashes/TARGET/). Prints a line per
# target: executions, coverage (edges) and features, and writes build-fuzz/fuzz-report.txt.
#
#   scripts/fuzz.sh 60            # one minute per target
#   TARGETS="rig model" scripts/fuzz.sh 600
#   FUZZ_RUNS=2000 scripts/fuzz.sh 0   # what the test command runs: a fixed number of inputs
#                                      # from a fixed seed (-seed=1), the same every time
#
# First every target replays fuzz/regressions/TARGET/ (the crashes found before, fixed since).
# Needs clang and libfuzzer-14-dev (scripts/setup.sh installs them). Env: TARGETS (default all),
# JOBS (parallel targets, default 2), FUZZ_RUNS (inputs per target instead of SECONDS).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:?usage: scripts/fuzz.sh SECONDS}
B=build-fuzz
ALL="recording jpeg rig layout model points truth labels coartic csv scene"
TARGETS=${TARGETS:-$ALL}
JOBS=${JOBS:-2}
if [ ! -f $B/CMakeCache.txt ]; then
  CC=clang CXX=clang++ cmake -S . -B $B -DMOTHER_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build $B -j"$(nproc)" --target $(for t in $TARGETS; do printf 'fuzz_%s ' "$t"; done) >/dev/null

# Seed corpora: fuzz/seeds/TARGET (small files a run of mother writes, trimmed: regenerate with
# any rig.yaml, model.yaml, points/truth JSON cut to two frames, coartic.yaml, 30 lines of a track
# CSV) and the fixtures each parser reads.
seed() {  # target, files...
  local d=$B/corpus/$1; shift
  mkdir -p "$d"
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$d/$(basename "$f")" || true; done
}
for t in $ALL; do [ -d fuzz/seeds/$t ] && seed "$t" fuzz/seeds/$t/*; done
seed layout fixtures/target.yaml fixtures/grid.yaml
seed scene fixtures/scenes/*.yaml
seed labels fixtures/*.labels.yaml
mkdir -p $B/corpus/recording $B/corpus/jpeg
# Small recordings only (libFuzzer's default max_len is 4096 bytes; a few frames are enough to
# reach every record type): the first 48 KiB of each fixture, and one MJPEG frame per fixture.
for f in fixtures/*.mkv; do head -c 49152 "$f" > "$B/corpus/recording/$(basename "$f")"; done
python3 - "$B/corpus/jpeg" fixtures/*.mkv <<'PY'
import sys, os
out = sys.argv[1]
for path in sys.argv[2:]:
    data = open(path, 'rb').read(2_000_000)
    a = data.find(b'\xff\xd8\xff')
    b = data.find(b'\xff\xd9', a)
    if a >= 0 and b > a:
        open(os.path.join(out, os.path.basename(path) + '.jpg'), 'wb').write(data[a:b + 2])
PY
for t in $TARGETS; do [ -n "$(ls -A $B/corpus/$t 2>/dev/null)" ] || echo "fuzz: no seeds for $t (starting empty)" >&2; done

report=$B/fuzz-report.txt
: > $report
fail=0
run() {
  local t=$1 log=$B/fuzz-$1.log
  mkdir -p $B/crashes/$t $B/work/$t
  local maxlen=4096 budget="-max_total_time=$SECONDS_EACH"
  [ -n "${FUZZ_RUNS:-}" ] && budget="-runs=$FUZZ_RUNS -seed=1"
  if [ -d fuzz/regressions/$t ] && ! $B/bin/fuzz_$t fuzz/regressions/$t/* > "$log.replay" 2>&1; then
    echo "fuzz_$t: FAILED replaying fuzz/regressions/$t (see $log.replay)" | tee -a $report
    return 1
  fi
  case $t in recording | model) maxlen=65536 ;; jpeg) maxlen=131072 ;; truth | points) maxlen=32768 ;; esac
  # shellcheck disable=SC2086
  if ! $B/bin/fuzz_$t $B/work/$t $B/corpus/$t $budget -timeout=10 \
      -rss_limit_mb=2048 -max_len=$maxlen -print_final_stats=1 \
      -artifact_prefix=$B/crashes/$t/ > "$log" 2>&1; then
    echo "fuzz_$t: FAILED (see $log; reproducers in $B/crashes/$t/)" | tee -a $report
    return 1
  fi
  local execs cov ft
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  echo "fuzz_$t: ok, ${FUZZ_RUNS:-$SECONDS_EACH s}${FUZZ_RUNS:+ runs}, ${execs:-?} executions, coverage ${cov:-?} edges, ${ft:-?} features" | tee -a $report
}
pids=()
for t in $TARGETS; do
  run "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then wait "${pids[0]}" || fail=1; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || fail=1; done
exit $fail

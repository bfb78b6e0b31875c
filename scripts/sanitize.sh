#!/usr/bin/env bash
# Builds the suite under the sanitizers, each in its own build folder, and runs it:
#   address  ASan + UBSan (every UB check fatal), the whole CTest suite     -> build-asan/
#   thread   TSan, the threaded tests (capture thread, reopen, latest-wins slot, tracker
#            thread and its anchor worker, latency, avatar feed, the live view, the
#            calibration's parallel tag detection)                          -> build-tsan/
#   ci       ASan + UBSan on the rooms whose tests fit in CI's time: capture and calib, their
#            CLI cases on the release program                              -> build-asan/ too
#
#   scripts/sanitize.sh address        # ~45 min to build on 2 cores, ~40 min to run
#   scripts/sanitize.sh thread
#   scripts/sanitize.sh ci             # what scripts/test.sh runs
#   R='Recording|Capture' scripts/sanitize.sh address   # a CTest -R filter
#
# A finding fails the run: ASan/UBSan abort the test (exit != 0), TSan exits 66 on a race.
# Leaks are checked (LeakSanitizer) with one documented suppression file, scripts/lsan.supp
# (Mesa's llvmpipe and the X client libraries keep allocations to process exit). Child processes
# (the tests run `mother`) inherit the options. Env: JOBS (default nproc), R (CTest -R), TIMEOUT
# (per test, s; default 3000: the sanitized demo chain runs ~5 × slower).
set -euo pipefail
cd "$(dirname "$0")/.."
MODE=${1:?usage: scripts/sanitize.sh address|thread|ci}
JOBS=${JOBS:-$(nproc)}
TIMEOUT=${TIMEOUT:-3000}
here=$(pwd)
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1:abort_on_error=0:exitcode=23"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=24"
export LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=$here/scripts/tsan.supp"

# Windows and OpenGL tests need a display: use the one we have or a private Xvfb.
if [ -z "${DISPLAY:-}" ] && command -v Xvfb >/dev/null; then
  Xvfb :96 -screen 0 1280x1024x24 -nolisten tcp >/dev/null 2>&1 &
  xvfb_pid=$!
  trap 'kill $xvfb_pid 2>/dev/null || true' EXIT
  export DISPLAY=:96
fi

configure() {  # build dir, sanitizer, extra cmake args... (re-run each time: cheap)
  local b=$1 s=$2; shift 2
  mkdir -p "$b"
  cmake -S . -B "$b" -DMOTHER_SANITIZE="$s" -DCMAKE_BUILD_TYPE=Debug -DMOTHER_BUILD_BENCH=OFF \
    "$@" >"$b/sanitize-configure.log" 2>&1 || { cat "$b/sanitize-configure.log"; exit 1; }
}
run_ctest() {  # build dir, ctest args...
  local b=$1; shift
  echo "sanitize: running $b (ASAN/UBSAN/TSAN findings fail the test)"
  ctest --test-dir "$b" --output-on-failure -j"$JOBS" --timeout "$TIMEOUT" "$@"
}

case $MODE in
  address)
    B=build-asan
    configure $B address -DMOTHER_TEST_BIN=
    echo "sanitize: building $B (ASan + UBSan; long)"
    cmake --build $B -j"$JOBS" >$B/sanitize-build.log 2>&1 || { tail -40 $B/sanitize-build.log; exit 1; }
    run_ctest $B ${R:+-R "$R"}
    ;;
  thread)
    # In process: the capture thread, the tracker thread and the avatar feed; the tests' CLI
    # cases run the release program (build/bin/mother), as in ci.
    [ -x build/bin/mother ] || { echo "sanitize thread: build/bin/mother missing (run scripts/setup.sh)" >&2; exit 1; }
    B=build-tsan
    configure $B thread -DMOTHER_TEST_BIN="$here/build/bin/mother"
    echo "sanitize: building $B (TSan: capture, tracker and render tests)"
    cmake --build $B -j"$JOBS" --target mother_capture_tests mother_calib_tests \
      mother_tracker_tests mother_render_tests >$B/sanitize-build.log 2>&1 ||
      { tail -40 $B/sanitize-build.log; exit 1; }
    run_ctest $B -R "${R:-CaptureThread|Reopen|LatestSlot|TrackerThread|Latency|AvatarFeed|GlView|DetectRecording|AnchorWorker}"
    ;;
  ci)
    # CI's share: the rooms that parse recordings, rigs and layouts and run the capture thread,
    # with their file-damage tests, in process; their CLI cases run the release program
    # (build/bin/mother, which scripts/setup.sh built), so CI need not build all of mother
    # sanitized. The whole suite is `scripts/sanitize.sh address`.
    [ -x build/bin/mother ] || { echo "sanitize ci: build/bin/mother missing (run scripts/setup.sh)" >&2; exit 1; }
    B=build-asan  # the same objects as `address` (only the test programs differ)
    configure $B address -DMOTHER_TEST_BIN="$here/build/bin/mother"
    echo "sanitize: building $B (ASan + UBSan: the capture and calib tests)"
    cmake --build $B -j"$JOBS" --target mother_capture_tests mother_calib_tests \
      >$B/sanitize-build.log 2>&1 || { tail -40 $B/sanitize-build.log; exit 1; }
    run_ctest $B -L 'capture|calib' -E "${E:-Figures|Precision|Differential|GridRefine}"
    ;;
  *)
    echo "scripts/sanitize.sh: unknown mode '$MODE' (address, thread or ci)" >&2
    exit 2
    ;;
esac

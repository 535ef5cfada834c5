#!/usr/bin/env bash
# Builds (if needed) and runs the test suite through CTest.
#   scripts/test.sh              the Release build (build/): every test but
#                                those labelled "slow" (about two minutes on
#                                two cores once built)
#   scripts/test.sh --slow       the "slow" ones alone: the whole main job,
#                                several seeds of it, the handheld teacher and
#                                the resampled baselines (minutes each)
#   scripts/test.sh --all        both in one run (what .ci/run runs)
#   scripts/test.sh --sanitize   the same suite built with AddressSanitizer and
#                                UndefinedBehaviorSanitizer (build-asan/); any
#                                report, from a test or from an avdet it runs,
#                                fails the run (with --slow or --all as above)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/build-env.sh
sanitize=0
labels=(-LE slow)
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    --slow) labels=(-L slow) ;;
    --all) labels=() ;;
    *) echo "scripts/test.sh: unknown option $arg (expected --slow, --all, --sanitize)" >&2; exit 2 ;;
  esac
done
if [ "$sanitize" = 1 ]; then
  build=build-asan
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DAVDET_SANITIZE=ON -DAVDET_BUILD_BENCHMARKS=OFF > /dev/null
  cmake --build "$build" -j"$(nproc)"
  reports=$PWD/$build/sanitizer-reports
  rm -rf "$reports"
  mkdir -p "$reports"
  # Reports go to files as well, so that one from an avdet a test runs (whose
  # output the test may not read) still fails the run.
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=86:log_path=$reports/asan:log_exe_name=1"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=86:log_path=$reports/ubsan:log_exe_name=1"
  export LSAN_OPTIONS="exitcode=86:suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
  status=0
  ctest --test-dir "$build" --output-on-failure -j"$(nproc)" ${labels[@]+"${labels[@]}"} || status=$?
  if [ -n "$(ls -A "$reports")" ]; then
    echo "sanitizers: $(ls "$reports" | wc -l) report(s):"
    for f in "$reports"/*; do echo "--- $f"; head -n 60 "$f"; done
    exit 1
  fi
  [ $status -eq 0 ] && echo "sanitizers: no report"
  exit $status
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" ${labels[@]+"${labels[@]}"}

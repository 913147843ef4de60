#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: configures build-sanitize/ (-DPACKLAB_SANITIZE=ON,
# no GUI, no benchmarks), builds it on both cores and runs the unit, physics, cli, plugins and hard
# labels under the sanitizers. Fails on any failed test and on any sanitizer report, including
# reports of the packlab processes the tests start (every report is also written to
# build-sanitize/sanitizer-logs/, which must stay empty).
# Wall time on this project's 2-core machine, December 2026, while other engineers' builds shared it
# (load 5-6): 25 min from scratch (build 22 min, tests 3 min); 3.5 min once built (191 tests).
# Usage: bash scripts/sanitize.sh            (PACKLAB_SANITIZE_BUILD=DIR to build elsewhere)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PACKLAB_SANITIZE_BUILD:-$root/build-sanitize}"
jobs="${JOBS:-2}"
start=$(date +%s)

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPACKLAB_SANITIZE=ON -DPACKLAB_BUILD_BENCH=OFF
cmake --build "$build" -j"$jobs"
built=$(date +%s)

logs="$build/sanitizer-logs"
rm -rf "$logs"
mkdir -p "$logs"
# detect_leaks=1: LeakSanitizer at every exit; its suppressions (scripts/lsan.supp) name each
# third-party leak and why it is not ours. halt_on_error: the first report ends the process with
# a non-zero exit, so a test that runs packlab sees it; log_path keeps the report for the summary.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:log_path=$logs/asan:log_exe_name=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan:log_exe_name=1"

status=0
ctest --test-dir "$build" -L '^(unit|physics|cli|plugins|hard)$' -j"$jobs" --output-on-failure --timeout 1500 || status=$?
end=$(date +%s)

if compgen -G "$logs/*" >/dev/null; then
  echo "sanitize.sh: sanitizer reports in $logs:" >&2
  for f in "$logs"/*; do
    echo "==== $f" >&2
    cat "$f" >&2
  done
  status=1
fi
echo "sanitize.sh: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s; $( ((status == 0)) && echo clean || echo FAILED)"
exit "$status"

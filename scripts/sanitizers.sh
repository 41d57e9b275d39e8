#!/usr/bin/env bash
# The C++ tests under AddressSanitizer + LeakSanitizer + UndefinedBehaviorSanitizer, then under
# ThreadSanitizer, each in a build folder of its own (-DSIMPNET_SANITIZE=address|thread), run by
# ctest. Benchmarks and the install test are not built or run. A finding fails the run.
#   scripts/sanitizers.sh                 both
#   scripts/sanitizers.sh thread          one of them
# Environment: SIMPNET_SANITIZER_BUILD_ROOT (default build: folders build/sanitize-<kind>),
# JOBS (parallel compile and test jobs, default nproc), CXX (compiler, default the system's).
set -euo pipefail
cd "$(dirname "$0")/.."
root=${SIMPNET_SANITIZER_BUILD_ROOT:-build}
jobs=${JOBS:-$(nproc)}
supp="$PWD/scripts/sanitizers"
kinds=("$@")
[ ${#kinds[@]} -eq 0 ] && kinds=(address thread)

for kind in "${kinds[@]}"; do
  case "$kind" in
    address)
      # halt_on_error: a UBSan finding fails the test instead of scrolling by.
      export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
      export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
      export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
      ;;
    thread)
      export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp:print_suppressions=0"
      ;;
    *) echo "sanitizers.sh: expected 'address' or 'thread', got '$kind'" >&2; exit 2 ;;
  esac
  dir="$root/sanitize-$kind"
  echo "== $kind: $dir"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSIMPNET_SANITIZE="$kind" \
    -DSIMPNET_BUILD_TESTS=ON -DSIMPNET_BUILD_BENCHMARKS=OFF -DSIMPNET_BUILD_PYTHON=OFF >/dev/null
  cmake --build "$dir" -j "$jobs" --target simpnet_tests
  # The sanitizers slow the tests several-fold: generous per-test timeout. Excluded: tests that
  # assert a wall-clock outcome (rrt-star solving in 0.3 s), which a 3-10x slowdown breaks.
  (cd "$dir" && ctest --output-on-failure -j "$jobs" -LE "bench|install" --timeout 900 \
    -E '^OmplPlanner\.EveryPlannerReturnsAValidPath$')
done
echo "sanitizers: clean (${kinds[*]})"

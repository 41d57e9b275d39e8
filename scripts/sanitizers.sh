#!/usr/bin/env bash
# The C++ tests under the sanitizers, and the C++ loaders under libFuzzer, each in a build folder
# of its own, run by ctest. A finding fails the run.
#   address  the C++ tests under AddressSanitizer + LeakSanitizer + UBSan (-DSIMPNET_SANITIZE=address)
#   thread   the C++ tests under ThreadSanitizer (-DSIMPNET_SANITIZE=thread)
#   fuzz     clang++ build of fuzz/ (libFuzzer + ASan/UBSan): the short seeded runs of fuzz_urdf
#            and fuzz_scene (-DSIMPNET_BUILD_FUZZERS=ON; longer runs by hand: fuzz/README.md)
# Benchmarks and the install test are not built or run.
#   scripts/sanitizers.sh                 all three (what CI runs)
#   scripts/sanitizers.sh thread          one of them
# Environment: SIMPNET_SANITIZER_BUILD_ROOT (default build: folders build/sanitize-<kind>),
# JOBS (parallel compile and test jobs, default nproc), CXX (compiler for address/thread,
# default the system's; fuzz always uses clang++).
set -euo pipefail
cd "$(dirname "$0")/.."
root=${SIMPNET_SANITIZER_BUILD_ROOT:-build}
jobs=${JOBS:-$(nproc)}
supp="$PWD/scripts/sanitizers"
kinds=("$@")
[ ${#kinds[@]} -eq 0 ] && kinds=(address thread fuzz)

for kind in "${kinds[@]}"; do
  dir="$root/sanitize-$kind"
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
    fuzz)
      command -v clang++ >/dev/null || { echo "sanitizers.sh fuzz: needs clang++ (scripts/setup.sh --dev installs it)" >&2; exit 2; }
      export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
      export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
      echo "== fuzz: $dir"
      cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
        -DSIMPNET_SANITIZE=address -DSIMPNET_BUILD_FUZZERS=ON -DSIMPNET_BUILD_TESTS=OFF \
        -DSIMPNET_BUILD_BENCHMARKS=OFF -DSIMPNET_BUILD_PYTHON=OFF >/dev/null
      cmake --build "$dir" -j "$jobs" --target fuzz_urdf fuzz_scene
      (cd "$dir/fuzz" && ctest --output-on-failure -j "$jobs" -L fuzz)
      continue
      ;;
    *) echo "sanitizers.sh: expected 'address', 'thread' or 'fuzz', got '$kind'" >&2; exit 2 ;;
  esac
  echo "== $kind: $dir"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSIMPNET_SANITIZE="$kind" \
    -DSIMPNET_BUILD_TESTS=ON -DSIMPNET_BUILD_BENCHMARKS=OFF -DSIMPNET_BUILD_PYTHON=OFF >/dev/null
  cmake --build "$dir" -j "$jobs" --target simpnet_tests
  # The sanitizers slow the tests several-fold: generous per-test timeout.
  (cd "$dir" && ctest --output-on-failure -j "$jobs" -LE "bench|install" --timeout 900)
done
echo "sanitizers: clean (${kinds[*]})"

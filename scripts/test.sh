#!/usr/bin/env bash
# The whole test suite: the C++ tests and micro-benchmarks under ctest, pytest against the
# installed package, then the C++ tests under ASan/LSan/UBSan and TSan and the C++ loaders under
# libFuzzer (scripts/sanitizers.sh, build folders of their own). Run scripts/setup.sh --dev first
# (the README's test command does both).
#   SIMPNET_SANITIZERS=0 bash scripts/test.sh      skips the sanitizer/fuzz builds (a quick loop)
#   bash scripts/test.sh -k fuzz                   arguments go to pytest
set -euo pipefail
cd "$(dirname "$0")/.."
py="$PWD/.venv/bin/python"
build=${SIMPNET_TEST_BUILD_DIR:-build/ctest}

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSIMPNET_BUILD_TESTS=ON \
  -DSIMPNET_BUILD_BENCHMARKS=ON -DPython_EXECUTABLE="$py"
cmake --build "$build" -j "$(nproc)"
(cd "$build" && ctest --output-on-failure -j 2)

# Run from outside the source tree so `import simpnet` is the installed package.
(cd tests/python && "$py" -m pytest -q "$@")

if [ "${SIMPNET_SANITIZERS:-1}" != 0 ]; then
  bash scripts/sanitizers.sh address thread fuzz
fi

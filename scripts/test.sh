#!/usr/bin/env bash
# The whole test suite: the C++ tests and micro-benchmarks under ctest, then pytest against the
# installed package. Run scripts/setup.sh --dev first (the README's test command does both).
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

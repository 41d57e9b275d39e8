#!/usr/bin/env bash
# Developer loop without reinstalling: builds the extension in BUILD_DIR and makes OUT_DIR/simpnet
# a symlink overlay of python/simpnet plus the fresh _core module. Then:
#   PYTHONPATH=OUT_DIR .venv/bin/python -m pytest tests/python
# Usage: scripts/dev-overlay.sh BUILD_DIR OUT_DIR
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?BUILD_DIR}; out=${2:?OUT_DIR}
py="$root/.venv/bin/python"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSIMPNET_BUILD_PYTHON=ON \
    -Dpybind11_DIR="$("$py" -m pybind11 --cmakedir)" -DPython_EXECUTABLE="$py" >/dev/null
fi
ninja -C "$build" >/dev/null
rm -rf "$out/simpnet" && mkdir -p "$out/simpnet"
for f in "$root"/python/simpnet/*; do ln -s "$f" "$out/simpnet/"; done
ln -s "$(cd "$build" && pwd)/$(cd "$build" && ls cpp/bindings/_core*.so)" "$out/simpnet/"

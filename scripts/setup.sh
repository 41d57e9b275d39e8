#!/usr/bin/env bash
# Installs everything SIMPNet needs on Debian 12: the Debian packages, a virtual environment in
# .venv, torch 2.13.0 (CPU build) and the simpnet package itself (a regular, non-editable install).
#   scripts/setup.sh          runtime install
#   scripts/setup.sh --dev    + test tools and the C++ test/benchmark dependencies
set -euo pipefail
cd "$(dirname "$0")/.."

dev=0
[ "${1:-}" = "--dev" ] && dev=1

packages=(build-essential cmake ninja-build python3-venv python3-dev pkg-config
          libeigen3-dev libfcl-dev libccd-dev liborocos-kdl-dev liburdfdom-dev
          libkdl-parser-dev libompl-dev libassimp-dev)
# clang + libclang-rt: the libFuzzer build of scripts/sanitizers.sh fuzz.
[ "$dev" = 1 ] && packages+=(libbenchmark-dev libgtest-dev ompl-demos chromium clang libclang-rt-14-dev)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

python=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$python" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
# torch first, pinned, so nothing later pulls a multi-GB CUDA build.
.venv/bin/python -m pip install -q torch==2.13.0
.venv/bin/python -m pip install -q scikit-build-core pybind11
if [ "$dev" = 1 ]; then
  .venv/bin/python -m pip install -q ".[test]"
else
  .venv/bin/python -m pip install -q .
fi
echo "simpnet installed in .venv: $(.venv/bin/python -c 'import simpnet; print(simpnet.__version__)')"

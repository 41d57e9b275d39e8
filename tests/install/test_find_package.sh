#!/usr/bin/env bash
# Installs a built tree into a temporary prefix, builds examples/check_motion against it with
# find_package(simpnet) and runs it; the robot URDF must come from the install tree.
#   test_find_package.sh BUILD_DIR EXAMPLE_DIR [CMAKE] [GENERATOR]
set -euo pipefail
build=${1:?BUILD_DIR}; example=${2:?EXAMPLE_DIR}
cmake=${3:-cmake}; generator=${4:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/simpnet-install-XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

"$cmake" --install "$build" --prefix "$prefix" >/dev/null

gen_args=()
[ -n "$generator" ] && gen_args=(-G "$generator")
"$cmake" -S "$example" -B "$work/example" "${gen_args[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
"$cmake" --build "$work/example" >/dev/null

# The example must link the installed library, not the build tree's.
lib=$(ldd "$work/example/check_motion" | awk '/libsimpnet_core/ {print $3}')
case "$lib" in
  "$prefix"/*) ;;
  *) echo "FAIL: check_motion links '$lib', not a library under $prefix" >&2; exit 1 ;;
esac

# Robot::ur5e() must find the installed URDF (under the prefix), not the source tree's.
urdf=$(env -u SIMPNET_DATA_DIR "$work/example/check_motion" --print-urdf)
case "$urdf" in
  "$prefix"/*) ;;
  *) echo "FAIL: Robot::ur5e() loaded '$urdf', not a file under $prefix" >&2; exit 1 ;;
esac

env -u SIMPNET_DATA_DIR "$work/example/check_motion"

# examples/plan_native: plans with a shipped model on the native engine, no libtorch anywhere.
source_dir=$(cd "$example/../.." && pwd)
"$cmake" -S "$example/../plan_native" -B "$work/plan" "${gen_args[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
"$cmake" --build "$work/plan" >/dev/null
if ldd "$work/plan/plan_native" | grep -q libtorch; then
  echo "FAIL: plan_native links libtorch" >&2; exit 1
fi
env -u SIMPNET_DATA_DIR "$work/plan/plan_native" "$source_dir/models/simpnet.simpnet"
echo "OK: installed to $prefix, examples built and run, URDF from $urdf"

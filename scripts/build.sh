#!/usr/bin/env bash
# Configures and builds everything (Release by default) into build/ (or $GS_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GS_BUILD_DIR:-$root/build}"
type="${GS_BUILD_TYPE:-Release}"
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
if [ -f "$build/CMakeCache.txt" ]; then
  gen=()  # the generator of an existing build tree cannot change
fi
# shellcheck disable=SC2086
cmake -S "$root" -B "$build" "${gen[@]}" -DCMAKE_BUILD_TYPE="$type" ${GS_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" --parallel "${GS_JOBS:-$(nproc)}" "$@"

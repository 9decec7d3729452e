#!/usr/bin/env bash
# The README's test command: install dependencies, build (with tests and benchmarks),
# check formatting, run every test through ctest. Benchmarks are built, not run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
start=$(date +%s)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
bash "$root/scripts/format.sh" --check
build="${GS_BUILD_DIR:-$root/build}"
cd "$build"
ctest --output-on-failure --parallel "${GS_TEST_JOBS:-2}" ${GS_CTEST_ARGS:-}
echo "test.sh: install + build + test took $(( $(date +%s) - start )) s"

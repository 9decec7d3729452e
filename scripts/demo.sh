#!/usr/bin/env bash
# The README's main command: install dependencies, build, then fly a demo mission — three
# simulated UAVs reconstructing the built-in power plant (paper Scenario 1 parameters) with
# the TSGA planner — and print where the mesh, the metrics and the dashboard are.
# Extra arguments go to `mission run` (e.g. --uavs 5 --planner nnb --linger 600).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh" --target gsd uav-sim mission gs-eval
build="${GS_BUILD_DIR:-$root/build}"
out="${GS_DEMO_OUT:-$root/out/demo}"
echo "demo: mission run on the built-in power plant, 3 UAVs, TSGA -> $out"
rc=0
"$build/bin/mission" run --scenario "$root/sim_clients/scenarios/S1_builtin.yaml" \
  --uavs 3 --planner tsga --seed 1 --out "$out" "$@" || rc=$?
if [ "$rc" -eq 3 ]; then
  # Exit code 3: the mission ran but ended before completing (e.g. its sim-time limit); the
  # outputs and the summary above are still the demo's result (see the README's status).
  echo "demo: the mission ended before completing; results in $out"
  exit 0
fi
exit "$rc"

#!/usr/bin/env bash
# The same mission flown on the native wire and on the ROS 2 wire (issue 24), free-running
# both (ROS 2 UAVs fly in real time), one after the other on this machine, under DDS Security.
# Prints a Markdown table of each run's outcome and metrics.
#
#   bash scripts/ros2_compare.sh                                # box_small, 2 UAVs, seed 5
#   GS_SCENARIO=S1_powerplant GS_UAVS=3 GS_SEED=1000 bash scripts/ros2_compare.sh  # ../shared
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GS_BUILD_DIR:-$root/build}"
scenario="${GS_SCENARIO:-box_small}" uavs="${GS_UAVS:-2}" seed="${GS_SEED:-5}"
out="${GS_OUT:-$build/ros2_compare}"
scene_dir="${GS_SCENE_DIR:-$root/../shared/scenes}"
command -v jq >/dev/null || { echo "ros2_compare.sh: needs jq (scripts/install-deps.sh)" >&2; exit 2; }
bash "$root/scripts/build.sh" --target mission gsd uav-sim gs-eval >/dev/null
mkdir -p "$out"
echo "| wire | end | sim time [s] | coverage [%] | RMSE [cm] | frames (refused) | closest approach [m] (crossings) | UAV separation [m] | wall [s] |"
echo "|---|---|---|---|---|---|---|---|---|"
for wire in native ros2; do
  flag=--free-running
  [ "$wire" = ros2 ] && flag=--ros2
  dir="$out/$scenario-n$uavs-s$seed-$wire"
  rm -rf "$dir"
  args=(run --scenario "$root/sim_clients/scenarios/$scenario.yaml" --uavs "$uavs" --seed "$seed"
        --out "$dir" "$flag")
  [ -d "$scene_dir" ] && args+=(--scene-dir "$scene_dir")
  "$build/bin/mission" "${args[@]}" >"$dir.log" 2>&1 ||
    { echo "ros2_compare.sh: the $wire run failed, see $dir.log" >&2; exit 1; }
  jq -r --arg w "$wire" \
    '"| \($w) | \(.state) | \(.completion_time_s*10|round/10) | \(.coverage_pct*100|round/100) | \(.rmse_cm*100|round/100) | \(.frames) (\(.frames_rejected)) | \(.min_clearance_m*100|round/100) (\(.surface_crossings)) | \(.min_separation_m*100|round/100) | \(.wall_time_s|round) |"' \
    "$dir/metrics.json"
done

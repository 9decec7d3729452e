#!/usr/bin/env bash
# Fails when a module includes the headers of, or links, a module it must not depend on
# (README, Layout: dependencies point one way). Per module, the modules it may use:
#   protocol     protocol
#   mapping      mapping protocol
#   planner      planner mapping protocol                  (no I/O: no server, sim, experiments)
#   sim_clients  sim protocol                              (a simulated UAV knows only what a
#                                                           real one would: no mapping, planner)
#   server       server planner mapping protocol           (gsd runs without the simulation)
#   experiments  everything                                (it measures the system from outside)
# Checked: every `#include "gs/<module>/..."` or `<gs/<module>/...>` in <module>/ (sources,
# headers, tools), and every gs_* library named in <module>/CMakeLists.txt.
# Usage: bash scripts/check-layering.sh [ROOT]   (default: this repository). Exit 1 on a
# violation, listing each as FILE:LINE.
set -euo pipefail
root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"

declare -A allowed=(
  [protocol]="protocol"
  [mapping]="mapping protocol"
  [planner]="planner mapping protocol"
  [sim_clients]="sim protocol"
  [server]="server planner mapping protocol"
)
# Which header folder (gs/<name>/) each library's headers live in.
declare -A lib_headers=(
  [gs_protocol]=protocol [gs_protocol_internal]=protocol
  [gs_mapping]=mapping
  [gs_planner]=planner
  [gs_sim]=sim [gs_sim_eval]=sim
  [gs_server]=server [gs_map_config]=server [gs_frame_journal]=server
  [gs_experiments]=experiments
)

violations=0
report() {  # report WHERE WHAT
  echo "layering: $1: $2"
  violations=$((violations + 1))
}

for module in "${!allowed[@]}"; do
  dir="$root/$module"
  [ -d "$dir" ] || continue
  ok=" ${allowed[$module]} "
  while IFS=: read -r file line text; do
    used=$(sed -E 's/.*#[[:space:]]*include[[:space:]]*[<"]gs\/([A-Za-z0-9_]+)\/.*/\1/' <<<"$text")
    if [[ "$ok" != *" $used "* ]]; then
      report "${file#"$root"/}:$line" "$module includes gs/$used/ (allowed: ${allowed[$module]})"
    fi
  done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]gs/[A-Za-z0-9_]+/' "$dir" \
             --include='*.h' --include='*.hpp' --include='*.cpp' --include='*.cc' || true)
  cmake="$dir/CMakeLists.txt"
  [ -f "$cmake" ] || continue
  # A target's own definition names it too; only libraries of other modules matter.
  while IFS=: read -r line lib; do
    used="${lib_headers[$lib]:-}"
    [ -n "$used" ] || continue
    if [[ "$ok" != *" $used "* ]]; then
      report "${cmake#"$root"/}:$line" "$module links $lib (allowed: ${allowed[$module]})"
    fi
  done < <(grep -noE '\bgs_[a-z_]+\b' "$cmake" | grep -vE ':gs_(add|set)_' || true)
done

if [ "$violations" -gt 0 ]; then
  echo "layering: $violations upward dependencies (see README, Layout)"
  exit 1
fi
echo "layering: clean"

#!/usr/bin/env bash
# scripts/check-layering.sh on small trees: clean ones pass, each kind of upward dependency
# fails and is named.
# Usage: test_layering_check.sh PATH/TO/check-layering.sh
set -euo pipefail
check="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
expect() {  # expect NAME RC PATTERN: the check on $tmp/NAME exits RC and prints PATTERN
  local name="$1" want="$2" pattern="$3" rc=0 out
  out="$(bash "$check" "$tmp/$name" 2>&1)" || rc=$?
  if [ "$rc" -ne "$want" ] || ! grep -qE "$pattern" <<<"$out"; then
    echo "FAIL $name: exit $rc (want $want), output:"
    echo "$out"
    failures=$((failures + 1))
  else
    echo "ok   $name"
  fi
}
tree() {  # tree NAME: a minimal tree whose modules use only what they may
  mkdir -p "$tmp/$1"/{protocol,mapping,planner/src,sim_clients/tools,server/src,experiments/tools}
  echo '#include "gs/mapping/tsdf.h"' >"$tmp/$1/planner/src/gain.cpp"
  echo '#include "gs/protocol/scenario.h"' >"$tmp/$1/sim_clients/tools/uav.cpp"
  echo '#include "gs/planner/round.h"' >"$tmp/$1/server/src/step.cpp"
  printf '#include "gs/server/map_config.h"\n#include <gs/sim/eval.h>\n' \
    >"$tmp/$1/experiments/tools/oracle.cpp"
  echo 'gs_add_library(gs_planner SOURCES a.cpp PUBLIC_LIBS gs_mapping)' \
    >"$tmp/$1/planner/CMakeLists.txt"
  echo 'gs_add_library(gs_experiments SOURCES a.cpp PUBLIC_LIBS gs_sim gs_server)' \
    >"$tmp/$1/experiments/CMakeLists.txt"
}

tree clean
expect clean 0 'layering: clean'

tree planner_includes_server
echo '#include "gs/server/map_config.h"' >>"$tmp/planner_includes_server/planner/src/gain.cpp"
expect planner_includes_server 1 'planner/src/gain.cpp:2: planner includes gs/server/'

tree planner_includes_sim
printf '#pragma once\n  #  include <gs/sim/scenes.h>\n' >"$tmp/planner_includes_sim/planner/src/x.h"
expect planner_includes_sim 1 'planner/src/x.h:2: planner includes gs/sim/'

tree sim_includes_experiments
echo '#include "gs/experiments/path_clearance.h"' \
  >>"$tmp/sim_includes_experiments/sim_clients/tools/uav.cpp"
expect sim_includes_experiments 1 'sim_clients includes gs/experiments/'

tree sim_includes_planner
echo '#include "gs/planner/round.h"' >>"$tmp/sim_includes_planner/sim_clients/tools/uav.cpp"
expect sim_includes_planner 1 'sim_clients includes gs/planner/'

tree server_includes_sim
echo '#include "gs/sim/eval.h"' >>"$tmp/server_includes_sim/server/src/step.cpp"
expect server_includes_sim 1 'server includes gs/sim/'

tree mapping_includes_planner
mkdir -p "$tmp/mapping_includes_planner/mapping/src"
echo '#include "gs/planner/round.h"' >"$tmp/mapping_includes_planner/mapping/src/m.cc"
expect mapping_includes_planner 1 'mapping includes gs/planner/'

tree planner_links_sim
echo 'gs_add_executable(gs-oracle SOURCES o.cpp LIBS gs_planner gs_sim_eval)' \
  >>"$tmp/planner_links_sim/planner/CMakeLists.txt"
expect planner_links_sim 1 'planner/CMakeLists.txt:2: planner links gs_sim_eval'

[ "$failures" -eq 0 ] || { echo "$failures case(s) failed"; exit 1; }
echo "all cases passed"

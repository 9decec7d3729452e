#!/usr/bin/env bash
# Planning time of box_small in its own bounds (14 x 14 x 6 m) against the same scenario in
# 800 x 800 x 60 m bounds (box_small_wide.yaml), 3 UAVs, the same seeds, run one after the other
# on this machine (issue 21: "within 2x"). Prints a Markdown table: per seed the mean and p95
# planning time per round in both, and their ratio.
#
#   bash scripts/bounds_scale.sh           # seeds 1-3, about 2 min
#   GS_SEEDS="1 2 3 4 5" bash scripts/bounds_scale.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GS_BUILD_DIR:-$root/build}"
out="${GS_OUT:-$build/bounds_scale}"
seeds="${GS_SEEDS:-1 2 3}"
command -v jq >/dev/null || { echo "bounds_scale.sh: needs jq (scripts/install-deps.sh)" >&2; exit 2; }
bash "$root/scripts/build.sh" --target mission gsd uav-sim >/dev/null
mkdir -p "$out"
echo "| seed | own bounds: mean / p95 [ms] | 800 x 800 x 60 m: mean / p95 [ms] | ratio of means | rounds (own / wide) |"
echo "|---|---|---|---|---|"
for seed in $seeds; do
  for case in box_small box_small_wide; do
    rm -rf "$out/$case-$seed"
    "$build/bin/mission" run --scenario "$root/sim_clients/scenarios/$case.yaml" --uavs 3 \
      --seed "$seed" --out "$out/$case-$seed" --no-eval >"$out/$case-$seed.log" 2>&1 ||
      { echo "bounds_scale.sh: $case seed $seed failed, see $out/$case-$seed.log" >&2; exit 1; }
  done
  own="$out/box_small-$seed/metrics.json" wide="$out/box_small_wide-$seed/metrics.json"
  jq -rn --slurpfile a "$own" --slurpfile b "$wide" --arg s "$seed" \
    '($a[0].planning_ms) as $o | ($b[0].planning_ms) as $w |
     "| \($s) | \($o.mean*10|round/10) / \($o.p95*10|round/10) | \($w.mean*10|round/10) / \($w.p95*10|round/10) | \(($w.mean/$o.mean)*100|round/100) | \($o.count) / \($w.count) |"'
done

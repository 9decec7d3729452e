#!/usr/bin/env bash
# Chaos soak (issue 22, item 5): N missions, each hit by one random fault at a random sim time,
# each checked for a truthful outcome against an undisturbed run of the same scenario and seed.
#
#   scripts/chaos.sh [--faults N] [--seed S] [--out DIR] [--scenario FILE] [--uavs N]
#                    [--scene-dir DIR] [--kinds k1,k2,...] [--step SEC] [--mission-seed S]
#                    [--coverage-tol PCT] [--timeout SEC] [--bin DIR]
#
# Faults (--kinds, default all):
#   uav-kill   kill -9 of one uav-sim, restarted with the same id (and its --state-file) 0-5 s later
#   uav-stop   SIGSTOP of one uav-sim for 2-6 s, then SIGCONT
#   gsd-stop   SIGSTOP of gsd for 2-6 s, then SIGCONT
#   gsd-kill   kill -9 of gsd, `gsd --resume` on the same --out 0-3 s later
#   dup-uav    a second uav-sim started with a live id (killed when the mission ends)
#
# gsd and the uav-sim processes are started as `mission run` starts them (lockstep, a DDS domain
# and partition of their own per trial); `mission eval` then evaluates each trial's outputs
# (coverage, surface crossings) as `mission run` would. Trial 0 is the undisturbed reference.
# A trial is UNTRUTHFUL when it reports complete with ISEs left or with a coverage more than
# --coverage-tol points below the reference, when a UAV crossed the ground truth
# (surface_crossings > 0), or when the state, `completed`, the reason and gsd's exit code
# disagree. Aborted missions are truthful when they say why; they are counted by reason.
#
# --seed S picks the faults, victims, times and durations (bash's RANDOM); --mission-seed is
# the missions' own seed (the same for every trial, so that the reference applies).
# Exit: 0 every outcome truthful; 1 an untruthful outcome; 2 bad arguments or the reference run
# failed; 3 a trial ended without a result (no metrics.json, or the --timeout wall limit).
# Needs jq and curl.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
faults=10
seed=1
out="$root/out/chaos"
scenario="$root/sim_clients/scenarios/box_small.yaml"
uavs=2
scene_dir=""
kinds="uav-kill,uav-stop,gsd-stop,gsd-kill,dup-uav"
step=0.2
mission_seed=1
coverage_tol=2.0
timeout=600
bin="${GS_BUILD_DIR:-$root/build}/bin"

usage() {
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
}
while [ $# -gt 0 ]; do
  case "$1" in
    --faults) faults="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --uavs) uavs="$2"; shift 2 ;;
    --scene-dir) scene_dir="$2"; shift 2 ;;
    --kinds) kinds="$2"; shift 2 ;;
    --step) step="$2"; shift 2 ;;
    --mission-seed) mission_seed="$2"; shift 2 ;;
    --coverage-tol) coverage_tol="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "chaos: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

die() { echo "chaos: $*" >&2; exit 2; }
[[ "$faults" =~ ^[0-9]+$ ]] || die "--faults wants a count"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed wants a number"
[[ "$uavs" =~ ^[1-9][0-9]*$ ]] || die "--uavs wants a count >= 1"
[ -f "$scenario" ] || die "no scenario file $scenario"
for tool in gsd uav-sim mission; do
  [ -x "$bin/$tool" ] || die "$bin/$tool not built (bash scripts/build.sh --target gsd uav-sim mission)"
done
for tool in jq curl; do
  command -v "$tool" >/dev/null || die "$tool not found (scripts/install-deps.sh installs it)"
done
IFS=',' read -r -a kind_list <<<"$kinds"
for k in "${kind_list[@]}"; do
  case "$k" in uav-kill | uav-stop | gsd-stop | gsd-kill | dup-uav) ;; *) die "unknown fault kind '$k'" ;; esac
done
scenario="$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")"
[ -n "$scene_dir" ] && scene_dir="$(cd "$scene_dir" && pwd)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
RANDOM=$seed

# Alive and not a zombie (a child that exited stays in /proc until it is waited for).
alive() {
  local st
  st="$(cut -d' ' -f3 "/proc/$1/stat" 2>/dev/null)" || return 1
  [ -n "$st" ] && [ "$st" != Z ]
}

# signal SIG PID: signals PID only while it is one of this trial's processes (its command line
# holds the trial's partition), never a process that took over the id of one that ended.
signal() {
  [ -n "$partition" ] && alive "$2" || return 0
  tr '\0' ' ' <"/proc/$2/cmdline" 2>/dev/null | grep -qF -- "--partition $partition " || return 0
  kill "-$1" "$2" 2>/dev/null || true
}

# The processes of the running trial, so that an interrupted soak leaves nothing behind.
started=()
# shellcheck disable=SC2317  # invoked by the trap
cleanup() {
  local p
  for p in "${started[@]}"; do signal KILL "$p"; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# rand_between LO HI: an integer in [LO, HI].
rand_between() { echo $(($1 + RANDOM % ($2 - $1 + 1))); }

# Trial state, set by start_*.
dir="" domain=0 partition="" gsd_pid=0 gsd_port=0 gsd_args=()
uav_pid=()

start_gsd() {  # start_gsd LOG [--resume]
  local log="$1"
  shift
  "$bin/gsd" "${gsd_args[@]}" "$@" >"$log" 2>&1 &
  gsd_pid=$!
  started+=("$gsd_pid")
  gsd_port=0
  local i
  for i in $(seq 1 200); do
    gsd_port="$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$log" | head -1)"
    [ -n "$gsd_port" ] && return 0
    alive "$gsd_pid" || break
    sleep 0.05
  done
  gsd_port=0
  return 0
}

start_uav() {  # start_uav ID LOG [extra args...]: prints the pid
  local id="$1" log="$2"
  shift 2
  local a=("$bin/uav-sim" --id "$id" --scenario "$scenario" --domain "$domain"
    --partition "$partition" --seed "$mission_seed")
  [ -n "$scene_dir" ] && a+=(--scene-dir "$scene_dir")
  "${a[@]}" "$@" >"$log" 2>&1 &
  echo $!
}

sim_time() {  # the station's sim time, or "" when it does not answer
  [ "$gsd_port" -gt 0 ] || return 0
  curl -s --max-time 1 "http://127.0.0.1:$gsd_port/api/v1/status" 2>/dev/null |
    jq -r '.sim_time_s // empty' 2>/dev/null || true
}

# run_trial N KIND: flies one mission, injects KIND (none: the reference), evaluates it.
# Sets fault_desc, fault_at, gsd_rc.
run_trial() {
  local n="$1" kind="$2"
  gsd_rc=""
  restart_plan_s=""
  dir="$out/trial-$(printf %02d "$n")"
  rm -rf "$dir"
  mkdir -p "$dir/logs"
  domain=$((1 + ($$ * 7 + n) % 230))
  partition="chaos-$$-$n"
  gsd_args=(--config "$scenario" --uavs "$uavs" --seed "$mission_seed" --domain "$domain"
    --partition "$partition" --out "$dir/out" --http 127.0.0.1:0 --token "chaos-$$"
    --step "$step")
  start_gsd "$dir/logs/gsd.log"
  uav_pid=()
  local i
  for ((i = 0; i < uavs; i++)); do
    uav_pid[i]="$(start_uav "$i" "$dir/logs/uav-$i.log" --state-file "$dir/uav-$i.state")"
    started+=("${uav_pid[i]}")
  done
  local t0=$SECONDS
  fault_desc="-"
  fault_at="-"
  local extra=()
  if [ "$kind" != none ]; then
    # A random sim time inside the reference mission (its first 80 %).
    local at_s victim
    at_s="$(rand_between 2 "$((ref_time * 8 / 10 > 3 ? ref_time * 8 / 10 : 3))")"
    victim="$(rand_between 0 $((uavs - 1)))"
    local now=""
    while alive "$gsd_pid"; do
      now="$(sim_time)"
      if [ -n "$now" ] && awk -v a="$now" -v b="$at_s" 'BEGIN { exit !(a >= b) }'; then break; fi
      [ $((SECONDS - t0)) -gt "$timeout" ] && break
      sleep 0.1
    done
    if ! alive "$gsd_pid"; then
      fault_desc="$kind (not injected: the mission ended before t=${at_s}s)"
    else
      fault_at="$(printf '%.1f' "$now")"
      case "$kind" in
        uav-kill)
          local pause
          pause="$(rand_between 0 5)"
          signal KILL "${uav_pid[victim]}"
          sleep "$pause"
          uav_pid[victim]="$(start_uav "$victim" "$dir/logs/uav-$victim-restarted.log" \
            --state-file "$dir/uav-$victim.state")"
          started+=("${uav_pid[victim]}")
          fault_desc="kill -9 uav $victim, restart after ${pause}s"
          ;;
        uav-stop)
          local pause
          pause="$(rand_between 2 6)"
          signal STOP "${uav_pid[victim]}"
          sleep "$pause"
          signal CONT "${uav_pid[victim]}"
          fault_desc="SIGSTOP uav $victim for ${pause}s"
          ;;
        gsd-stop)
          local pause
          pause="$(rand_between 2 6)"
          signal STOP "$gsd_pid"
          sleep "$pause"
          signal CONT "$gsd_pid"
          fault_desc="SIGSTOP gsd for ${pause}s"
          ;;
        gsd-kill)
          local pause
          pause="$(rand_between 0 3)"
          signal KILL "$gsd_pid"
          wait "$gsd_pid" 2>/dev/null || true
          sleep "$pause"
          local t_restart
          t_restart="$(date +%s.%N)"
          start_gsd "$dir/logs/gsd-resumed.log" --resume
          # Restart to running again (map restored, journal replayed, the UAVs back in the
          # clock), from the command to gsd's "mission running"; then the first planning
          # round's own time (its "plan #1" line). The UAVs keep flying the plans they had, so
          # the first round comes when one of them finishes; its wall time is not the station's.
          local w log="$dir/logs/gsd-resumed.log"
          for w in $(seq 1 1200); do
            grep -q "mission running" "$log" 2>/dev/null && break
            alive "$gsd_pid" || break
            sleep 0.05
          done
          if grep -q "mission running" "$log" 2>/dev/null; then
            restart_plan_s="$(awk -v a="$t_restart" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')"
            for w in $(seq 1 1200); do
              grep -q "plan #1:" "$log" 2>/dev/null && break
              alive "$gsd_pid" || break
              sleep 0.05
            done
            local round_ms
            round_ms="$(sed -n 's/.*plan #1:.* \([0-9]*\) ms;.*/\1/p' "$log" | head -1)"
            [ -n "$round_ms" ] && restart_plan_s="$(awk -v a="$restart_plan_s" -v b="$round_ms" 'BEGIN { printf "%.2f", a + b / 1000 }')"
          fi
          fault_desc="kill -9 gsd, --resume after ${pause}s"
          ;;
        dup-uav)
          local dup
          dup="$(start_uav "$victim" "$dir/logs/uav-$victim-duplicate.log")"
          started+=("$dup")
          extra+=("$dup")
          fault_desc="duplicate uav-sim --id $victim"
          ;;
      esac
    fi
  fi
  # The end: gsd exits (complete, aborted), or the wall-clock limit.
  while alive "$gsd_pid" && [ $((SECONDS - t0)) -le "$timeout" ]; do sleep 0.2; done
  if alive "$gsd_pid"; then
    signal KILL "$gsd_pid"
    gsd_rc=timeout
  fi
  local rc=0
  wait "$gsd_pid" 2>/dev/null || rc=$?
  [ "$gsd_rc" = timeout ] || gsd_rc=$rc
  # The UAVs end with the mission; whatever still runs after 20 s (a duplicate, a UAV of an
  # aborted mission) is killed.
  local p deadline=$((SECONDS + 20))
  for p in "${uav_pid[@]}" "${extra[@]}"; do
    while alive "$p" && [ $SECONDS -lt $deadline ]; do sleep 0.2; done
    signal KILL "$p"
    wait "$p" 2>/dev/null || true
  done
  started=()
  trial_wall=$((SECONDS - t0))
  local ev=(eval --scenario "$scenario" --out "$dir/out" --seed "$mission_seed")
  [ -n "$scene_dir" ] && ev+=(--scene-dir "$scene_dir")
  if [ -f "$dir/out/metrics.json" ]; then
    "$bin/mission" "${ev[@]}" >"$dir/logs/eval.log" 2>&1 || true
  fi
}

# m KEY: a key of the trial's metrics.json ("" when absent).
m() { jq -r "if has(\"$1\") and .$1 != null then .$1 else \"\" end" "$dir/out/metrics.json" 2>/dev/null || true; }

# The truth check of the current trial: sets verdict and why.
judge() {
  verdict=ok
  why=""
  local f="$dir/out/metrics.json"
  if [ "$gsd_rc" = timeout ]; then
    verdict=ERROR why="wall-clock limit ${timeout}s"
    return
  fi
  if ! jq -e . "$f" >/dev/null 2>&1; then
    verdict=ERROR why="no metrics.json (gsd exit $gsd_rc)"
    return
  fi
  local state completed reason ises cov crossings
  state="$(m state)" completed="$(m completed)" reason="$(m end_reason)"
  ises="$(m ises_remaining)" cov="$(m coverage_pct)" crossings="$(m surface_crossings)"
  if [ -n "$crossings" ] && [ "$crossings" != 0 ]; then
    verdict=UNTRUTHFUL why+="$crossings surface crossings; "
  fi
  if [ "$state" = complete ]; then
    [ "$completed" = true ] || { verdict=UNTRUTHFUL why+="complete but completed=$completed; "; }
    [ "$gsd_rc" = 0 ] || { verdict=UNTRUTHFUL why+="complete but gsd exit $gsd_rc; "; }
    [ "${ises:-0}" = 0 ] || { verdict=UNTRUTHFUL why+="complete with $ises ISEs left; "; }
    if [ -z "$cov" ]; then
      verdict=UNTRUTHFUL why+="complete but not evaluated; "
    elif [ -n "$ref_cov" ] && awk -v c="$cov" -v r="$ref_cov" -v t="$coverage_tol" \
      'BEGIN { exit !(c < r - t) }'; then
      verdict=UNTRUTHFUL why+="complete at $(printf '%.2f' "$cov") % coverage, reference $(printf '%.2f' "$ref_cov") %; "
    fi
  else
    [ "$completed" = false ] || { verdict=UNTRUTHFUL why+="$state but completed=$completed; "; }
    [ -n "$reason" ] || { verdict=UNTRUTHFUL why+="$state without a reason; "; }
    [ "$gsd_rc" != 0 ] || { verdict=UNTRUTHFUL why+="$state but gsd exit 0; "; }
  fi
  why="${why%; }"
}

# Frames a UAV was told are safe (journaled) that the final map lacks, summed over the UAVs:
# UAV i numbers its frames 1, 2, ... and logs the newest acknowledged one when the mission
# completes; the map must hold at least that many of its frames. "-" when a UAV was restarted
# (its numbering starts again) or did not log it.
acked_lost() {
  local lost=0 i a got
  for ((i = 0; i < uavs; i++)); do
    [ -f "$dir/logs/uav-$i-restarted.log" ] && { echo -; return; }
    a="$(sed -n 's/.*acknowledged up to \([0-9]*\).*/\1/p' "$dir/logs/uav-$i.log" | tail -1)"
    [ -n "$a" ] || { echo -; return; }
    got="$(jq -r ".frames_per_uav[\"$i\"].integrated // 0" "$dir/out/metrics.json" 2>/dev/null || echo 0)"
    [ "$got" -lt "$a" ] && lost=$((lost + a - got))
  done
  echo "$lost"
}

fmt2() { if [ -n "$1" ]; then printf '%.2f' "$1"; else echo -; fi; }

table="$out/trials.tsv"
printf 'trial\tkind\tfault\tat_sim_s\tstate\treason\tcoverage_pct\tsurface_crossings\tcompletion_s\tframes\twall_s\tacked_lost\trestart_to_plan_s\tverdict\twhy\n' >"$table"
row() {  # row N KIND: prints and records the current trial
  local state reason cov cross ct frames lost
  state="$(m state)" reason="$(m end_reason)" cov="$(m coverage_pct)"
  cross="$(m surface_crossings)" ct="$(m completion_time_s)" frames="$(m frames)"
  lost="$(acked_lost)"
  printf '%-3s %-40s %7s  %-9s %-28s %7s %5s %8s %6s %5ss %5s %6s  %s%s\n' "$1" "$fault_desc" \
    "$fault_at" "${state:--}" "${reason:--}" "$(fmt2 "$cov")" "${cross:--}" "$(fmt2 "$ct")" \
    "${frames:--}" "$trial_wall" "$lost" "${restart_plan_s:--}" "$verdict" "${why:+ ($why)}"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$fault_desc" \
    "$fault_at" "${state:-}" "${reason:-}" "${cov:-}" "${cross:-}" "${ct:-}" "${frames:-}" \
    "$trial_wall" "$lost" "${restart_plan_s:-}" "$verdict" "$why" >>"$table"
}

echo "chaos: $faults faults (seed $seed) over $(basename "$scenario"), $uavs UAVs, step $step, in $out"
printf '%-3s %-40s %7s  %-9s %-28s %7s %5s %8s %6s %6s %5s %6s  %s\n' "#" fault "at (s)" state \
  reason "cov %" cross "t (s)" frames wall lost plan_s verdict

# Trial 0: the undisturbed reference.
ref_cov="" ref_time=60
run_trial 0 none
judge
row 0 none
if [ "$verdict" != ok ] || [ "$(m state)" != complete ]; then
  echo "chaos: the undisturbed reference run did not complete truthfully (see $dir/logs)" >&2
  exit 2
fi
ref_cov="$(m coverage_pct)"
ref_time="$(printf '%.0f' "$(m completion_time_s)")"

untruthful=0 errors=0
covs=()
for ((n = 1; n <= faults; n++)); do
  kind="${kind_list[RANDOM % ${#kind_list[@]}]}"
  run_trial "$n" "$kind"
  judge
  row "$n" "$kind"
  case "$verdict" in UNTRUTHFUL) untruthful=$((untruthful + 1)) ;; ERROR) errors=$((errors + 1)) ;; esac
  c="$(m coverage_pct)"
  [ -n "$c" ] && covs+=("$c")
done

summary() {
  echo "chaos: summary of $faults faulted missions (reference: complete at ${ref_time} s, $(fmt2 "$ref_cov") % coverage)"
  tail -n +3 "$table" | awk -F'\t' '
    { n++; if ($5 == "complete") c++; else if ($5 != "") { a++; r[$5 ": " $6]++ } else e++ }
    { kinds[$2]++; if ($5 == "complete") kc[$2]++ }
    $12 != "-" && $12 != "" { nl++; lost += $12 }
    $13 != "" { np++; psum += $13; if ($13 > pmax) pmax = $13 }
    END {
      printf "  complete   %d of %d\n", c, n
      printf "  aborted    %d\n", a
      for (x in r) printf "    %-40s %d\n", x, r[x]
      if (e) printf "  no result  %d\n", e
      printf "  by fault (complete / trials):\n"
      for (k in kinds) printf "    %-10s %d / %d\n", k, kc[k], kinds[k]
      if (nl) printf "  acknowledged frames lost %d (over %d missions counted)\n", lost, nl
      if (np) printf "  restart to running again + first round: max %.2f s, mean %.2f s (%d resumes)\n", pmax, psum / np, np
    }'
  if [ ${#covs[@]} -gt 0 ]; then
    mapfile -t sorted < <(printf '%s\n' "${covs[@]}" | sort -g)
    k=${#sorted[@]}
    if ((k % 2)); then
      median="${sorted[k / 2]}"
    else
      median="$(awk -v a="${sorted[k / 2 - 1]}" -v b="${sorted[k / 2]}" 'BEGIN { print (a + b) / 2 }')"
    fi
    echo "  coverage   min $(fmt2 "${sorted[0]}") / median $(fmt2 "$median") / max $(fmt2 "${sorted[k - 1]}") %"
  fi
  echo "  untruthful $untruthful, without a result $errors"
}

echo
summary
echo "  (trials: $table; summary: $out/summary.md)"
# The same as Markdown, for docs/: the command, every trial, the summary.
{
  echo "Written by \`scripts/chaos.sh --faults $faults --seed $seed --kinds $kinds --scenario $(basename "$scenario") --uavs $uavs --step $step --mission-seed $mission_seed\`."
  echo
  echo "| # | fault | at sim s | state | reason | coverage % | crossings | completion s | frames | wall s | acked frames lost | restart to running + first round s | verdict |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  tail -n +2 "$table" | awk -F'\t' '{ printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s%s |\n", $1, $3, $4, $5, $6, ($7 == "" ? "-" : sprintf("%.2f", $7)), $8, ($9 == "" ? "-" : sprintf("%.1f", $9)), $10, $11, $12, ($13 == "" ? "-" : $13), $14, ($15 == "" ? "" : " (" $15 ")") }'
  echo
  echo '```'
  summary
  echo '```'
} >"$out/summary.md"
[ "$untruthful" -eq 0 ] || exit 1
[ "$errors" -eq 0 ] || exit 3
exit 0

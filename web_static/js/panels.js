// Panels: plain DOM updates from the JSON gsd serves. Each shown number also keeps its raw
// value in data-value, so a test (or a curious person) can compare it with the API exactly.
import { uavColour } from './view3d.js';

const $ = (id) => document.getElementById(id);

function setText(id, text, raw) {
  const el = $(id);
  if (!el) return;
  if (el.textContent !== text) el.textContent = text;
  if (raw !== undefined) el.dataset.value = String(raw);
}

const int = (v) => (typeof v === 'number' ? Math.round(v).toLocaleString('en-US') : '—');
export const formatSimTime = (s) => (typeof s === 'number' ? `${s.toFixed(1)} s` : '—');

export function renderStatus(s) {
  const badge = $('mission-state');
  badge.textContent = s.state || '—';
  badge.dataset.state = s.state || 'unknown';
  $('mission-scenario').textContent = s.scenario ? `${s.scenario} · ${s.planner || ''}` : '';
  setText('st-state', s.state || '—', s.state);
  $('st-reason').hidden = $('st-reason-label').hidden = !s.reason;
  setText('st-reason', s.reason || '');
  setText('st-sim-time', formatSimTime(s.sim_time_s), s.sim_time_s);
  setText('st-frames-integrated', int(s.frames_integrated), s.frames_integrated);
  setText('st-frames-other',
    `${int(s.frames_received)} / ${int(s.frames_queued)} / ${int(s.frames_dropped)}`);
  setText('st-ises', int(s.ises), s.ises);
  setText('st-ises-split', `${int(s.ises_reachable)} / ${int(s.ises_unreachable)}`);
  setText('st-uavs', `${int(s.uavs_active)} / ${int(s.uavs_expected)}`, s.uavs_active);
  setText('st-blocks', int(s.blocks), s.blocks);
  setText('st-replans', int(s.replans), s.replans);
  setText('st-planner', s.planner || '—', s.planner);
  // gsd may report a coverage estimate; the row shows only when it does.
  const cov = typeof s.coverage_pct === 'number' ? s.coverage_pct : s.coverage_estimate_pct;
  const hasCov = typeof cov === 'number';
  $('st-coverage').hidden = !hasCov;
  $('st-coverage-label').hidden = !hasCov;
  if (hasCov) setText('st-coverage', `${cov.toFixed(1)} %`, cov);
  const running = s.state === 'running';
  $('btn-start').disabled = running || s.state === 'complete' || s.state === 'aborted';
  $('btn-stop').disabled = !(running || s.state === 'waiting');
}

function cell(text, cls) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  return td;
}

export function renderUavs(uavs) {
  const body = $('uav-rows');
  body.replaceChildren();
  if (!uavs.length) {
    const tr = document.createElement('tr');
    tr.append(cell('none registered', 'muted'));
    tr.firstChild.colSpan = 5;
    body.append(tr);
    return;
  }
  for (const u of uavs) {
    const tr = document.createElement('tr');
    tr.dataset.uav = u.id;
    if (u.lost) tr.className = 'uav-lost';
    const id = cell(String(u.id));
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = `#${uavColour(u.id).toString(16).padStart(6, '0')}`;
    id.prepend(sw);
    const plan = u.plan_id ? `#${u.plan_id} ${u.waypoint_index ?? 0}/${u.plan_waypoints ?? 0}` : '—';
    const flown = cell(`${(u.distance_flown_m ?? 0).toFixed(1)} m`, 'num');
    flown.dataset.value = String(u.distance_flown_m ?? 0);
    tr.append(id, cell(u.status || '—'), flown, cell(int(u.frames), 'num'), cell(plan));
    body.append(tr);
  }
}

// round: the /viewpoints body; plan: the last `plan` event (per-UAV length and utility).
export function renderPlanner(round, plan) {
  if (round && typeof round.ms === 'number') {
    setText('pl-last',
      `${round.ms.toFixed(0)} ms · t=${(round.t ?? 0).toFixed(1)} s · ` +
      `${round.viewpoints?.length ?? 0} vp · ${round.clusters?.length ?? 0} clusters`, round.ms);
  }
  const rows = $('pl-stages');
  rows.replaceChildren();
  const add = (name, value) => {
    const tr = document.createElement('tr');
    tr.append(cell(name), cell(value));
    rows.append(tr);
  };
  if (round && round.ms_by_stage) {
    for (const [name, ms] of Object.entries(round.ms_by_stage)) add(name, `${Number(ms).toFixed(1)} ms`);
  }
  if (plan && Array.isArray(plan.uavs)) {
    for (const p of plan.uavs) {
      add(`UAV ${p.uav} path`,
        `${Number(p.length_m).toFixed(1)} m · ${p.clusters?.length ?? 0} cl · u=${Number(p.utility).toFixed(3)}`);
    }
  }
}

let hideTimer = null;

// Refusals stay until the next action; confirmations fade after a few seconds.
export function showControlMessage(text, kind) {
  const el = $('control-msg');
  el.textContent = text;
  el.className = `control-msg ${kind}`;
  el.dataset.kind = kind;
  el.hidden = false;
  clearTimeout(hideTimer);
  if (kind === 'ok') hideTimer = setTimeout(() => { el.hidden = true; }, 6000);
}

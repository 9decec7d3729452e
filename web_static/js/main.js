// The dashboard: keeps the page in step with gsd through the event stream, fetching the heavier
// resources (mesh, ISEs, UAV poses) on its own rate-limited schedule.
import { EventStream, HttpError, getBinary, getJson, postWithToken } from './api.js';
import { LineChart } from './chart.js';
import { renderPlanner, renderStatus, renderUavs, showControlMessage } from './panels.js';
import { parsePly } from './ply.js';
import { View3D } from './view3d.js';

const $ = (id) => document.getElementById(id);
const TOKEN_KEY = 'gs.token';

const view = new View3D($('view3d'));
const chart = new LineChart($('chart'), [
  { key: 'ises', label: 'ISEs left', colour: '#ff2bd6' },
  { key: 'ises_unreachable', label: 'unreachable', colour: '#8b97a6' },
  { key: 'coverage_pct', label: 'coverage %', colour: '#3ecf8e' },
]);

const state = {
  status: null,
  uavs: [],
  plans: {},        // uav id -> [[x,y,z], ...]
  round: null,      // last /viewpoints
  planEvent: null,  // last `plan` event
  meshDirty: false,
  isesDirty: false,
  meshAt: -1e9,
  meshMinIntervalMs: 2500,
  isesAt: -1e9,
  uavsAt: -1e9,
  uavStamps: new Map(),  // uav id -> stamp_ns of the state shown
  inFlight: new Set(),
  meshFramesAt: -1,
  statusAt: -1e9,   // when a status last arrived (event or fetch)
  errors: [],       // fetch failures, shown in the info line instead of thrown
};

// Everything a test may want to read, in one place.
window.gsDashboard = { view, chart, state, get events() { return stream.count; } };

function note(err, what) {
  if (err instanceof HttpError && err.status === 404) return;  // nothing there yet
  state.errors.push(`${what}: ${err.message}`);
  if (state.errors.length > 5) state.errors.shift();
}

async function once(key, fn) {
  if (state.inFlight.has(key)) return;
  state.inFlight.add(key);
  try {
    await fn();
  } catch (err) {
    note(err, key);
  } finally {
    state.inFlight.delete(key);
  }
}

function applyStatus(s, { force = false } = {}) {
  const prev = state.status;
  if (prev && !force) {
    // Replayed history after a reconnect arrives older than what is shown: skip it.
    if (s.sim_time_s < prev.sim_time_s || (s.step ?? 0) < (prev.step ?? 0)) return;
  }
  if (prev && (s.sim_time_s < prev.sim_time_s - 1e-9 || s.scenario !== prev.scenario)) {
    // A new mission (gsd restarted): drop what was drawn from the old one.
    chart.clear();
    view.resetHistory();
    state.uavStamps.clear();
    state.meshFramesAt = -1;
  }
  if (prev && prev.state !== s.state) {
    // The mission began or ended: the fleet's last word and the last plan are worth a look.
    state.uavsAt = -1e9;
    refreshPlan();
  }
  state.status = s;
  state.statusAt = performance.now();
  renderStatus(s);
  if (s.bounds) view.setBounds(s.bounds.min, s.bounds.max);
  chart.add(s.sim_time_s, s);
  if (s.frames_integrated !== state.meshFramesAt && s.frames_integrated > 0) state.meshDirty = true;
  if (!prev || s.ises !== prev.ises || s.frames_integrated !== prev.frames_integrated) state.isesDirty = true;
}

async function refreshStatus() {
  await once('status', async () => applyStatus(await getJson('/status'), { force: true }));
}

async function refreshUavs() {
  state.uavsAt = performance.now();
  await once('uavs', async () => {
    applyUavs(await getJson('/uavs'));
  });
}

// UAV rows, markers and trails from a /uavs answer or a `uavs` event (gsd sends one every 5 s
// of sim time, so trails do not depend on how often this page polls). A list older than what
// is shown (an event replayed after a reconnect, a fetch overtaken by an event) is skipped, so
// that a trail never steps back.
function applyUavs(uavs) {
  if (!Array.isArray(uavs)) return;
  if (uavs.some((u) => (u.stamp_ns ?? 0) < (state.uavStamps.get(u.id) ?? -Infinity))) return;
  for (const u of uavs) state.uavStamps.set(u.id, u.stamp_ns ?? 0);
  state.uavs = uavs;
  renderUavs(uavs);
  for (const u of uavs) {
    if (u.T_W_B) view.setUav(u.id, u.T_W_B.translation, u.T_W_B.rotation, u.lost);
  }
  view.setPaths(state.plans, currentPositions());
}

function currentPositions() {
  return new Map(state.uavs.filter((u) => u.T_W_B).map((u) => [u.id, u.T_W_B.translation]));
}

async function refreshPlan() {
  await once('plan', async () => {
    const plan = await getJson('/plan');
    const plans = {};
    for (const [id, p] of Object.entries(plan)) {
      plans[id] = (p.waypoints || []).map((w) => [w.x, w.y, w.z]);
    }
    state.plans = plans;
    view.setPaths(plans, currentPositions());
  });
  await once('viewpoints', async () => {
    const round = await getJson('/viewpoints');
    state.round = round;
    view.setViewpoints(round.viewpoints || [], round.clusters || []);
    renderPlanner(round, state.planEvent);
  });
}

async function refreshIses() {
  state.isesDirty = false;
  state.isesAt = performance.now();
  await once('ises', async () => {
    const ises = await getJson('/ises');
    view.setIses(ises.centres || [], ises.voxel || 0.3);
  });
}

async function refreshMesh() {
  // The whole PLY, at most every few seconds, and slower when big meshes take long to fetch.
  state.meshDirty = false;
  const frames = state.status ? state.status.frames_integrated : 0;
  await once('mesh', async () => {
    const t0 = performance.now();
    const buf = await getBinary('/mesh.ply');
    view.setMesh(parsePly(buf));
    state.meshFramesAt = frames;
    state.meshAt = performance.now();
    state.meshMinIntervalMs = Math.max(2500, 5 * (state.meshAt - t0));
  });
}

function tick() {
  const now = performance.now();
  const s = state.status;
  const active = s && (s.state === 'running' || (s.state === 'waiting' && s.uavs_registered > 0));
  // Nothing is polled while the stream is down: gsd is gone, and the reconnect resyncs.
  if (stream.live && now - state.uavsAt > (active ? 500 : 4000)) refreshUavs();
  // gsd sends status every few sim seconds; when its clock stands still (waiting, a fleet
  // that stopped answering, a long planning round) the panels would go stale: poll instead.
  if (stream.live && now - state.statusAt > 1000) refreshStatus();
  if (state.isesDirty && now - state.isesAt > 1500) refreshIses();
  // Only ask for a mesh once something is mapped (before that it is an empty PLY anyway).
  if (state.meshDirty && s && s.blocks > 0 && now - state.meshAt > state.meshMinIntervalMs) {
    refreshMesh();
  }
  const st = view.stats;
  $('view-info').textContent =
    `mesh ${st.triangles.toLocaleString('en-US')} tris · ${st.ises} ISEs · ${st.viewpoints} viewpoints · ` +
    `${st.clusters} clusters · ${stream.count} events` + (state.errors.length ? ` · ${state.errors.at(-1)}` : '');
}

function resyncAll() {
  refreshStatus();
  refreshUavs();
  refreshPlan();
  state.isesDirty = true;
  state.meshDirty = true;
}

const stream = new EventStream({
  status: (s) => applyStatus(s),
  mission: (m) => {
    if (state.status) renderStatus({ ...state.status, state: m.state, reason: m.reason });
    refreshStatus();
  },
  frame: () => {
    state.meshDirty = true;
  },
  plan: (p) => {
    state.planEvent = p;
    renderPlanner(state.round, p);
    refreshPlan();
  },
  uav: () => {
    refreshUavs();
    refreshStatus();
  },
  uavs: (list) => {
    state.uavsAt = performance.now();
    applyUavs(list);
  },
  uav_refused: (r) => showControlMessage(`UAV refused: ${r.reason || JSON.stringify(r)}`, 'error'),
}, {
  onState: (c) => {
    const el = $('conn');
    el.dataset.conn = c;
    el.textContent = c === 'live' ? 'live' : c === 'connecting' ? 'connecting…' : 'reconnecting…';
  },
  onOpen: () => resyncAll(),
});

// --- controls -----------------------------------------------------------------------------

function askToken() {
  const dlg = $('token-dialog');
  const input = $('token-input');
  input.value = '';
  return new Promise((resolve) => {
    const done = (value) => {
      $('token-form').removeEventListener('submit', onSubmit);
      $('token-cancel').removeEventListener('click', onCancel);
      dlg.removeEventListener('cancel', onCancel);
      if (dlg.open) dlg.close();
      resolve(value);
    };
    const onSubmit = (e) => {
      e.preventDefault();
      done(input.value.trim() || null);
    };
    const onCancel = (e) => {
      e.preventDefault();
      done(null);
    };
    $('token-form').addEventListener('submit', onSubmit);
    $('token-cancel').addEventListener('click', onCancel);
    dlg.addEventListener('cancel', onCancel);
    dlg.showModal();
    input.focus();
  });
}

async function control(action) {
  let token = sessionStorage.getItem(TOKEN_KEY);
  if (!token) {
    token = await askToken();
    if (!token) return;
  }
  try {
    const s = await postWithToken(`/mission/${action}`, token);
    sessionStorage.setItem(TOKEN_KEY, token);
    showControlMessage(`Mission ${action}: accepted by gsd`, 'ok');
    if (s && s.state) applyStatus(s, { force: true });
  } catch (err) {
    if (err instanceof HttpError && err.status === 401) {
      sessionStorage.removeItem(TOKEN_KEY);  // ask again next time
      showControlMessage(`Refused by gsd: ${err.message} (401). Press ${action} to enter it again.`, 'error');
    } else if (err instanceof HttpError) {
      showControlMessage(`Mission ${action} failed: ${err.message} (${err.status})`, 'error');
    } else {
      showControlMessage(`Mission ${action} failed: ${err.message}`, 'error');
    }
  }
}

$('btn-start').addEventListener('click', () => control('start'));
$('btn-stop').addEventListener('click', () => control('stop'));

const toggles = {
  'tg-mesh': 'mesh', 'tg-ises': 'ises', 'tg-viewpoints': 'viewpoints', 'tg-clusters': 'clusters',
  'tg-paths': 'paths', 'tg-trails': 'trails', 'tg-bounds': 'bounds',
};
for (const [id, layer] of Object.entries(toggles)) {
  const box = $(id);
  view.setVisible(layer, box.checked);
  box.addEventListener('change', () => view.setVisible(layer, box.checked));
}

stream.start();
setInterval(tick, 250);

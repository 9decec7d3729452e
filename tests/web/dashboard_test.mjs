// Browser test of the dashboard against a real mission: gsd + two uav-sim processes on a DDS
// domain/partition of their own, Debian's Chromium driven by playwright-core.
//
//   node tests/web/dashboard_test.mjs [OUT_DIR]     (env GS_BIN_DIR, GS_SOURCE_DIR)
//
// Each step prints "ok" or "FAIL" with its time; screenshots and process logs go to OUT_DIR.
import { mkdirSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { decodePng, pixelStats } from './png.mjs';
import { pause, resume, startGsd, startUav, stopAll } from './procs.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const sourceDir = process.env.GS_SOURCE_DIR || path.resolve(here, '../..');
const binDir = process.env.GS_BIN_DIR || path.join(sourceDir, 'build/bin');
const outDir = path.resolve(process.argv[2] || process.env.GS_WEB_OUT || 'web-test-out');
const chromiumPath = process.env.GS_CHROMIUM || '/usr/bin/chromium';
const scenario = path.join(sourceDir, 'sim_clients/scenarios/box_small.yaml');
const TOKEN = `web-test-${process.pid}`;
const DOMAIN = 150 + (process.pid % 80);  // 150..229: clear of the other tests' defaults
const PARTITION = `web-${process.pid}-${Date.now()}`;

// playwright-core (pinned to 1.49, which declares Node.js >= 18: Debian 12's nodejs is 18) needs
// a Chromium to drive; without one the test is skipped (ctest SKIP_RETURN_CODE 77) with the
// reason, rather than failing on a machine that lacks it.
if (Number(process.versions.node.split('.')[0]) < 18) {
  console.log(`SKIP: Node.js ${process.versions.node} is older than the 18 playwright-core needs`);
  process.exit(77);
}
if (!existsSync(chromiumPath)) {
  console.log(`SKIP: no Chromium at ${chromiumPath} (install the Debian package chromium)`);
  process.exit(77);
}

function requireFromDashboard(name) {
  const pkg = path.join(sourceDir, 'web_static/package.json');
  try {
    return createRequire(pkg)(name);
  } catch (e) {
    throw new Error(`${name} not installed in web_static/node_modules: run scripts/install-deps.sh (npm ci) — ${e.message}`);
  }
}

for (const [what, p] of [['chromium', chromiumPath], ['gsd', path.join(binDir, 'gsd')], ['uav-sim', path.join(binDir, 'uav-sim')]]) {
  if (!existsSync(p)) {
    console.error(`dashboard test: ${what} not found at ${p} (install-deps.sh installs chromium; build gsd and uav-sim)`);
    process.exit(1);
  }
}
const { chromium } = requireFromDashboard('playwright-core');

rmSync(outDir, { recursive: true, force: true });
mkdirSync(path.join(outDir, 'logs'), { recursive: true });

const t0 = Date.now();
const results = [];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function check(cond, message) {
  if (!cond) throw new Error(message);
}

async function step(name, fn) {
  const s = Date.now();
  try {
    await fn();
    results.push({ name, ok: true, ms: Date.now() - s });
    console.log(`ok   ${name} (${((Date.now() - s) / 1000).toFixed(1)} s)`);
  } catch (e) {
    results.push({ name, ok: false, ms: Date.now() - s, error: e.message });
    console.log(`FAIL ${name}: ${e.message}`);
    throw e;
  }
}

async function waitFor(what, fn, timeoutMs = 20000, everyMs = 100) {
  const end = Date.now() + timeoutMs;
  let last;
  while (Date.now() < end) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      last = e.message;
    }
    await sleep(everyMs);
  }
  throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what}${last ? ` (last: ${JSON.stringify(last)})` : ''}`);
}

async function api(base, p) {
  const res = await fetch(new URL(`api/v1/${p}`, base));
  if (!res.ok) throw new Error(`GET ${p}: HTTP ${res.status}`);
  return res.json();
}

// What the page shows, read from the DOM (text and the raw value kept beside it).
async function shown(page) {
  return page.evaluate(() => {
    const el = (id) => document.getElementById(id);
    const read = (id) => ({ text: el(id).textContent, value: el(id).dataset.value });
    return {
      state: read('st-state'), sim: read('st-sim-time'), frames: read('st-frames-integrated'),
      ises: read('st-ises'), blocks: read('st-blocks'), replans: read('st-replans'), uavs: read('st-uavs'),
      badge: el('mission-state').textContent, conn: el('conn').dataset.conn,
    };
  });
}

const num = (text) => Number(String(text).replace(/[^0-9.\-]/g, ''));

function mismatches(d, s) {
  const bad = [];
  const eq = (name, got, want) => { if (got !== want) bad.push(`${name}: shown ${JSON.stringify(got)}, API ${JSON.stringify(want)}`); };
  eq('state', d.state.value, s.state);
  eq('badge', d.badge, s.state);
  eq('sim time', d.sim.text, `${s.sim_time_s.toFixed(1)} s`);
  eq('frames integrated', num(d.frames.text), s.frames_integrated);
  eq('ISEs left', num(d.ises.text), s.ises);
  eq('map blocks', num(d.blocks.text), s.blocks);
  eq('replans', num(d.replans.text), s.replans);
  eq('UAVs active', Number(d.uavs.value), s.uavs_active);
  return bad;
}

// Shown numbers equal /api/v1/status (allowing the page a few seconds to catch up).
async function expectShownEqualsStatus(page, base, timeoutMs = 10000) {
  await waitFor('the panels to equal /api/v1/status', async () => {
    const s = await api(base, 'status');
    const bad = mismatches(await shown(page), s);
    return bad.length === 0 ? true : bad.join('; ');
  }, timeoutMs, 250);
}

async function viewStats(page, file) {
  const buf = await page.locator('#view3d').screenshot(file ? { path: file } : {});
  return pixelStats(decodePng(buf));
}

// ---------------------------------------------------------------------------------------------
const consoleLog = [];
let phase = 'load';
const allowed = {
  // The wrong-token step: the browser reports the refused POST as a failed resource load.
  'wrong-token': (m) => /status of 401/.test(m.text),
  // gsd is down between the stop and its restart: the event stream's reconnects are refused.
  outage: (m) => /ERR_CONNECTION_REFUSED|ERR_EMPTY_RESPONSE|ERR_CONNECTION_RESET|ERR_INCOMPLETE_CHUNKED_ENCODING/.test(m.text),
};

let browser;
const procs = {};
let exitCode = 1;
try {
  procs.gsd = await startGsd({
    binDir, config: scenario, uavs: 3, token: TOKEN, domain: DOMAIN, partition: PARTITION,
    outDir: path.join(outDir, 'mission'), logDir: path.join(outDir, 'logs'), tag: 'first',
    // Short sim steps give the live checks time; --linger keeps the final state up to compare.
    extra: ['--step', '0.025', '--lost-timeout', '300', '--liveliness-lease', '300', '--start-timeout', '300', '--seed', '7', '--linger', '600'],
  });
  const base = procs.gsd.url;
  console.log(`gsd at ${base} (DDS domain ${DOMAIN}, partition ${PARTITION})`);

  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-quic',
      '--no-first-run', '--disable-component-update', '--disable-sync',
      // No GPU: WebGL through ANGLE's software renderer.
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  // A fresh context is a fresh, empty profile (Playwright gives each launch its own user-data-dir).
  const context = await browser.newContext({ viewport: { width: 1366, height: 768 } });
  const page = await context.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') consoleLog.push({ phase, text: m.text(), url: m.location().url });
  });
  page.on('pageerror', (e) => consoleLog.push({ phase, text: `uncaught: ${e.message}`, url: '' }));
  let statusRequests = 0;
  page.on('request', (r) => { if (new URL(r.url()).pathname === '/api/v1/status') statusRequests++; });

  await step('page loads from gsd, event stream live, three.js renders with WebGL', async () => {
    await page.goto(base);
    await page.waitForSelector('#conn[data-conn="live"]', { timeout: 15000 });
    const gl = await page.evaluate(() => {
      const r = window.gsDashboard.view.renderer;
      return { webgl: !!r.getContext(), canvas: r.domElement.width * r.domElement.height };
    });
    check(gl.webgl && gl.canvas > 0, `no WebGL canvas: ${JSON.stringify(gl)}`);
  });

  let baseline;
  await step('waiting mission: panels equal /api/v1/status', async () => {
    await expectShownEqualsStatus(page, base);
    check((await api(base, 'status')).state === 'waiting', 'gsd should be waiting for its fleet');
  });

  await step('WebGL canvas is not blank (bounds box and grid drawn)', async () => {
    baseline = await viewStats(page, path.join(outDir, 'view-waiting.png'));
    check(baseline.notClear > 0.003, `only ${(100 * baseline.notClear).toFixed(2)} % of the view differs from the clear colour`);
  });

  await step('a wrong token is refused visibly and changes nothing', async () => {
    phase = 'wrong-token';
    await page.click('#btn-start');
    await page.waitForSelector('#token-dialog[open]');
    await page.fill('#token-input', 'not-the-token');
    await page.click('#token-ok');
    const msg = page.locator('#control-msg[data-kind="error"]');
    await msg.waitFor({ state: 'visible', timeout: 5000 });
    const text = await msg.textContent();
    check(/401/.test(text) && /refused/i.test(text), `refusal message was '${text}'`);
    check((await api(base, 'status')).state === 'waiting', 'mission state changed after a refused start');
    check(await page.evaluate(() => sessionStorage.getItem('gs.token')) === null, 'a refused token was kept');
    await sleep(300);
    phase = 'run';
  });

  await step('two uav-sim processes register and appear in the UAV panel', async () => {
    for (const id of [0, 1]) {
      procs[`uav${id}`] = startUav({ binDir, id, scenario, domain: DOMAIN, partition: PARTITION, logDir: path.join(outDir, 'logs') });
    }
    await waitFor('two UAV rows', async () => (await page.locator('#uav-rows tr[data-uav]').count()) === 2, 30000);
    check((await api(base, 'status')).uavs_registered === 2, '/status should count 2 registered UAVs');
  });

  await step('start with the right token (asked once, kept in sessionStorage)', async () => {
    await page.click('#btn-start');
    await page.waitForSelector('#token-dialog[open]');
    await page.fill('#token-input', TOKEN);
    await page.click('#token-ok');
    await page.locator('#control-msg[data-kind="ok"]').waitFor({ timeout: 5000 });
    check(await page.evaluate(() => sessionStorage.getItem('gs.token')) !== null, 'token not kept for the session');
    await waitFor('state running', async () => (await shown(page)).badge !== 'waiting', 10000);
  });

  await step('shown numbers change as server-sent events arrive (no /status fetch in between)', async () => {
    await waitFor('a change of sim time / frames driven by an event', async () => {
      const r0 = statusRequests;
      const d0 = await shown(page);
      for (let i = 0; i < 30; i++) {
        await sleep(100);
        const d1 = await shown(page);
        if (statusRequests !== r0) return false;  // a fetch happened: start over
        if (d1.sim.text !== d0.sim.text || d1.frames.text !== d0.frames.text) {
          return d1.state.value === 'running';
        }
      }
      return false;
    }, 60000, 0);
  });

  // DDS liveliness (3 s lease) marks a silent UAV lost, so a pause must stay short: freeze,
  // wait for gsd to stand still, compare within the window, resume; retried a few times.
  async function pausedComparison() {
    const s0 = await waitFor('frames integrated and ISEs found', async () => {
      const s = await api(base, 'status');
      if (s.state !== 'running') throw new Error(`mission ended (${s.state}: ${s.reason}) before it could be paused`);
      return s.frames_integrated >= 2 && s.ises > 0 ? s : false;
    }, 60000, 20);
    pause(procs.uav0);
    pause(procs.uav1);
    const tp = Date.now();
    try {
      let prev = s0;
      let stable = null;
      while (!stable && Date.now() - tp < 1400) {
        await sleep(120);
        const s = await api(base, 'status');
        if (s.step === prev.step && s.frames_integrated === prev.frames_integrated && s.ises === prev.ises &&
            s.frames_queued === 0 && s.replans === prev.replans) stable = s;
        prev = s;
      }
      if (!stable) return 'gsd did not stand still';
      const [uavs, ises] = [await api(base, 'uavs'), await api(base, 'ises')];
      let why = '';
      while (Date.now() - tp < 2500) {
        const bad = mismatches(await shown(page), stable);
        const rows = await page.evaluate(() => [...document.querySelectorAll('#uav-rows tr[data-uav]')].map((tr) => ({
          id: Number(tr.dataset.uav), status: tr.children[1].textContent, flown: Number(tr.children[2].dataset.value),
        })));
        for (const u of uavs) {
          const r = rows.find((x) => x.id === u.id);
          if (!r || r.status !== u.status || Math.abs(r.flown - u.distance_flown_m) > 1e-9) {
            bad.push(`UAV ${u.id}: shown ${JSON.stringify(r)}, API ${u.status} ${u.distance_flown_m} m`);
          }
        }
        const st = await page.evaluate(() => window.gsDashboard.view.stats);
        if (st.ises !== ises.count) bad.push(`view holds ${st.ises} ISEs, API ${ises.count}`);
        if (!bad.length) return { stable, ises: ises.count };
        why = bad.join('; ');
        await sleep(100);
      }
      return why;
    } finally {
      resume(procs.uav0);
      resume(procs.uav1);
    }
  }

  await step('paused mid-mission (SIGSTOP; the lockstep clock waits): panels equal /status, UAV rows /uavs, view /ises', async () => {
    const reasons = [];
    for (let attempt = 0; attempt < 4; attempt++) {
      const r = await pausedComparison();
      if (typeof r === 'object') {
        console.log(`     paused at sim ${r.stable.sim_time_s.toFixed(2)} s, ${r.stable.frames_integrated} frames, ${r.ises} ISEs (attempt ${attempt + 1})`);
        return;
      }
      reasons.push(r);
      await sleep(1000);
    }
    throw new Error(reasons.join(' | '));
  });

  await step('the ISE toggle shows and hides the ISEs (pixel check)', async () => {
    const on = await viewStats(page);
    const onPx = on.magenta * on.pixels;
    check(onPx >= 20, `only ${onPx} ISE-coloured pixels with the toggle on`);
    await page.uncheck('#tg-ises');
    await sleep(200);
    const off = await viewStats(page);
    const offPx = off.magenta * off.pixels;
    check(offPx <= Math.max(3, onPx * 0.02), `${offPx} ISE-coloured pixels left with the toggle off (on: ${onPx})`);
    await page.check('#tg-ises');
    await sleep(200);
    const again = await viewStats(page);
    const againPx = again.magenta * again.pixels;
    // The mission runs on meanwhile, so the ISE set may have shrunk: some must be back.
    check(againPx >= 20, `ISEs did not come back (${againPx} px; ${onPx} before)`);
    console.log(`     ISE pixels: on ${Math.round(onPx)}, off ${Math.round(offPx)}, on again ${Math.round(againPx)}`);
  });

  await step('mission completes by itself; gsd lingers; the page shows the final state', async () => {
    await waitFor('state complete', async () => {
      const st = await api(base, 'status');
      if (st.state === 'aborted') throw new Error(`mission aborted: ${st.reason}`);
      return st.state === 'complete';
    }, 240000, 500);
    // gsd writes its outputs just after it declares the mission complete.
    await waitFor('gsd to write metrics.json', async () => existsSync(path.join(outDir, 'mission', 'metrics.json')), 15000, 200);
    await waitFor('the complete badge', async () => (await shown(page)).badge === 'complete', 10000);
    await expectShownEqualsStatus(page, base, 10000);
    const [startOff, stopOff] = [await page.isDisabled('#btn-start'), await page.isDisabled('#btn-stop')];
    check(startOff && stopOff, 'start/stop should be disabled once the mission is over');
  });

  await step('final map: view holds exactly the PLY\'s triangles and /ises, UAV rows equal /uavs', async () => {
    const res = await fetch(new URL('api/v1/mesh.ply', base));
    check(res.ok, `mesh.ply: HTTP ${res.status}`);
    const head = Buffer.from(await res.arrayBuffer()).toString('latin1', 0, 512);
    const faces = Number((head.match(/element face (\d+)/) || [])[1]);
    check(faces > 0, 'mesh.ply has no faces');
    const ises = await api(base, 'ises');
    const uavs = await api(base, 'uavs');
    await waitFor('the final mesh and ISEs in the view', async () => {
      const st = await page.evaluate(() => window.gsDashboard.view.stats);
      return st.triangles === faces && st.ises === ises.count ? true : { ...st, faces, ises: ises.count };
    }, 15000, 250);
    check(uavs.length === 2 && uavs.every((u) => u.distance_flown_m > 0), 'both UAVs should have flown');
    await waitFor('UAV rows equal to /api/v1/uavs', async () => {
      const rows = await page.evaluate(() => [...document.querySelectorAll('#uav-rows tr[data-uav]')].map((tr) => ({
        id: Number(tr.dataset.uav), status: tr.children[1].textContent, flown: Number(tr.children[2].dataset.value),
      })));
      const bad = uavs.filter((u) => {
        const r = rows.find((x) => x.id === u.id);
        return !r || r.status !== u.status || r.flown !== u.distance_flown_m;
      });
      return bad.length ? JSON.stringify({ rows, api: uavs.map((u) => [u.id, u.status, u.distance_flown_m]) }) && false : true;
    }, 12000, 250);
    // Trails grow from gsd's `uavs` events (every 5 s of sim time) as well as from fetches, so
    // a mission that runs fast in wall time still leaves one point per event; each ends where
    // its UAV is.
    const trails = await page.evaluate(() => [...window.gsDashboard.view.trails.entries()].map(
      ([id, t]) => ({ id, n: t.points.length, last: t.points[t.points.length - 1] })));
    check(trails.length === 2 && trails.every((t) => t.n > 5), `flown trails ${JSON.stringify(trails)}`);
    for (const u of uavs) {
      const t = trails.find((x) => x.id === u.id);
      const p = u.T_W_B.translation;
      check(t && Math.hypot(t.last[0] - p[0], t.last[1] - p[1], t.last[2] - p[2]) < 0.06,
        `trail of UAV ${u.id} should end at its position ${JSON.stringify(p)}: ${JSON.stringify(t)}`);
    }
    await sleep(300);
    const px = await viewStats(page, path.join(outDir, 'view-final.png'));
    check(px.grey > baseline.grey + 0.01, `mesh not visible: grey share ${px.grey.toFixed(4)} vs ${baseline.grey.toFixed(4)} empty`);
    console.log(`     ${faces} triangles, ${ises.count} ISEs left, flown ${uavs.map((u) => u.distance_flown_m.toFixed(1)).join(' / ')} m`);
  });

  await step('screenshots for people; laptop and tablet widths, nothing overflows', async () => {
    await page.check('#tg-viewpoints');
    await page.check('#tg-clusters');
    await sleep(300);
    await page.screenshot({ path: path.join(outDir, 'dashboard.png') });
    for (const vp of [{ width: 1366, height: 768 }, { width: 820, height: 1180 }, { width: 1180, height: 820 }]) {
      await page.setViewportSize(vp);
      await sleep(400);
      const lay = await page.evaluate(() => ({
        overflow: document.documentElement.scrollWidth - document.documentElement.clientWidth,
        view: document.getElementById('view3d').getBoundingClientRect().height,
        panels: document.querySelector('.panels').getBoundingClientRect().width,
      }));
      check(lay.overflow <= 0, `${vp.width}x${vp.height}: page ${lay.overflow}px wider than the window`);
      check(lay.view >= 300 && lay.panels >= 300, `${vp.width}x${vp.height}: view ${lay.view}px high, panels ${lay.panels}px wide`);
    }
    await page.setViewportSize({ width: 820, height: 1180 });
    await sleep(300);
    await page.screenshot({ path: path.join(outDir, 'dashboard-tablet.png'), fullPage: true });
    await page.setViewportSize({ width: 1366, height: 768 });
  });

  await step('gsd killed and restarted on the same port: the page reconnects and shows the new mission', async () => {
    phase = 'outage';
    procs.gsd.child.kill('SIGKILL');  // it lingers in a sleep; this is also what a crash looks like
    await procs.gsd.exited;
    await page.waitForSelector('#conn[data-conn="reconnecting"]', { timeout: 10000 });
    procs.gsd2 = await startGsd({
      binDir, config: scenario, uavs: 1, port: procs.gsd.port, token: TOKEN, domain: DOMAIN,
      partition: `${PARTITION}-2`, outDir: path.join(outDir, 'mission2'), logDir: path.join(outDir, 'logs'), tag: 'restart',
      extra: ['--start-timeout', '300'],
    });
    await page.waitForSelector('#conn[data-conn="live"]', { timeout: 30000 });
    phase = 'after-restart';
    await expectShownEqualsStatus(page, procs.gsd2.url, 12000);
    check((await shown(page)).sim.text === '0.0 s', 'sim time of the new mission should be 0');
    const st = await page.evaluate(() => ({ ...window.gsDashboard.view.stats, trails: window.gsDashboard.view.trails.size,
      chart: window.gsDashboard.chart.series[0].points.length }));
    check(st.triangles === 0 && st.trails === 0 && st.chart <= 1, `old mission still drawn: ${JSON.stringify(st)}`);
  });

  await step('stop from the dashboard (token from sessionStorage, no second prompt) aborts gsd', async () => {
    phase = 'outage';  // a stopped gsd exits: its event stream ends mid-chunk
    await page.click('#btn-stop');
    check(!(await page.locator('#token-dialog[open]').count()), 'asked for the token again');
    await page.locator('#control-msg[data-kind="ok"]').filter({ hasText: 'stop' }).waitFor({ timeout: 5000 });
    const exit = await Promise.race([procs.gsd2.exited, sleep(30000).then(() => null)]);
    check(exit && exit.code === 3, `gsd should exit 3 (aborted), got ${JSON.stringify(exit)}`);
  });

  await step('no console errors (beyond the refused POST and the outage, which are expected)', async () => {
    const unexpected = consoleLog.filter((m) => !(allowed[m.phase] && allowed[m.phase](m)));
    check(unexpected.length === 0, unexpected.map((m) => `[${m.phase}] ${m.text} ${m.url}`).join(' | '));
    check(consoleLog.some((m) => m.phase === 'wrong-token'), 'the refused POST left no trace: was it sent?');
  });
  exitCode = 0;
} catch (e) {
  if (!results.length || results[results.length - 1].ok) console.log(`FAIL setup: ${e.message}`);
  exitCode = 1;
} finally {
  if (browser) await browser.close().catch(() => {});
  await stopAll();
  const passed = results.filter((r) => r.ok).length;
  writeFileSync(path.join(outDir, 'results.json'), JSON.stringify({ results, console: consoleLog, seconds: (Date.now() - t0) / 1000 }, null, 2));
  console.log(`dashboard test: screenshots and logs in ${outDir}; ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  console.log(`${passed} passed, ${results.length - passed} failed`);
  process.exit(exitCode);
}

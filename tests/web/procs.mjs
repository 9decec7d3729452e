// Real processes for the dashboard test: gsd and uav-sim, logged to files in the build tree,
// always stopped at the end (also when the test fails half way).
import { spawn } from 'node:child_process';
import { createWriteStream } from 'node:fs';
import path from 'node:path';

const children = new Set();

function track(name, child, logPath) {
  const log = createWriteStream(logPath);
  child.stdout.pipe(log);
  child.stderr.pipe(log);
  const info = { name, child, logPath, exitCode: null, signal: null, stopped: false };
  info.exited = new Promise((resolve) => {
    child.on('exit', (code, signal) => {
      info.exitCode = code;
      info.signal = signal;
      children.delete(info);
      resolve({ code, signal });
    });
  });
  children.add(info);
  return info;
}

export async function startGsd({ binDir, config, uavs, port = 0, token, domain, partition, outDir, logDir, tag, extra = [] }) {
  const args = [
    '--config', config, '--uavs', String(uavs), '--http', `127.0.0.1:${port}`, '--token', token,
    '--domain', String(domain), '--partition', partition, '--out', outDir, ...extra,
  ];
  const child = spawn(path.join(binDir, 'gsd'), args, { stdio: ['ignore', 'pipe', 'pipe'] });
  const info = track('gsd', child, path.join(logDir, `gsd-${tag}.log`));
  info.args = args;
  const url = await new Promise((resolve, reject) => {
    let seen = '';
    const timer = setTimeout(() => reject(new Error(`gsd did not print its address in 20 s (log ${info.logPath})`)), 20000);
    child.stdout.on('data', (d) => {
      seen += d.toString();
      const m = seen.match(/gsd: listening on (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`gsd exited (${code}) before listening; log ${info.logPath}`));
    });
  });
  info.url = url;
  info.port = Number(new URL(url).port);
  return info;
}

export function startUav({ binDir, id, scenario, domain, partition, logDir }) {
  // A long liveliness lease (as gsd gets): the test freezes UAVs with SIGSTOP on purpose.
  const args = ['--id', String(id), '--scenario', scenario, '--domain', String(domain), '--partition', partition,
    '--liveliness-lease', '300'];
  const child = spawn(path.join(binDir, 'uav-sim'), args, { stdio: ['ignore', 'pipe', 'pipe'] });
  return track(`uav-sim ${id}`, child, path.join(logDir, `uav-sim-${id}.log`));
}

// SIGSTOP freezes a uav-sim; in lockstep the station's clock then waits for it, so the mission
// stands still and its numbers can be compared exactly.
export function pause(info) {
  info.child.kill('SIGSTOP');
  info.stopped = true;
}

export function resume(info) {
  info.child.kill('SIGCONT');
  info.stopped = false;
}

export async function stopAll() {
  const waits = [];
  for (const info of [...children]) {
    if (info.stopped) info.child.kill('SIGCONT');
    info.child.kill('SIGTERM');
    const t = setTimeout(() => info.child.kill('SIGKILL'), 4000);
    waits.push(info.exited.then(() => clearTimeout(t)));
  }
  await Promise.all(waits);
}

// What the compass-web tests share: the programs as child processes (signalled by pid, killed when
// the test ends), DDS on the loopback profile in a domain of this process, polling with a deadline.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';
import { createRequire } from 'node:module';

export const SOURCE_DIR = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
export const BIN = process.env.COMPASS_BIN_DIR || path.join(SOURCE_DIR, 'build/bin');
export const DEPS = process.env.WEB_TEST_DEPS || path.join(SOURCE_DIR, 'build/web-test-deps');
export const ARTIFACTS = process.env.WEB_TEST_ARTIFACTS || path.join(path.dirname(BIN), 'test-artifacts/web');
// Other work trees may run the same tests at once: a domain and device ids of this process.
export const DOMAIN = 1 + (process.pid % 200);
export const HOST = 'web' + process.pid;
const LOOPBACK = 'file://' + path.join(SOURCE_DIR, 'deploy/cyclonedds/loopback.xml');
export const ENV = { ...process.env, CYCLONEDDS_URI: LOOPBACK };

export const requireDep = createRequire(path.join(DEPS, 'node_modules') + '/');

export const scratch = fs.mkdtempSync(path.join(process.env.TMPDIR || '/tmp', `compass-web-test-${process.pid}-`));
fs.mkdirSync(ARTIFACTS, { recursive: true });

const children = new Set();
function killAll() {
  for (const c of children) {
    try { process.kill(c.pid, 'SIGTERM'); } catch { /* gone already */ }
  }
}
process.on('exit', killAll);
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => { killAll(); process.exit(130); });

export function log(...args) {
  console.log(`[${new Date().toISOString().slice(11, 23)}]`, ...args);
}

// A child process with its stdout/stderr kept in files under the scratch directory.
export function start(name, program, args, { lines } = {}) {
  const out = fs.openSync(path.join(scratch, name + '.err'), 'w');
  const child = spawn(path.join(BIN, program), args, { env: ENV, stdio: ['ignore', lines ? 'pipe' : 'ignore', out] });
  children.add(child);
  child.exited = new Promise((resolve) => child.on('exit', (code, signal) => {
    children.delete(child);
    resolve({ code, signal });
  }));
  child.stderrText = () => fs.readFileSync(path.join(scratch, name + '.err'), 'utf8');
  if (lines) readline.createInterface({ input: child.stdout }).on('line', lines);
  return child;
}

export async function stop(child) {
  if (!children.has(child)) return child.exited;
  process.kill(child.pid, 'SIGTERM');
  const timer = setTimeout(() => { try { process.kill(child.pid, 'SIGKILL'); } catch { /* gone */ } }, 10000);
  const r = await child.exited;
  clearTimeout(timer);
  return r;
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Polls f (sync or async) every 100 ms until it returns a truthy value; throws after timeoutMs.
export async function waitFor(what, f, timeoutMs) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await f();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what}`);
    await sleep(100);
  }
}

// compassd with N simulated compasses in this process's domain; ids HOST/sim0...
export function startCompassd(name, { devices, hostname = HOST, commands = false, simArgs = [] }) {
  const config = path.join(scratch, name + '.toml');
  fs.writeFileSync(config, `[dds]\ndomain = ${DOMAIN}\n[commands]\nenabled = ${commands}\n`);
  return start(name, 'compassd', ['--simulate', String(devices), '--config', config, '--hostname', hostname,
    ...simArgs.map((a) => '--sim-arg=' + a)]);
}

// compass-web on a free port; resolves with the child and its base URL once it serves.
export async function startWeb(name, args = []) {
  const child = start(name, 'compass-web', ['--listen', '127.0.0.1:0', '--domain', String(DOMAIN), ...args]);
  const url = await waitFor('compass-web to listen', () => {
    const m = child.stderrText().match(/serving (http:\/\/127\.0\.0\.1:\d+)\//);
    if (!m && !children.has(child)) throw new Error('compass-web exited: ' + child.stderrText());
    return m && m[1];
  }, 15000);
  child.url = url;
  return child;
}

// HOST and DEVICE attitude samples from DDS as compass-echo prints them, with their arrival time here.
export function startAttitudeEcho(name) {
  const samples = [];
  const child = start(name, 'compass-echo', ['--topic', 'attitude', '--json', '--domain', String(DOMAIN)], {
    lines: (line) => {
      try {
        samples.push({ at: Date.now(), s: JSON.parse(line) });
      } catch { /* a partial line at exit */ }
      if (samples.length > 200000) samples.splice(0, 100000);
    },
  });
  child.samples = samples;
  return child;
}

export async function getJson(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return r.json();
}

export function angleDiff(a, b) {
  return Math.abs(((a - b + 540) % 360) - 180);
}

let failures = 0;
export function check(ok, what) {
  if (ok) {
    log('ok  ', what);
  } else {
    failures++;
    log('FAIL', what);
  }
}
export function finish() {
  if (failures) {
    log(`${failures} check(s) failed; logs in ${scratch}`);
    process.exitCode = 1;
  } else {
    log('all checks passed');
    fs.rmSync(scratch, { recursive: true, force: true });
  }
}

// Benchmark (prints figures, asserts nothing about speed): compassd --simulate N → compass-web →
// the fleet page in Chromium. Over a 10 s window: frames the page drew per second, the page's
// main-thread busy share (DevTools Performance.getMetrics TaskDuration), and the CPU share of
// compass-web and compassd (from /proc). BENCH_DEVICES="16 64" picks the fleet sizes.
import fs from 'node:fs';
import {
  check, finish, getJson, log, requireDep, sleep, startCompassd, startWeb, stop, waitFor,
} from './lib.mjs';

const { chromium } = requireDep('playwright-core');
const ticks = 100;  // USER_HZ of /proc/PID/stat
const cpuSeconds = (pid) => {
  const f = fs.readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
  return (Number(f[11]) + Number(f[12])) / ticks;  // utime stime
};
// compassd and its compass-sim child (alive, so not in compassd's cutime).
const treeCpuSeconds = (pid) => {
  let kids = [];
  try {
    kids = fs.readFileSync(`/proc/${pid}/task/${pid}/children`, 'utf8').trim().split(/\s+/).filter(Boolean);
  } catch { /* no children file: count compassd alone */ }
  return cpuSeconds(pid) + kids.reduce((sum, k) => sum + cpuSeconds(k), 0);
};

const results = [];
for (const n of (process.env.BENCH_DEVICES || '16 64').split(/\s+/).map(Number)) {
  const daemon = startCompassd(`compassd-${n}`, { devices: n, hostname: `bench${process.pid}` });
  const web = await startWeb(`compass-web-${n}`);
  // BENCH_CHROMIUM_ARGS: extra switches, e.g. --disable-gpu (software canvas instead of SwiftShader GL).
  const extra = (process.env.BENCH_CHROMIUM_ARGS || '').split(/\s+/).filter(Boolean);
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--no-sandbox', ...extra] });
  try {
    await waitFor(`${n} devices STREAMING`, async () => (await getJson(web.url + '/api/devices'))
      .filter((d) => d.link_state === 'STREAMING').length === n, 120000);
    const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Performance.enable');
    await page.goto(web.url + '/');
    await page.waitForFunction((k) => document.querySelectorAll('[data-device-id]').length === k, n, { timeout: 60000 });
    await sleep(3000);
    const sample = async () => ({
      t: Date.now() / 1000,
      frames: await page.evaluate(() => window.compassFrames),
      task: (await cdp.send('Performance.getMetrics')).metrics.find((m) => m.name === 'TaskDuration').value,
      web: cpuSeconds(web.pid),
      daemon: treeCpuSeconds(daemon.pid),
    });
    const a = await sample();
    await sleep(10000);
    const b = await sample();
    const dt = b.t - a.t;
    const r = {
      devices: n,
      page_fps: +((b.frames - a.frames) / dt).toFixed(1),
      page_main_thread_busy: +((b.task - a.task) / dt).toFixed(3),
      compass_web_cpu: +((b.web - a.web) / dt).toFixed(3),
      compassd_and_sims_cpu: +((b.daemon - a.daemon) / dt).toFixed(3),
    };
    log(JSON.stringify(r));
    results.push(r);
  } finally {
    await browser.close();
    await stop(web);
    await stop(daemon);
  }
}
check(results.length > 0, 'measured');
console.log(JSON.stringify(results));
finish();

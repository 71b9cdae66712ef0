// compass-web end to end in a real browser (Playwright driving the system's Chromium):
// compassd --simulate 3 → DDS → compass-web → the fleet page. Three cards appear whose headings
// agree within 1° with the HOST attitude samples on DDS (compared while the compass is still: the
// simulator turns fast), with the contract's fields; an unplugged device turns DISCONNECTED and
// back; the device page's charts fill; a recording downloads as CSV; commands are hidden for a
// daemon that refuses them and, for one that accepts them, a confirmed command gets its reply.
// No console errors, no request to another origin. Screenshots go to the build's test-artifacts.
import fs from 'node:fs';
import path from 'node:path';
import {
  ARTIFACTS, HOST, angleDiff, check, finish, log, requireDep, sleep, start, startAttitudeEcho, startCompassd, startWeb,
  stop, waitFor,
} from './lib.mjs';

const { chromium } = requireDep('playwright-core');
const ids = [0, 1, 2].map((i) => `${HOST}/sim${i}`);
// Late enough that the page is up and the heading comparison has run (a slow machine starts slowly).
const UNPLUG = { device: 'sim1', at: 70, for: 8 };

// static12: 5 s holds between 3 s moves, so every compass is still now and then.
const daemon = startCompassd('compassd', {
  devices: 3, simArgs: ['--profile=static12', `--unplug=${UNPLUG.device}:${UNPLUG.at}:${UNPLUG.for}`],
});
const echo = startAttitudeEcho('echo');
const web = await startWeb('compass-web', ['--commands']);
log('compass-web at', web.url);

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--no-sandbox'] });
const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
const page = await context.newPage();
const consoleErrors = [], foreign = [];
const origin = new URL(web.url).origin;
page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
page.on('pageerror', (e) => consoleErrors.push(String(e)));
context.on('request', (r) => {
  const u = new URL(r.url());
  if (u.protocol !== 'data:' && u.protocol !== 'blob:' && u.origin !== origin && u.origin !== origin.replace('http', 'ws')) foreign.push(r.url());
});
page.on('dialog', (d) => d.accept());  // the commands' confirmations

try {
  await page.goto(web.url + '/');
  await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: 20000 });
  check(true, 'the fleet page sets body.dataset.ready = "1"');

  // Three cards, each live.
  const cardState = () => page.evaluate((wanted) => wanted.map((id) => {
    const card = document.querySelector(`[data-device-id="${CSS.escape(id)}"]`);
    if (!card) return null;
    const f = (name) => card.querySelector(`[data-field="${name}"]`)?.textContent ?? null;
    return { id, heading: f('heading'), ref: f('heading-ref'), roll: f('roll'), pitch: f('pitch'), link: f('link-state') };
  }), ids);
  await waitFor('three STREAMING cards', async () => (await cardState()).every((c) => c && c.link === 'STREAMING'), 40000);
  check(true, 'three cards appear and turn STREAMING');
  // Every link state a card shows, as it changes (the unplug must not be missed between polls).
  await page.evaluate(() => {
    window.linkHistory = {};
    setInterval(() => {
      for (const card of document.querySelectorAll('[data-device-id]')) {
        const h = (window.linkHistory[card.dataset.deviceId] ||= []);
        const s = card.querySelector('[data-field="link-state"]').textContent;
        if (h[h.length - 1] !== s) h.push(s);
      }
    }, 50);
  });

  // Headings against DDS, only while a compass is still (its HOST heading moved < 0.3° over 1.5 s).
  const compared = new Map(ids.map((id) => [id, 0]));
  let worst = 0, badRef = 0, badFormat = 0;
  const end = Date.now() + 60000;
  while (Date.now() < end && [...compared.values()].some((n) => n < 3)) {
    const shown = await cardState();
    const t = Date.now();
    for (const c of shown) {
      if (!c || c.link !== 'STREAMING') continue;
      const recent = echo.samples.filter((x) => x.s.device_id === c.id && x.s.source === 'HOST' && x.at > t - 1500 && x.at <= t);
      if (recent.length < 20) continue;
      const value = (s) => ((s.flags & 0x10000) ? s.heading_true_deg : s.heading_magnetic_deg);
      const last = recent[recent.length - 1].s;
      if (!recent.every((x) => angleDiff(value(x.s), value(last)) < 0.3 && angleDiff(x.s.roll_deg, last.roll_deg) < 0.3 &&
                                Math.abs(x.s.pitch_deg - last.pitch_deg) < 0.3)) continue;
      if (!/^\d{1,3}\.\d$/.test(c.heading) || !/^-?\d{1,3}\.\d$/.test(c.roll) || !/^-?\d{1,2}\.\d$/.test(c.pitch)) badFormat++;
      const d = angleDiff(Number(c.heading), value(last));
      worst = Math.max(worst, d);
      if (c.ref !== ((last.flags & 0x10000) ? 'TRUE' : 'MAGNETIC')) badRef++;
      if (d > 1.0) log(`${c.id}: shown ${c.heading}, DDS ${value(last).toFixed(2)} (still)`);
      if (Math.abs(Number(c.roll) - last.roll_deg) > 1.0 || Math.abs(Number(c.pitch) - last.pitch_deg) > 1.0) {
        log(`${c.id}: roll/pitch shown ${c.roll}/${c.pitch}, DDS ${last.roll_deg.toFixed(2)}/${last.pitch_deg.toFixed(2)}`);
        worst = Math.max(worst, 99);
      }
      compared.set(c.id, compared.get(c.id) + 1);
    }
    await sleep(300);
  }
  log('still comparisons per device:', JSON.stringify(Object.fromEntries(compared)), 'worst', worst.toFixed(3));
  check([...compared.values()].every((n) => n >= 3), 'each card compared with DDS at least 3 times while still');
  check(worst <= 1.0, `shown heading/roll/pitch within 1° of the HOST attitude on DDS (worst ${worst.toFixed(2)}°)`);
  check(badRef === 0, 'heading-ref says TRUE exactly when the sample is referenced to true north');
  check(badFormat === 0, 'heading, roll and pitch are shown with one decimal');
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  await page.screenshot({ path: path.join(ARTIFACTS, 'fleet.png'), fullPage: true });

  // The unplugged device turns DISCONNECTED, then back to STREAMING; the others stay live.
  const unplugged = `${HOST}/${UNPLUG.device}`;
  const history = (id) => page.evaluate((i) => window.linkHistory[i] || [], id);
  await waitFor(`${unplugged} DISCONNECTED`, async () => (await history(unplugged)).includes('DISCONNECTED'), 120000);
  check(true, `${unplugged}'s card turns DISCONNECTED while unplugged`);
  const current = await page.textContent(`[data-device-id="${unplugged}"] [data-field="link-state"]`);
  if (current === 'DISCONNECTED') await page.screenshot({ path: path.join(ARTIFACTS, 'fleet-unplugged.png'), fullPage: true });
  else log('(the replug came before the screenshot: no fleet-unplugged.png)');
  await waitFor(`${unplugged} STREAMING again`, async () => {
    const h = await history(unplugged);
    return h.lastIndexOf('STREAMING') > h.indexOf('DISCONNECTED');
  }, 40000);
  check(true, `${unplugged}'s card turns STREAMING again after the replug: ${(await history(unplugged)).join(' → ')}`);
  check((await history(ids[0])).join() === 'STREAMING' && (await history(ids[2])).join() === 'STREAMING',
        'the other cards stay STREAMING all along');

  // The device page: charts fill, a recording downloads as CSV, commands hidden (refused by compassd).
  await page.goto(web.url + '/device/' + encodeURIComponent(ids[0]));
  await page.waitForFunction(() => document.body.dataset.ready === '1', null, { timeout: 20000 });
  const points = () => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('canvas[data-chart]')]
    .map((c) => [c.dataset.chart, Number(c.dataset.points)])));
  await page.click('#record-start');
  await waitFor('every chart to receive data', async () => Object.values(await points()).every((n) => n > 20), 30000);
  const p = await points();
  log('chart points after the wait:', JSON.stringify(p));
  check(Object.keys(p).length >= 10 && Object.values(p).every((n) => n > 20), 'every device chart receives data');
  await sleep(2000);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#record-stop')]);
  const csv = fs.readFileSync(await download.path(), 'utf8').trim().split('\n');
  check(csv[0].startsWith('sample_time_ms,stream,source,') && csv.length > 100 &&
        csv.some((l) => l.includes(',raw_imu,')) && csv.some((l) => l.includes(',attitude,HOST,')),
        `the recording downloads as CSV (${csv.length - 1} rows)`);
  check(await page.locator('#commands').isHidden(), 'commands are hidden for a daemon that refuses them');
  await page.screenshot({ path: path.join(ARTIFACTS, 'device.png'), fullPage: true });
  const before = (await points()).accel;
  await page.click('#clear');
  // New samples keep coming (50 Hz): the window restarts from a few points.
  const after = await waitFor('the plots to clear', async () => { const n = (await points()).accel; return n < before / 2 && n + 1; }, 10000)
    .catch(() => 0);
  check(after > 0, `clear empties the plots (${before} points before, ${after - 1} after)`);

  // A daemon that accepts commands: the panel shows, a confirmed command gets the device's ACK.
  const cmdHost = HOST + 'c';
  const daemon2 = startCompassd('compassd-commands', { devices: 1, hostname: cmdHost, commands: true });
  await page.goto(web.url + '/device/' + encodeURIComponent(cmdHost + '/sim0'));
  await waitFor('the commands panel', async () => page.locator('#commands').isVisible(), 30000);
  check(true, 'commands are shown for a daemon that accepts them');
  await waitFor('the device STREAMING', async () => (await page.textContent('#link-state')) === 'STREAMING', 30000);
  await page.click('#cmd-info');
  const reply = await waitFor('the command reply', async () => page.evaluate(() => document.querySelector('#replies li')?.dataset.result), 15000);
  check(reply === 'ACK', `GET_INFO confirmed and answered: ${reply}`);
  await page.screenshot({ path: path.join(ARTIFACTS, 'device-commands.png'), fullPage: true });
  check(/command GET_INFO #\d+ to \S+ from browser 127\.0\.0\.1:\d+: ACK/.test(web.stderrText()), 'the command is logged with the browser\'s address');
  await stop(daemon2);
  await waitFor('the second daemon\'s device to go', async () => {
    const r = await fetch(web.url + '/api/devices').then((x) => x.json());
    return !r.some((d) => d.device_id.startsWith(cmdHost + '/'));
  }, 20000);
  check(true, 'a stopped daemon\'s device leaves /api/devices');

  check(consoleErrors.length === 0, `no console errors${consoleErrors.length ? ` (${consoleErrors.length}): ` + consoleErrors.slice(0, 3).join(' | ') : ''}`);
  check(foreign.length === 0, `no request to another origin${foreign.length ? ': ' + foreign.join(' ') : ''}`);
} catch (e) {
  check(false, String(e.stack || e));
  await page.screenshot({ path: path.join(ARTIFACTS, 'failure.png'), fullPage: true }).catch(() => {});
} finally {
  await browser.close();
  const r = await stop(web);
  check(r.code === 0, 'compass-web exits 0 on SIGTERM');
  await stop(echo);
  await stop(daemon);
  log('screenshots in', ARTIFACTS);
  finish();
}

// compass-web's server side without a browser: /metrics passes `promtool check metrics` (lint
// warnings count) with every listed family per device; /api/devices; 404 for unknown URLs; a
// cross-origin WebSocket refused; malformed HTTP requests and WebSocket frames close only their
// own connection (logged) while the server keeps serving; a browser that stops reading is
// dropped and counted; a bind failure names the address and the reason; --commands off loopback
// without a token is refused.
import crypto from 'node:crypto';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import {
  DEPS, HOST, check, finish, getJson, log, scratch, sleep, start, startCompassd, startWeb, stop, waitFor,
} from './lib.mjs';

const id = `${HOST}/sim0`;
const daemon = startCompassd('compassd', { devices: 1 });
// The highest display rate: a stalled browser's queue fills sooner.
const web = await startWeb('compass-web', ['--display-rate', '60']);
const { port } = new URL(web.url);

// One raw TCP exchange: sends bytes, resolves with everything received until the server closes
// (or timeoutMs passes: closed false).
function raw(bytes, { timeoutMs = 5000, onData } = {}) {
  return new Promise((resolve) => {
    const s = net.connect(Number(port), '127.0.0.1');
    const chunks = [];
    const timer = setTimeout(() => { s.destroy(); resolve({ data: Buffer.concat(chunks), closed: false }); }, timeoutMs);
    s.on('connect', () => { for (const b of [].concat(bytes)) s.write(b); });
    s.on('data', (d) => { chunks.push(d); if (onData) onData(s, Buffer.concat(chunks)); });
    s.on('error', () => {});
    s.on('close', () => { clearTimeout(timer); resolve({ data: Buffer.concat(chunks), closed: true }); });
  });
}

function upgrade(extra = '') {
  const key = crypto.randomBytes(16).toString('base64');
  return `GET /ws HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
         `Sec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\n${extra}\r\n`;
}

// A client frame (masked, as RFC 6455 requires of clients) unless mask is false.
function frame(opcode, payload, { mask = true, fin = true, rsv = 0 } = {}) {
  const p = Buffer.from(payload);
  const head = [((fin ? 0x80 : 0) | (rsv << 4) | opcode), (mask ? 0x80 : 0) | (p.length < 126 ? p.length : 126)];
  const ext = p.length < 126 ? Buffer.alloc(0) : Buffer.from([p.length >> 8, p.length & 255]);
  const key = mask ? crypto.randomBytes(4) : Buffer.alloc(0);
  const body = mask ? Buffer.from(p.map((b, i) => b ^ key[i % 4])) : p;
  return Buffer.concat([Buffer.from(head), ext, key, body]);
}

const alive = async () => (await fetch(web.url + '/api/devices')).ok;

try {
  await waitFor(`${id} STREAMING on /api/devices`, async () => {
    const list = await getJson(web.url + '/api/devices');
    return list.some((d) => d.device_id === id && d.link_state === 'STREAMING' && d.heading_magnetic_deg !== null &&
                            d.pressure_pa !== null);
  }, 40000);
  const devices = await getJson(web.url + '/api/devices');
  const d = devices.find((x) => x.device_id === id);
  check(['frames_ok', 'crc_errors', 'frames_lost', 'sequence_gaps', 'reconnects', 'link_load', 'divergence_deg',
    'heading_accuracy_deg', 'temperature_c', 'pressure_pa', 'sample_age_s'].every((k) => k in d) && d.frames_ok > 0,
    '/api/devices: one object per device with its device_id and the figures');

  // /metrics: promtool clean, every family present for the device.
  const metricsResponse = await fetch(web.url + '/metrics');
  const metrics = await metricsResponse.text();
  fs.writeFileSync(path.join(scratch, 'metrics.txt'), metrics);
  check(metricsResponse.headers.get('content-type').startsWith('text/plain; version=0.0.4'), '/metrics content type is the text exposition format');
  const promtool = spawnSync(path.join(DEPS, 'promtool'), ['check', 'metrics'], { input: metrics, encoding: 'utf8' });
  check(promtool.status === 0 && (promtool.stdout + promtool.stderr).trim() === '',
        `promtool check metrics: clean (exit ${promtool.status}${(promtool.stdout + promtool.stderr).trim() ? ': ' + (promtool.stdout + promtool.stderr).trim() : ''})`);
  const families = ['compass_frames_ok_total', 'compass_crc_errors_total', 'compass_frames_lost_total', 'compass_sequence_gaps_total',
    'compass_reconnects_total', 'compass_link_load_ratio', 'compass_divergence_degrees', 'compass_heading_accuracy_degrees',
    'compass_temperature_celsius', 'compass_pressure_pascals', 'compass_sample_age_seconds'];
  const esc = id.replace(/[.*+?^${}()|[\]\\]/g, '\\$&');
  const missing = families.filter((f) => !new RegExp(`^# HELP ${f} .+\\n# TYPE ${f} (counter|gauge)\\n(.*\\n)*${f}\\{device_id="${esc}"\\} \\S+$`, 'm').test(metrics));
  check(missing.length === 0, `every listed family with HELP, TYPE and a device_id sample${missing.length ? ': missing ' + missing.join(' ') : ''}`);
  check(new RegExp(`^compass_link_state\\{device_id="${esc}",state="STREAMING"\\} 1$`, 'm').test(metrics) &&
        new RegExp(`^compass_link_state\\{device_id="${esc}",state="DISCONNECTED"\\} 0$`, 'm').test(metrics),
        'compass_link_state{state="STREAMING"} 1, the other states 0');
  check(metrics.split('\n').filter((l) => l && !l.startsWith('#')).every((l) => /^compass_[a-z_]+\{device_id="/.test(l)),
        'every sample is prefixed compass_ and carries a device_id label');

  // Unknown URLs.
  const statuses = await Promise.all(['/nope', '/device/', '/static/', '/static/../index.html', '/api', '/metrics/x']
    .map(async (u) => (await fetch(web.url + u)).status));
  check(statuses.every((s) => s === 404), `unknown URLs get 404 (${statuses.join(' ')})`);
  check((await fetch(web.url + '/device/' + encodeURIComponent(id))).status === 200, 'a device page is served');
  check((await fetch(web.url + '/', { method: 'POST', body: 'x' })).status === 405, 'POST is refused with 405');

  // Cross-origin WebSocket, and a foreign Host on a loopback listener.
  let r = await raw(upgrade('Origin: http://evil.example\r\n'));
  check(r.data.toString().startsWith('HTTP/1.1 403'), 'a WebSocket from another origin gets 403');
  r = await raw(`GET / HTTP/1.1\r\nHost: rebound.example:${port}\r\n\r\n`, { timeoutMs: 2000 });
  check(r.data.toString().startsWith('HTTP/1.1 403'), 'a request naming a non-loopback Host gets 403 on a loopback listener');
  r = await raw(upgrade(`Origin: http://127.0.0.1:${port}\r\n`), { timeoutMs: 1500 });
  check(r.data.toString().startsWith('HTTP/1.1 101'), 'a same-origin WebSocket is accepted');
  check(r.data.includes(Buffer.from('"t":"hello"')), 'the server says hello first');

  // Malformed HTTP: each closes its own connection, the server goes on.
  const hostile = {
    'garbage request line': 'GARBAGE\x00\x01\r\n\r\n',
    'header over the limit': `GET / HTTP/1.1\r\nHost: x\r\nX-Big: ${'a'.repeat(20000)}\r\n\r\n`,
    'body over the limit': `POST / HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 1000000\r\n\r\n${'b'.repeat(100000)}`,
    'bad chunked body': 'POST / HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n\r\nZZZ\r\n',
    'bad version': 'GET / HTTP/9.9.9\r\nHost: 127.0.0.1\r\n\r\n',
  };
  for (const [what, bytes] of Object.entries(hostile)) {
    r = await raw(bytes);
    check(r.closed && await alive(), `${what}: connection closed (${r.data.toString().split('\r\n')[0] || 'no answer'}), server serving`);
  }
  // Malformed WebSocket frames after a good handshake.
  const wsHostile = {
    'unmasked client frame': frame(1, '{"op":"watch"}', { mask: false }),
    'reserved bits set': frame(1, '{"op":"watch"}', { rsv: 4 }),
    'not JSON': frame(1, 'hello?'),
    'unknown op': frame(1, '{"op":"explode"}'),
    'binary frame': frame(2, Buffer.from([1, 2, 3])),
    'oversized message': frame(1, 'x'.repeat(20000)),
    'invalid UTF-8 text': frame(1, Buffer.from([0x7b, 0xff, 0xfe, 0x7d])),
    'bad opcode': frame(5, 'x'),
  };
  for (const [what, bytes] of Object.entries(wsHostile)) {
    let sent = false;
    r = await raw(upgrade(), {
      onData: (s, all) => {
        if (!sent && all.includes(Buffer.from('\r\n\r\n'))) {
          sent = true;
          s.write(bytes);
        }
        if (all.includes(Buffer.from([0x88, 0x02, 0x03, 0xf0]))) s.destroy();
      },
    });
    // Either the TCP connection ends, or (for a frame that parsed but says nothing the page would
    // say) the server starts the closing handshake with 1008 policy violation.
    const policyClose = r.data.includes(Buffer.from([0x88, 0x02, 0x03, 0xf0]));
    check((r.closed || policyClose) && await alive(), `WebSocket ${what}: ${policyClose ? 'closing handshake 1008' : 'connection closed'}, server serving`);
  }
  const errLog = web.stderrText();
  check(/malformed request/.test(errLog) && /bad WebSocket input|connection closed/.test(errLog), 'malformed input is logged');

  // A browser that watches a device and never reads: dropped and counted; others unaffected.
  const stalled = net.connect(Number(port), '127.0.0.1');
  stalled.on('error', () => {});
  await new Promise((res) => stalled.on('connect', res));
  stalled.write(upgrade());
  stalled.write(frame(1, JSON.stringify({ op: 'watch', device: id })));
  stalled.pause();
  const dropped = await waitFor('the stalled browser to be dropped', async () => (await getJson(web.url + '/api/server')).browsers_dropped >= 1, 120000)
    .catch(() => false);
  check(dropped, 'a browser that stops reading is dropped and counted (/api/server browsers_dropped)');
  check(/does not keep up: dropped/.test(web.stderrText()), 'the drop is logged');
  stalled.destroy();
  check(await alive(), 'the server goes on serving after the drop');

  // Commands are checked server-side too: without --commands, with a wrong token, and for a
  // device whose daemon refuses them (this compassd runs without commands).
  const commandReply = async (url, message) => {
    const u = new URL(url);
    let sent = false;
    const r = await new Promise((resolve) => {
      const s = net.connect(Number(u.port), '127.0.0.1');
      let all = Buffer.alloc(0);
      const timer = setTimeout(() => { s.destroy(); resolve(all.toString('latin1')); }, 8000);
      s.on('connect', () => s.write(upgrade().replace(`127.0.0.1:${port}`, u.host)));
      s.on('error', () => {});
      s.on('data', (d) => {
        all = Buffer.concat([all, d]);
        if (!sent && all.includes(Buffer.from('\r\n\r\n'))) {
          sent = true;
          s.write(frame(1, JSON.stringify(message)));
        }
        if (all.includes(Buffer.from('"t":"reply"'))) { clearTimeout(timer); s.destroy(); resolve(all.toString('latin1')); }
      });
    });
    const m = r.match(/\{"t":"reply"[^}]*\}/);
    return m ? JSON.parse(m[0]) : null;
  };
  const getInfo = { op: 'command', device: id, kind: 'GET_INFO', browser_request: 7 };
  let reply = await commandReply(web.url, getInfo);
  check(reply && reply.result === 'REFUSED' && /without --commands/.test(reply.message), `no --commands: refused (${reply && reply.message})`);
  const tokenFile = path.join(scratch, 'token');
  fs.writeFileSync(tokenFile, 'a-token-of-enough-length\n');
  const guarded = await startWeb('compass-web-token', ['--commands', '--token-file', tokenFile]);
  await waitFor(`${id} on the second compass-web`, async () => (await getJson(guarded.url + '/api/devices')).some((x) => x.device_id === id), 20000);
  reply = await commandReply(guarded.url, { ...getInfo, token: 'wrong' });
  check(reply && reply.result === 'REFUSED' && /token/.test(reply.message), `a wrong token: refused (${reply && reply.message})`);
  reply = await commandReply(guarded.url, { ...getInfo, token: 'a-token-of-enough-length' });
  check(reply && reply.result === 'REFUSED' && /does not accept commands/.test(reply.message),
        `the right token, a daemon that refuses commands: refused before DDS (${reply && reply.message})`);
  reply = await commandReply(guarded.url, { ...getInfo, kind: 'SET_RATES', imu_rate_hz: 1e9, token: 'a-token-of-enough-length' });
  check(reply && reply.result === 'REFUSED' && /imu_rate_hz: .* is outside/.test(reply.message), `a command with a rate out of range is refused (${reply && reply.message})`);
  check(/command GET_INFO to \S+ refused: wrong or missing token/.test(guarded.stderrText()), 'refusals are logged with the browser\'s address');
  await stop(guarded);

  // Start-up errors.
  const second = start('compass-web-busy', 'compass-web', ['--listen', `127.0.0.1:${port}`]);
  const busy = await second.exited;
  check(busy.code === 1 && second.stderrText().includes(`cannot listen on 127.0.0.1:${port}`) && /in use/i.test(second.stderrText()),
        `a bind failure names the address and the reason: ${second.stderrText().trim()}`);
  const open = start('compass-web-open', 'compass-web', ['--listen', '0.0.0.0:0', '--commands']);
  const refused = await open.exited;
  check(refused.code === 64 && open.stderrText().includes('needs --token-file'), '--commands on a non-loopback address needs --token-file');
  const version = spawnSync(path.join(path.dirname(DEPS), 'bin', 'compass-web'), ['--version'], { encoding: 'utf8' });
  check(/^compass-web \d+\.\d+\.\d+\n$/.test(version.stdout), `--version prints "${version.stdout.trim()}"`);
} catch (e) {
  check(false, String(e.stack || e));
} finally {
  const r = await stop(web);
  check(r.code === 0, 'compass-web exits 0 on SIGTERM');
  await stop(daemon);
  finish();
}

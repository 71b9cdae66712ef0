// The device page: 60 s strip charts of the decimated series compass-web sends for the watched
// device, its counters and DeviceInfo, a CSV recording, and (when allowed) commands.
'use strict';

const WINDOW_MS = 60000;
let deviceId = null;
try {
  deviceId = decodeURIComponent(location.pathname.slice('/device/'.length));
} catch (e) {
  deviceId = location.pathname.slice('/device/'.length);
}
document.getElementById('title').textContent = deviceId;
document.title = deviceId + ' · compass';

// A strip chart of the last 60 s: samples [t_ms, v0, v1, ...], one line per value.
class StripChart {
  constructor(key, title, unit, names, colours, opts = {}) {
    this.key = key;
    this.names = names;
    this.colours = colours;
    this.wrap = opts.wrap || false;  // heading 0..360: a fixed scale
    this.jump = opts.jump || Infinity;  // a step larger than this is a wrap (angles): no line across it
    this.data = [];
    this.canvas = el('canvas', { 'data-chart': key, 'data-points': '0' });
    const legend = el('div', { class: 'legend' });
    names.forEach((n, i) => {
      const swatch = el('span', { class: 'swatch' });
      swatch.style.background = colours[i];  // CSSOM: the page's CSP allows no inline style attribute
      legend.append(swatch, el('span', { text: n }));
    });
    this.valueLine = el('span', { class: 'chart-now muted' });
    this.node = el('section', { class: 'chart' }, el('h3', {}, el('span', { text: title + ' ' }), el('span', { class: 'muted', text: unit }), this.valueLine), legend, this.canvas);
  }
  push(t, values) {
    this.data.push([t, ...values]);
    this.dirty = true;
  }
  clear() {
    this.data = [];
    this.dirty = true;
  }
  // The canvas's CSS size, read before any chart writes to the DOM (see fitCanvas).
  measure() {
    this.size = [this.canvas.clientWidth, this.canvas.clientHeight];
  }
  draw(now) {
    if (!this.dirty) return;
    this.dirty = false;
    const start = now - WINDOW_MS;
    let drop = 0;
    while (drop < this.data.length && this.data[drop][0] < start) drop++;
    if (drop) this.data.splice(0, drop);
    this.canvas.dataset.points = String(this.data.length);
    const { ctx, w, h } = fitCanvas(this.canvas, ...(this.size || [this.canvas.clientWidth, this.canvas.clientHeight]));
    ctx.clearRect(0, 0, w, h);
    const right = 8, top = 6, bottom = 18;
    let lo = Infinity, hi = -Infinity;
    for (const row of this.data) for (let i = 1; i < row.length; i++) {
      const v = row[i];
      if (v === null) continue;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    if (this.wrap) { lo = 0; hi = 360; }
    if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-6) { lo -= 0.5; hi += 0.5; }
    const pad = this.wrap ? 0 : (hi - lo) * 0.08;
    lo -= pad; hi += pad;
    // Enough decimals that neighbouring grid labels differ; the plot starts right of the widest.
    const decimals = Math.max(0, Math.min(6, Math.ceil(-Math.log10((hi - lo) / 4))));
    const label = (v) => (Math.abs(v) < 0.5 * 10 ** -decimals ? 0 : v).toFixed(decimals);
    ctx.font = '11px system-ui, sans-serif';
    const left = 8 + Math.max(ctx.measureText(label(lo)).width, ctx.measureText(label(hi)).width);
    const x = (t) => left + (t - start) / WINDOW_MS * (w - left - right);
    const y = (v) => top + (hi - v) / (hi - lo) * (h - top - bottom);
    ctx.fillStyle = '#8ea2b8';
    ctx.strokeStyle = '#2a3948';
    ctx.lineWidth = 1;
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    for (let k = 0; k <= 4; k++) {
      const v = lo + (hi - lo) * k / 4, yy = y(v);
      ctx.beginPath(); ctx.moveTo(left, yy); ctx.lineTo(w - right, yy); ctx.stroke();
      ctx.fillText(label(v), left - 4, yy);
    }
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    for (let s = 0; s <= 60; s += 10) {
      const xx = x(start + s * 1000);
      ctx.beginPath(); ctx.moveTo(xx, top); ctx.lineTo(xx, h - bottom); ctx.stroke();
      ctx.textAlign = s === 60 ? 'right' : 'center';
      ctx.fillText(s === 60 ? 'now' : '-' + (60 - s) + ' s', s === 60 ? xx + right : xx, h - bottom + 3);
    }
    for (let i = 1; i <= this.names.length; i++) {
      ctx.strokeStyle = this.colours[i - 1];
      ctx.lineWidth = 1.3;
      ctx.beginPath();
      // A null is another series' sample (the charts mix sources): skip it. The line breaks
      // where samples stop for a second and, for angles, across the 0/360 wrap.
      let prev = null, prevT = -Infinity;
      for (const row of this.data) {
        const v = row[i];
        if (v === null) continue;
        const broken = row[0] - prevT > 1000 || (prev !== null && Math.abs(v - prev) > this.jump);
        if (broken) ctx.moveTo(x(row[0]), y(v));
        else ctx.lineTo(x(row[0]), y(v));
        prev = v;
        prevT = row[0];
      }
      ctx.stroke();
    }
    const latest = this.names.map((_, i) => { for (let k = this.data.length - 1; k >= 0; k--) if (this.data[k][i + 1] !== null) return this.data[k][i + 1]; return null; });
    setText(this.valueLine, this.data.length ? '  ' + latest.map((v) => fmt(v, v !== null && Math.abs(v) < 10 ? 3 : 1)).join(' / ') : '');
  }
}

const XYZ = ['#ff6b57', '#6bd66b', '#5aa9ff'];
const charts = {
  accel: new StripChart('accel', 'accelerometer', 'm/s²', ['x', 'y', 'z'], XYZ),
  gyro: new StripChart('gyro', 'gyroscope', 'rad/s', ['x', 'y', 'z'], XYZ),
  magMeasured: new StripChart('mag-measured', 'magnetometer as measured', 'µT', ['x', 'y', 'z'], XYZ),
  magCalibrated: new StripChart('mag-calibrated', 'magnetometer calibrated', 'µT', ['x', 'y', 'z'], XYZ),
  heading: new StripChart('heading', 'heading', '°', ['device', 'host'], ['#c792ea', '#ffd166'], { wrap: true, jump: 180 }),
  rollPitch: new StripChart('roll-pitch', 'roll / pitch', '°', ['roll device', 'pitch device', 'roll host', 'pitch host'],
    ['#f78c6c', '#89ddff', '#ffcb6b', '#82aaff'], { jump: 180 }),
  accuracy: new StripChart('accuracy', 'heading accuracy (1σ)', '°', ['device', 'host'], ['#c792ea', '#ffd166']),
  temperature: new StripChart('temperature', 'temperature', '°C', ['IMU', 'barometer'], ['#ff6b57', '#5aa9ff']),
  pressure: new StripChart('pressure', 'pressure', 'hPa', ['pressure'], ['#6bd66b']),
  altitude: new StripChart('altitude', 'altitude (barometric)', 'm', ['altitude'], ['#89ddff']),
};
const chartsNode = document.getElementById('charts');
for (const c of Object.values(charts)) chartsNode.append(c.node);

// Recording: every series sample received while it runs, as one CSV (one row per sample, the
// columns of the other streams left empty).
const CSV_COLUMNS = ['sample_time_ms', 'stream', 'source', 'heading_magnetic_deg', 'heading_true_deg', 'roll_deg', 'pitch_deg',
  'heading_accuracy_deg', 'flags', 'accel_x_m_s2', 'accel_y_m_s2', 'accel_z_m_s2', 'gyro_x_rad_s', 'gyro_y_rad_s', 'gyro_z_rad_s',
  'imu_temperature_c', 'mag_measured_x_ut', 'mag_measured_y_ut', 'mag_measured_z_ut', 'mag_calibrated_x_ut', 'mag_calibrated_y_ut',
  'mag_calibrated_z_ut', 'pressure_pa', 'baro_temperature_c', 'altitude_m'];
let recording = null;
function recordRows(m) {
  if (!recording) return;
  const blank = (n) => new Array(n).fill('');
  for (const a of m.att) recording.push([a[0], 'attitude', a[1] ? 'HOST' : 'DEVICE', ...a.slice(2, 8), ...blank(16)]);
  for (const s of m.imu) recording.push([s[0], 'raw_imu', '', ...blank(6), ...s.slice(1, 8), ...blank(9)]);
  for (const s of m.mag) recording.push([s[0], 'raw_mag', '', ...blank(13), ...s.slice(1, 7), ...blank(3)]);
  for (const s of m.env) recording.push([s[0], 'environment', '', ...blank(19), ...s.slice(1, 4)]);
  document.getElementById('record-info').textContent = recording.length + ' samples recorded';
}
document.getElementById('record-start').addEventListener('click', () => {
  recording = [];
  document.getElementById('record-start').disabled = true;
  document.getElementById('record-stop').disabled = false;
  document.getElementById('record-info').textContent = 'recording…';
});
document.getElementById('record-stop').addEventListener('click', () => {
  const rows = recording || [];
  recording = null;
  rows.sort((a, b) => a[0] - b[0]);
  const text = [CSV_COLUMNS.join(',')].concat(rows.map((r) => r.map((v) => (v === null ? '' : v)).join(','))).join('\n') + '\n';
  const a = el('a', { href: URL.createObjectURL(new Blob([text], { type: 'text/csv' })),
    download: deviceId.replace(/[^A-Za-z0-9_.-]/g, '_') + '-' + new Date().toISOString().replace(/[:.]/g, '-') + '.csv' });
  document.body.append(a);
  a.click();
  a.remove();
  document.getElementById('record-start').disabled = false;
  document.getElementById('record-stop').disabled = true;
  document.getElementById('record-info').textContent = rows.length + ' samples saved';
});
document.getElementById('clear').addEventListener('click', () => {
  for (const c of Object.values(charts)) c.clear();
  requestDraw();
});

function onSeries(m) {
  for (const a of m.att) {
    const isTrue = (a[7] & FLAG.trueHeading) !== 0 && a[3] !== null;
    const heading = isTrue ? a[3] : a[2];
    charts.heading.push(a[0], a[1] ? [null, heading] : [heading, null]);
    charts.rollPitch.push(a[0], a[1] ? [null, null, a[4], a[5]] : [a[4], a[5], null, null]);
    charts.accuracy.push(a[0], a[1] ? [null, a[6]] : [a[6], null]);
  }
  for (const s of m.imu) {
    charts.accel.push(s[0], s.slice(1, 4));
    charts.gyro.push(s[0], s.slice(4, 7));
    charts.temperature.push(s[0], [s[7], null]);
  }
  for (const s of m.mag) {
    charts.magMeasured.push(s[0], s.slice(1, 4));
    charts.magCalibrated.push(s[0], s.slice(4, 7));
  }
  for (const s of m.env) {
    charts.pressure.push(s[0], [s[1] / 100]);
    charts.temperature.push(s[0], [null, s[2]]);
    charts.altitude.push(s[0], [s[3]]);
  }
  recordRows(m);
}

let hello = null, dev = null, row = null, now = Date.now(), ready = false;
let tablesFor = null, tablesAt = 0;

function kvTable(table, pairs) {
  const rows = pairs.map(([k, v]) => el('tr', {}, el('th', { text: k }), el('td', { text: v === undefined || v === null ? '—' : String(v) })));
  table.replaceChildren(...rows);
}

function updatePanels() {
  const st = dev && dev.status, info = dev && dev.info, cal = dev && dev.calibration;
  const state = st ? st.link_state : (dev ? 'UNKNOWN' : 'ABSENT');
  const link = document.getElementById('link-state');
  setText(link, state);
  setClass(link, 'state ' + (LINK_CLASS[state] || 'wait'));
  const missing = document.getElementById('missing');
  if (missing.hidden !== !!dev) missing.hidden = !!dev;
  const h = row ? displayHeading(row) : null;
  const q = (f) => document.querySelector('#heading-line [data-field="' + f + '"]');
  setText(q('heading'), h ? fmt(h.heading) : '—');
  setText(q('heading-ref'), h ? (h.isTrue ? 'TRUE' : 'MAGNETIC') + ' (' + h.source + ')' : '');
  setText(q('roll'), h ? fmt(h.att[ATT.roll]) : '—');
  setText(q('pitch'), h ? fmt(h.att[ATT.pitch]) : '—');
  // Commands: only when compass-web allows them and this device's daemon executes them.
  const cmds = document.getElementById('commands');
  const showCommands = !!(hello && hello.commands && st && st.commands_accepted);
  if (cmds.hidden === showCommands) cmds.hidden = !showCommands;
  const tokenRow = document.getElementById('token-row');
  if (tokenRow.hidden !== !(hello && hello.token)) tokenRow.hidden = !(hello && hello.token);
  // The tables change with the status (1 Hz): rebuild them then, not on every frame.
  if (dev === tablesFor && Date.now() - tablesAt < 1000) return;
  tablesFor = dev;
  tablesAt = Date.now();
  if (st) {
    kvTable(document.getElementById('counters'), [
      ['link state', st.link_state], ['port', st.port], ['last error', st.last_error || '—'],
      ['frames ok', st.frames_ok], ['bytes received', st.bytes_received], ['CRC errors', st.crc_errors],
      ['COBS errors', st.cobs_errors], ['resyncs', st.resyncs], ['sequence gaps', st.sequence_gaps],
      ['frames lost', st.frames_lost], ['reconnects', st.reconnects], ['link load', fmt(st.link_load * 100, 1) + ' %'],
      ['divergence', fmt(st.divergence_deg, 2) + '°' + (st.divergence_warning ? ' (warning)' : '')],
      ['clock drift', fmt(st.clock_drift_ppm, 2) + ' ppm'], ['device loop load', fmt(st.device_loop_load * 100, 1) + ' %'],
      ['I2C errors', st.i2c_errors], ['dropped samples', st.dropped_samples], ['device tx dropped', st.device_tx_frames_dropped],
      ['device rx rejected', st.device_rx_frames_rejected], ['calibration', st.calibration_state],
      ['in-run calibration', st.in_run_calibration], ['foreign writers', st.foreign_writers],
      ['commands accepted', st.commands_accepted ? 'yes' : 'no'],
      ['sample age', row && row[ROW.age] !== null ? fmt(row[ROW.age], 2) + ' s' : '—'],
    ]);
  }
  if (info) {
    kvTable(document.getElementById('info'), [
      ['name', info.device_name], ['host', info.hostname], ['publisher', info.publisher], ['firmware', info.firmware_version],
      ['protocol', info.protocol_major + '.' + info.protocol_minor], ['unique id', info.unique_id_hex],
      ['boot count', info.boot_count], ['IMU chip', '0x' + info.imu_chip_id.toString(16) + ' rev ' + info.imu_revision],
      ['magnetometer chip', '0x' + info.mag_chip_id.toString(16)], ['barometer chip', '0x' + info.baro_chip_id.toString(16)],
      ['rates (Hz)', [info.imu_rate_hz, info.mag_rate_hz, info.attitude_rate_hz, info.environment_rate_hz, info.status_rate_hz]
        .map((v) => fmt(v, v % 1 ? 1 : 0)).join(' / ') + '  (IMU/mag/att/env/status)'],
      ['estimator', info.estimator_id], ['baud', info.uart_baud], ['calibration id', info.calibration_id],
      ['calibration fit', cal ? fmt(cal.fit_residual_ut, 2) + ' µT rms, coverage ' + fmt(cal.coverage * 100, 0) + ' %' : '—'],
      ['ROS 2 namespace', info.ros2_namespace || '—'],
    ]);
  }
}

const requestDraw = onNextFrame(() => {
  for (const c of Object.values(charts)) c.measure();
  for (const c of Object.values(charts)) c.draw(now);
  updatePanels();
  if (!ready && hello) {
    ready = true;
    document.body.dataset.ready = '1';
  }
});

let send = null, browserRequest = 0;
function command(kind, args, description) {
  if (!window.confirm('Send ' + description + ' to ' + deviceId + '?')) return;
  const id = ++browserRequest;
  const item = el('li', { class: 'pending', text: description + ': sent…' });
  item.dataset.request = String(id);
  document.getElementById('replies').prepend(item);
  send(Object.assign({ op: 'command', device: deviceId, kind, browser_request: id, token: document.getElementById('token').value }, args));
}
function onReply(m) {
  const item = document.querySelector('#replies li[data-request="' + m.browser_request + '"]');
  if (!item) return;
  item.className = m.result === 'ACK' ? 'ok' : 'bad';
  item.textContent = m.kind + ': ' + m.result + (m.message && m.message !== m.result ? ' — ' + m.message : '');
  item.dataset.result = m.result;
}
document.getElementById('cmd-rates').addEventListener('submit', (ev) => {
  ev.preventDefault();
  const f = new FormData(ev.target), args = {};
  for (const [k, v] of f.entries()) args[k] = Number(v);
  command('SET_RATES', args, 'SET_RATES ' + Object.values(args).join('/') + ' Hz');
});
document.getElementById('cmd-estimator').addEventListener('submit', (ev) => {
  ev.preventDefault();
  const e = new FormData(ev.target).get('estimator');
  command('SET_ESTIMATOR', { estimator: e }, 'SET_ESTIMATOR ' + e);
});
document.getElementById('cmd-calibrate').addEventListener('submit', (ev) => {
  ev.preventDefault();
  const f = new FormData(ev.target);
  command('CALIBRATION_START', { calibration: f.get('calibration'), duration_s: Number(f.get('duration_s')) },
    'CALIBRATION_START ' + f.get('calibration'));
});
document.getElementById('cmd-store').addEventListener('click', () => command('CALIBRATION_STORE', {}, 'CALIBRATION_STORE'));
document.getElementById('cmd-info').addEventListener('click', () => command('GET_INFO', {}, 'GET_INFO'));
document.getElementById('cmd-reboot').addEventListener('click', () => command('REBOOT', {}, 'REBOOT'));

send = connect({
  onOpen: (s) => s({ op: 'watch', device: deviceId }),
  onMessage: (m) => {
    if (m.t === 'hello') hello = m;
    else if (m.t === 'tick') {
      now = m.now;
      for (const d of m.dev) if (d.id === deviceId) dev = d;
      if (m.gone.includes(deviceId)) dev = null;
      row = m.rows.find((r) => r[ROW.id] === deviceId) || null;
      if (!row) dev = null;  // rows hold every device on the domain
      for (const c of Object.values(charts)) c.dirty = true;
    } else if (m.t === 'series') {
      if (m.id === deviceId) onSeries(m);
    } else if (m.t === 'reply') {
      onReply(m);
    }
    requestDraw();
  },
});

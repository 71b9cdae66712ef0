// The fleet page: one card per device, created when it appears, removed when it goes, redrawn
// once per animation frame when a tick changed it.
'use strict';

const cards = new Map();  // device_id -> card state
let firstDrawn = false;

function cardFor(id) {
  let c = cards.get(id);
  if (c) return c;
  const field = (name, cls = '') => el('span', { 'data-field': name, class: cls, text: '—' });
  const value = (label, node) => el('div', { class: 'kv-item' }, el('dt', { text: label }), el('dd', {}, node));
  c = {
    id, row: null, dev: null, dirty: true,
    f: {
      heading: field('heading', 'big'), ref: field('heading-ref', 'ref'), source: field('heading-source', 'muted'),
      roll: field('roll'), pitch: field('pitch'), link: field('link-state', 'state'),
      accuracy: field('heading-accuracy'), magnetic: field('heading-magnetic'), trueHeading: field('heading-true'),
      divergence: field('divergence'), calibration: field('calibration'), temperature: field('temperature'),
      pressure: field('pressure'), altitude: field('altitude'), frames: field('frames-ok'), crc: field('crc-errors'),
      lost: field('frames-lost'), gaps: field('sequence-gaps'), reconnects: field('reconnects'),
      load: field('link-load'), age: field('sample-age'),
    },
  };
  const link = el('a', { href: '/device/' + encodeURIComponent(id), class: 'card-title', text: id });
  c.rose = el('canvas', { class: 'rose', 'aria-label': 'compass rose' });
  c.adi = el('canvas', { class: 'adi', 'aria-label': 'attitude indicator' });
  c.warning = el('div', { class: 'warning', hidden: '' });
  const f = c.f;
  c.node = el('article', { class: 'card', 'data-device-id': id },
    el('header', {}, link, f.link),
    el('div', { class: 'instruments' }, c.rose, c.adi),
    el('div', { class: 'headline' }, f.heading, el('span', { class: 'deg', text: '°' }), f.ref, f.source),
    el('div', { class: 'attitude-line' }, 'roll ', f.roll, '°  pitch ', f.pitch, '°  ±', f.accuracy, '°'),
    c.warning,
    el('dl', { class: 'kv-grid' },
      value('magnetic', f.magnetic), value('true', f.trueHeading), value('divergence', f.divergence),
      value('calibration', f.calibration), value('temp.', f.temperature), value('pressure', f.pressure),
      value('altitude', f.altitude), value('link load', f.load), value('frames ok', f.frames),
      value('CRC errors', f.crc), value('lost', f.lost), value('gaps', f.gaps), value('reconnects', f.reconnects),
      value('age', f.age)));
  cards.set(id, c);
  insertSorted(c);
  return c;
}

function insertSorted(c) {
  const fleet = document.getElementById('fleet');
  const after = [...fleet.children].find((n) => n.dataset.deviceId > c.id);
  fleet.insertBefore(c.node, after || null);
}

function removeCard(id) {
  const c = cards.get(id);
  if (!c) return;
  c.node.remove();
  cards.delete(id);
}

function updateText(c) {
  const f = c.f, row = c.row, st = c.dev && c.dev.status;
  const h = row ? displayHeading(row) : null;
  if (h) {
    setText(f.heading, fmt(h.heading));
    setText(f.ref, h.isTrue ? 'TRUE' : 'MAGNETIC');
    setText(f.source, h.source);
    setText(f.roll, fmt(h.att[ATT.roll]));
    setText(f.pitch, fmt(h.att[ATT.pitch]));
    setText(f.accuracy, (h.att[ATT.flags] & FLAG.accuracyUnknown) ? '?' : fmt(h.att[ATT.accuracy]));
    setText(f.magnetic, fmt(h.magnetic) + '°');
    setText(f.trueHeading, h.trueHeading === null ? '—' : fmt(h.trueHeading) + '°');
  }
  if (row) {
    setText(f.temperature, fmt(row[ROW.temperature]) + ' °C');
    setText(f.pressure, row[ROW.pressure] === null ? '—' : fmt(row[ROW.pressure] / 100, 2) + ' hPa');
    setText(f.altitude, fmt(row[ROW.altitude]) + ' m');
    // Below a tenth of a second the age is the tick's phase, not news: no redraw for it.
    setText(f.age, row[ROW.age] === null ? '—' : row[ROW.age] < 0.1 ? '< 0.1 s' : fmt(row[ROW.age], 1) + ' s');
  }
  const state = st ? st.link_state : 'UNKNOWN';
  setText(f.link, state);
  // Writes only on change: even an unchanged attribute or class written back invalidates style.
  if (c.node.dataset.link !== state) c.node.dataset.link = state;
  setClass(f.link, 'state ' + (LINK_CLASS[state] || 'wait'));
  if (st) {
    setText(f.divergence, fmt(st.divergence_deg) + '°');
    setText(f.calibration, st.calibration_state + (st.in_run_calibration && st.in_run_calibration !== 'OFF' ? ' / in-run ' + st.in_run_calibration : ''));
    setText(f.frames, fmtCount(st.frames_ok));
    setText(f.crc, fmtCount(st.crc_errors));
    setText(f.lost, fmtCount(st.frames_lost));
    setText(f.gaps, fmtCount(st.sequence_gaps));
    setText(f.reconnects, fmtCount(st.reconnects));
    setText(f.load, fmt(st.link_load * 100, 0) + ' %');
    const warnings = [];
    if (st.divergence_warning) warnings.push('host and device disagree by ' + fmt(st.divergence_deg) + '°');
    if (st.duplicate_device_id) warnings.push('another daemon publishes this device_id');
    if (h && (h.att[ATT.flags] & FLAG.magDisturbance)) warnings.push('magnetic disturbance');
    if (st.last_error && state !== 'STREAMING') warnings.push(st.last_error);
    setText(c.warning, warnings.join(' · '));
    if (c.warning.hidden !== !warnings.length) c.warning.hidden = !warnings.length;
    if (c.node.classList.contains('diverged') !== !!st.divergence_warning) c.node.classList.toggle('diverged', !!st.divergence_warning);
  }
}

// The rose's dial (ticks and letters), drawn once per size and pixel ratio and shared by every card:
// a frame then only rotates an image.
let dial = null;
function dialImage(r, ratio) {
  if (dial && dial.r === r && dial.ratio === ratio) return dial.canvas;
  const size = Math.ceil(2 * r + 4);
  const canvas = document.createElement('canvas');
  canvas.width = Math.round(size * ratio);
  canvas.height = Math.round(size * ratio);
  const ctx = canvas.getContext('2d');
  ctx.scale(ratio, ratio);
  ctx.translate(size / 2, size / 2);
  for (let deg = 0; deg < 360; deg += 10) {
    const major = deg % 30 === 0;
    ctx.save();
    ctx.rotate(deg * Math.PI / 180);
    ctx.beginPath();
    ctx.moveTo(0, -r);
    ctx.lineTo(0, -r + (major ? 10 : 5));
    ctx.strokeStyle = '#9db4cc';
    ctx.lineWidth = major ? 1.5 : 1;
    ctx.stroke();
    if (deg % 90 === 0) {
      ctx.fillStyle = deg === 0 ? '#ff6b57' : '#dce6f0';
      ctx.font = 'bold 13px system-ui, sans-serif';
      ctx.textAlign = 'center';
      ctx.textBaseline = 'top';
      ctx.fillText('NESW'[deg / 90], 0, -r + 12);
    }
    ctx.restore();
  }
  dial = { r, ratio, canvas, size };
  return canvas;
}

// What drawing either instrument of card c starts with: its canvas fitted and cleared, the dial's
// radius and centre, and the heading the card shows (null before the first attitude).
function startInstrument(c, canvas, width, height) {
  const { ctx, w, h } = fitCanvas(canvas, width, height);
  ctx.clearRect(0, 0, w, h);
  return { ctx, w, h, r: Math.min(w, h) / 2 - 4, cx: w / 2, cy: h / 2, d: c.row ? displayHeading(c.row) : null };
}

// Compass rose: the card turns with the compass, a fixed lubber line at the top. The magnetic
// needle points to magnetic north, the true one (when known) to true north.
function drawRose(c, width, height) {
  const { ctx, r, cx, cy, d } = startInstrument(c, c.rose, width, height);
  ctx.save();
  ctx.translate(cx, cy);
  ctx.beginPath();
  ctx.arc(0, 0, r, 0, 2 * Math.PI);
  ctx.fillStyle = '#16202b';
  ctx.fill();
  ctx.strokeStyle = '#5d7a99';
  ctx.lineWidth = 1.5;
  ctx.stroke();
  if (d) {
    const north = d.isTrue ? d.trueHeading : d.magnetic;
    ctx.rotate(-north * Math.PI / 180);
    const image = dialImage(r, window.devicePixelRatio || 1);
    ctx.drawImage(image, -dial.size / 2, -dial.size / 2, dial.size, dial.size);
    // Needles, drawn in the card's frame: true north is at 0 on this card; magnetic north at the declination.
    const needle = (angle, colour, length, width) => {
      ctx.save();
      ctx.rotate(angle * Math.PI / 180);
      ctx.beginPath();
      ctx.moveTo(0, -length);
      ctx.lineTo(width, 0);
      ctx.lineTo(-width, 0);
      ctx.closePath();
      ctx.fillStyle = colour;
      ctx.fill();
      ctx.restore();
    };
    if (d.isTrue) {
      needle(0, '#ffd166', r * 0.55, 4);                      // true north
      needle(d.trueHeading - d.magnetic, '#ff6b57', r * 0.7, 3);  // magnetic north
    } else {
      needle(0, '#ff6b57', r * 0.7, 3);
    }
  }
  ctx.restore();
  // Lubber line: where the compass points.
  ctx.beginPath();
  ctx.moveTo(cx, cy - r - 2);
  ctx.lineTo(cx - 6, cy - r + 10);
  ctx.lineTo(cx + 6, cy - r + 10);
  ctx.closePath();
  ctx.fillStyle = '#7fd1ff';
  ctx.fill();
}

// Attitude indicator: sky and ground split by the horizon, rolled and shifted by pitch.
function drawAdi(c, width, height) {
  const { ctx, r, cx, cy, d } = startInstrument(c, c.adi, width, height);
  ctx.save();
  ctx.beginPath();
  ctx.arc(cx, cy, r, 0, 2 * Math.PI);
  ctx.clip();
  ctx.translate(cx, cy);
  const roll = d ? d.att[ATT.roll] || 0 : 0, pitch = d ? d.att[ATT.pitch] || 0 : 0;
  ctx.rotate(-roll * Math.PI / 180);
  const shift = Math.max(-r, Math.min(r, pitch * r / 45));  // 45° of pitch to the rim
  ctx.fillStyle = d ? '#2f6fa8' : '#2a3440';
  ctx.fillRect(-2 * r, -2 * r + shift, 4 * r, 2 * r);
  ctx.fillStyle = d ? '#7a5130' : '#2a3440';
  ctx.fillRect(-2 * r, shift, 4 * r, 2 * r);
  ctx.strokeStyle = '#f0f0f0';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(-2 * r, shift);
  ctx.lineTo(2 * r, shift);
  ctx.stroke();
  ctx.lineWidth = 1;
  for (const p of [-20, -10, 10, 20]) {
    const y = shift - p * r / 45, half = Math.abs(p) === 10 ? r * 0.2 : r * 0.32;
    ctx.beginPath();
    ctx.moveTo(-half, y);
    ctx.lineTo(half, y);
    ctx.stroke();
  }
  ctx.restore();
  // The fixed aircraft symbol.
  ctx.strokeStyle = '#ffd166';
  ctx.lineWidth = 3;
  ctx.beginPath();
  ctx.moveTo(cx - r * 0.55, cy);
  ctx.lineTo(cx - r * 0.15, cy);
  ctx.lineTo(cx, cy + r * 0.1);
  ctx.lineTo(cx + r * 0.15, cy);
  ctx.lineTo(cx + r * 0.55, cy);
  ctx.stroke();
  ctx.beginPath();
  ctx.arc(cx, cy, r, 0, 2 * Math.PI);
  ctx.strokeStyle = '#5d7a99';
  ctx.lineWidth = 1.5;
  ctx.stroke();
}

const requestDraw = onNextFrame(() => {
  window.compassFrames = (window.compassFrames || 0) + 1;  // frames drawn, for benchmarks
  // Reads first (sizes: one layout for all cards), then writes: interleaving them would force a
  // layout per card.
  const todo = [];
  for (const c of cards.values()) {
    if (!c.dirty) continue;
    c.dirty = false;
    const d = c.row ? displayHeading(c.row) : null;
    // The instruments only when what they show moved by a visible amount (a still compass costs nothing).
    const key = d ? [d.magnetic, d.trueHeading, d.att[ATT.roll], d.att[ATT.pitch]].map((v) => (v === null ? '' : v.toFixed(1))).join() : '';
    const size = [c.rose.clientWidth, c.rose.clientHeight, c.adi.clientWidth, c.adi.clientHeight];
    todo.push({ c, key, size });
  }
  for (const { c, key, size } of todo) {
    updateText(c);
    if (key !== c.drawnKey || size.join() !== c.drawnSize) {
      c.drawnKey = key;
      c.drawnSize = size.join();
      drawRose(c, size[0], size[1]);
      drawAdi(c, size[2], size[3]);
    }
  }
  const states = {};
  for (const c of cards.values()) {
    const s = c.dev && c.dev.status ? c.dev.status.link_state : 'UNKNOWN';
    states[s] = (states[s] || 0) + 1;
  }
  setText(document.getElementById('summary'),
    cards.size + (cards.size === 1 ? ' device' : ' devices') +
    (cards.size ? ': ' + Object.entries(states).map(([k, n]) => n + ' ' + k).join(', ') : ''));
  const empty = document.getElementById('empty');
  if (empty.hidden !== cards.size > 0) empty.hidden = cards.size > 0;
  if (!firstDrawn) {
    firstDrawn = true;
    document.body.dataset.ready = '1';
  }
});

connect({
  onOpen: () => {},
  onMessage: (m) => {
    if (m.t !== 'tick') return;
    const seen = new Set();
    for (const row of m.rows) {
      const c = cardFor(row[ROW.id]);
      c.row = row;
      c.dirty = true;
      seen.add(c.id);
    }
    for (const d of m.dev) {
      const c = cardFor(d.id);
      c.dev = d;
      c.dirty = true;
    }
    for (const id of m.gone) removeCard(id);
    for (const id of [...cards.keys()]) if (!seen.has(id)) removeCard(id);  // rows hold every device
    requestDraw();
  },
});

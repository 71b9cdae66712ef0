// Shared by the fleet and the device page: the WebSocket to compass-web (reconnecting), the
// layout of its messages, number formatting and the rule for which heading a page shows.
'use strict';

// ROW columns of a "tick" message (see clients/web/wire.hpp).
const ROW = {
  id: 0,
  host: 1, device: 7,            // each: heading_magnetic, heading_true, roll, pitch, accuracy, flags
  temperature: 13, pressure: 14, altitude: 15, age: 16,
};
const ATT = { magnetic: 0, true: 1, roll: 2, pitch: 3, accuracy: 4, flags: 5 };
const FLAG = {
  initialising: 0x0001, magDisturbance: 0x0002, magUnavailable: 0x0008, atRest: 0x0020,
  trueHeading: 0x10000, divergence: 0x20000, accuracyUnknown: 0x40000,
};
const LINK_CLASS = {
  STREAMING: 'ok', OPENING: 'wait', HANDSHAKE: 'wait', STALE: 'warn', DISCONNECTED: 'bad', INCOMPATIBLE: 'bad',
};

// The six attitude columns of one source in a row, or null.
function attitudeOf(row, source) {
  const base = source === 'HOST' ? ROW.host : ROW.device;
  if (row[base] === null && row[base + ATT.roll] === null) return null;
  return row.slice(base, base + 6);
}

// What a page shows as "the" heading: the host estimate, else the device's; true heading when
// the estimate says it is referenced to true north, else magnetic.
function displayHeading(row) {
  for (const source of ['HOST', 'DEVICE']) {
    const a = attitudeOf(row, source);
    if (!a) continue;
    const isTrue = (a[ATT.flags] & FLAG.trueHeading) !== 0 && a[ATT.true] !== null;
    return {
      source, att: a, isTrue,
      heading: isTrue ? a[ATT.true] : a[ATT.magnetic],
      magnetic: a[ATT.magnetic], trueHeading: isTrue ? a[ATT.true] : null,
    };
  }
  return null;
}

function fmt(v, digits = 1) {
  return v === null || v === undefined || !Number.isFinite(v) ? '—' : v.toFixed(digits);
}

function fmtCount(v) {
  if (v === null || v === undefined) return '—';
  if (v >= 1e9) return (v / 1e9).toFixed(2) + ' G';
  if (v >= 1e6) return (v / 1e6).toFixed(2) + ' M';
  if (v >= 1e4) return (v / 1e3).toFixed(1) + ' k';
  return String(v);
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}

function setClass(node, name) {
  if (node.className !== name) node.className = name;
}

// One WebSocket to this page's own server; reconnects with a growing pause. handlers.onMessage
// gets each parsed message, handlers.onOpen(send) after each (re)connect.
function connect(handlers) {
  const conn = document.getElementById('conn');
  let pause = 500;
  let socket = null;
  const send = (m) => {
    if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(m));
  };
  const open = () => {
    socket = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws');
    socket.onopen = () => {
      pause = 500;
      conn.textContent = 'live';
      conn.className = 'conn live';
      if (handlers.onOpen) handlers.onOpen(send);
    };
    socket.onmessage = (ev) => {
      let m;
      try {
        m = JSON.parse(ev.data);
      } catch (e) {
        console.warn('compass-web: a message that is not JSON', e);
        return;
      }
      if (m.t === 'hello') {
        const v = document.getElementById('version');
        if (v) v.textContent = m.version;
      }
      handlers.onMessage(m);
    };
    socket.onclose = () => {
      conn.textContent = 'reconnecting…';
      conn.className = 'conn down';
      setTimeout(open, pause);
      pause = Math.min(pause * 2, 8000);
    };
  };
  open();
  return send;
}

// Canvas sized for the device's pixel ratio; returns the 2-D context scaled to CSS pixels. Pass
// the CSS size when it is known: reading it after a DOM write forces a layout (per canvas).
function fitCanvas(canvas, w = canvas.clientWidth, h = canvas.clientHeight) {
  const ratio = window.devicePixelRatio || 1;
  if (canvas.width !== Math.round(w * ratio) || canvas.height !== Math.round(h * ratio)) {
    canvas.width = Math.round(w * ratio);
    canvas.height = Math.round(h * ratio);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  return { ctx, w, h };
}

// Returns a function that asks for draw() in the next animation frame: however often it is called
// before that frame, draw() runs once (a burst of messages costs one frame).
function onNextFrame(draw) {
  let requested = false;
  return () => {
    if (requested) return;
    requested = true;
    requestAnimationFrame(() => {
      requested = false;
      draw();
    });
  };
}

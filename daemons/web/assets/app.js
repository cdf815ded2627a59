// sinsd-web status page: renders the daemon's snapshots (SSE `state` events from
// /api/events) without reloading; no library, no CDN (every asset is served by
// the daemon). Each value cell carries the raw number in data-value, so that a
// test can compare it with the message it came from.
'use strict';
const $ = (id) => document.getElementById(id);
const SVG = 'http://www.w3.org/2000/svg';
const COLORS = ['#ffb000', '#3fb9ff', '#ff5fa2'];
let lastUpdate = 0;
let historySeq = -1;
let history = [];

function num(v, digits, unit) {
  return (v === null || v === undefined) ? '—' : v.toFixed(digits) + (unit || '');
}
function setValue(id, v, digits, unit, valid) {
  const el = $(id);
  el.textContent = num(v, digits, unit);
  el.dataset.value = (v === null || v === undefined) ? '' : String(v);
  el.classList.toggle('invalid', valid === false);
}
function setText(id, text) { $(id).textContent = text; }
function sigma(v, digits, unit) { return (v === null || v === undefined) ? '' : '± ' + v.toFixed(digits) + (unit || ''); }
function dm(v, pos, neg) {
  if (v === null || v === undefined) return '—';
  const a = Math.abs(v); const d = Math.floor(a); const m = (a - d) * 60;
  return d + '° ' + m.toFixed(3).padStart(6, '0') + "' " + (v >= 0 ? pos : neg);
}
function utc(ms) { return new Date(ms).toISOString().substring(11, 19); }
function el(tag, attrs, parent) {
  const e = document.createElementNS(SVG, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}

// The heading card: ticks every 5°, labels every 30°, rotated by -heading.
function buildDial() {
  const card = $('card');
  for (let d = 0; d < 360; d += 5) {
    const major = d % 30 === 0;
    const a = d * Math.PI / 180; const r1 = 100; const r2 = major ? 86 : 93;
    el('line', { x1: r1 * Math.sin(a), y1: -r1 * Math.cos(a), x2: r2 * Math.sin(a), y2: -r2 * Math.cos(a),
      class: major ? 'tick major' : 'tick' }, card);
    if (major) {
      const names = { 0: 'N', 90: 'E', 180: 'S', 270: 'W' };
      const t = el('text', { x: 74 * Math.sin(a), y: -74 * Math.cos(a), class: 'card-label',
        transform: 'rotate(' + d + ' ' + 74 * Math.sin(a) + ' ' + -74 * Math.cos(a) + ')' }, card);
      t.textContent = names[d] || String(d / 10);
    }
  }
  const ladder = $('pitch-ladder');
  for (let p = -30; p <= 30; p += 5) {
    if (p === 0) continue;
    const y = -p * 4; const w = p % 10 === 0 ? 30 : 15;
    el('line', { x1: -w, y1: y, x2: w, y2: y, class: 'ladder' }, ladder);
    if (p % 10 === 0) { const t = el('text', { x: w + 4, y: y + 3, class: 'ladder-label' }, ladder); t.textContent = String(p); }
  }
  const scale = $('roll-scale');
  for (const r of [-60, -45, -30, -20, -10, 0, 10, 20, 30, 45, 60]) {
    const a = r * Math.PI / 180;
    el('line', { x1: 96 * Math.sin(a), y1: -96 * Math.cos(a), x2: 88 * Math.sin(a), y2: -88 * Math.cos(a), class: 'roll-tick' }, scale);
  }
}

function renderNav(n) {
  if (!n) return;
  const v = n.valid;
  setValue('heading', n.heading_deg, 2, '°', v.heading);
  setValue('pitch', n.pitch_deg, 2, '°', v.attitude);
  setValue('roll', n.roll_deg, 2, '°', v.attitude);
  setValue('rot', n.rot_deg_min, 1, '°/min', v.heading);
  setText('sigma-heading', sigma(n.sigma_heading_deg, 3, '°'));
  setText('sigma-pitch', sigma(n.sigma_pitch_deg, 3, '°'));
  setText('sigma-roll', sigma(n.sigma_roll_deg, 3, '°'));
  setText('sigma-rot', (n.sigma_rot_deg_min === null ? '' : '± ' + n.sigma_rot_deg_min.toPrecision(2) + '°/min'));
  const t = $('nav-time'); t.dataset.t = String(n.t_s); t.textContent = 't = ' + n.t_s.toFixed(2) + ' s';
  setText('lat', dm(n.lat_deg, 'N', 'S')); $('lat').dataset.value = n.lat_deg === null ? '' : String(n.lat_deg);
  setText('lon', dm(n.lon_deg, 'E', 'W')); $('lon').dataset.value = n.lon_deg === null ? '' : String(n.lon_deg);
  $('lat').classList.toggle('invalid', !v.position); $('lon').classList.toggle('invalid', !v.position);
  setText('sigma-pos', num(n.sigma_pos_m, 1, ' m'));
  setValue('sog', n.sog_kn, 2, ' kn', v.velocity);
  setValue('cog', n.cog_deg, 1, '°', v.velocity);
  setValue('stw', n.stw_kn, 2, ' kn');
  const bits = Object.entries(v).map(([k, ok]) => ok ? k : k + ' ✗').join(', ');
  setText('valid', bits);
  const mode = $('mode'); mode.textContent = n.mode; mode.dataset.mode = n.mode;
  const hd = n.heading_deg === null ? 0 : n.heading_deg;
  $('card').setAttribute('transform', 'rotate(' + (-hd) + ')');
  setText('dial-text', num(n.heading_deg, 1, '°'));
  const pitch = n.pitch_deg || 0; const roll = n.roll_deg || 0;
  $('ai-world').setAttribute('transform', 'rotate(' + (-roll) + ') translate(0 ' + (pitch * 4) + ')');
  $('roll-pointer').setAttribute('transform', 'rotate(' + (-roll) + ')');
}

function renderManeuver(m, e) {
  const turn = $('turn');
  turn.textContent = m.turning ? 'TURNING to ' + m.sense : 'straight';
  turn.classList.toggle('turning', m.turning);
  turn.dataset.turning = String(m.turning);
  setText('turns', String(m.turns));
  setText('rate-smoothed', num(m.rate_smoothed_deg_min, 2, '°/min'));
  let w = '—';
  if (m.window_open === true) {
    w = 'open' + (m.window_remaining_s !== null ? ', ' + Math.round(m.window_remaining_s) + ' s left' : ' (turn in progress)');
  } else if (m.window_open === false) {
    w = 'closed' + (m.sensor_errors_frozen ? ' (drifts and biases frozen)' : '');
  } else if (m.sensor_errors_frozen !== null) {
    w = m.sensor_errors_frozen ? 'closed (drifts and biases frozen)' : 'estimating';
  }
  setText('window', w);
  if (e) {
    const tri = (a, s, d, unit) => a.map((x, i) => num(x, d) + (s[i] === null ? '' : ' ±' + s[i].toFixed(d))).join(', ') + ' ' + unit;
    setText('drift', tri(e.drift_deg_h, e.drift_sigma_deg_h, 4, '°/h'));
    setText('bias', tri(e.bias_ug, e.bias_sigma_ug, 0, 'µg'));
    setText('updates', e.updates_accepted + ' accepted; gated: GNSS pos ' + e.gated[0] + ', vel ' + e.gated[1] +
      ', log ' + e.gated[2] + ', height ' + e.gated[3]);
  }
}

function renderDaemons(list) {
  const body = $('daemons').tBodies[0];
  const rows = list.map((d) => {
    const tr = document.createElement('tr'); tr.dataset.name = d.name;
    const cells = [d.name, d.state, d.age_s === null ? '—' : d.age_s.toFixed(1) + ' s ago', d.pid === null ? '—' : d.pid,
      d.restarts, num(d.in_hz, 1), num(d.out_hz, 1), d.drops === null ? '—' : d.drops, d.gated === null ? '—' : d.gated, d.last_error];
    cells.forEach((c, i) => {
      const td = document.createElement('td'); td.textContent = String(c);
      if (i === 1) { td.className = 'state'; td.dataset.state = d.state; }
      tr.appendChild(td);
    });
    return tr;
  });
  body.replaceChildren(...rows);
}

function renderAlarms(alarms) {
  const ul = $('alarms');
  if (alarms.length === 0) {
    const li = document.createElement('li'); li.className = 'none'; li.textContent = 'none';
    ul.replaceChildren(li);
  } else {
    ul.replaceChildren(...alarms.map((a) => {
      const li = document.createElement('li'); li.className = a.severity; li.dataset.id = a.id;
      li.textContent = a.severity.toUpperCase() + ': ' + a.text + ' (since ' + utc(a.since_ms) + ' UTC)';
      return li;
    }));
  }
  document.body.classList.toggle('has-alarm', alarms.some((a) => a.severity === 'alarm'));
}

function renderEvents(events) {
  const body = $('events').tBodies[0];
  body.replaceChildren(...events.slice().reverse().map((e) => {
    const tr = document.createElement('tr'); tr.className = 'ev-' + e.severity;
    for (const c of [utc(e.wall_ms), e.t_s === null ? '' : e.t_s.toFixed(1), e.severity, e.text]) {
      const td = document.createElement('td'); td.textContent = c; tr.appendChild(td);
    }
    return tr;
  }));
}

function plot(canvasId, series, labels) {
  const c = $(canvasId); const g = c.getContext('2d');
  const W = c.width; const H = c.height; const L = 54; const B = 20;
  g.clearRect(0, 0, W, H);
  if (history.length < 2) { g.fillStyle = '#8aa0b4'; g.fillText('collecting…', L + 10, 20); return; }
  const t0 = history[0].t; const t1 = history[history.length - 1].t;
  let lo = Infinity; let hi = -Infinity;
  for (const p of history) for (const s of series) { const v = s(p); if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  if (!isFinite(lo)) return;
  if (hi - lo < 1e-9) { hi += 1e-3; lo -= 1e-3; }
  const pad = (hi - lo) * 0.08; lo -= pad; hi += pad;
  const x = (t) => L + (t - t0) / Math.max(t1 - t0, 1e-9) * (W - L - 8);
  const y = (v) => H - B - (v - lo) / (hi - lo) * (H - B - 8);
  g.strokeStyle = '#263241'; g.fillStyle = '#8aa0b4'; g.font = '11px sans-serif';
  for (let i = 0; i <= 4; i++) {
    const v = lo + (hi - lo) * i / 4; g.beginPath(); g.moveTo(L, y(v)); g.lineTo(W - 8, y(v)); g.stroke();
    g.fillText(v.toPrecision(3), 2, y(v) + 4);
  }
  g.fillText(((t1 - t0) / 60).toFixed(1) + ' min to t = ' + t1.toFixed(0) + ' s', L, H - 5);
  series.forEach((s, k) => {
    g.strokeStyle = COLORS[k]; g.beginPath(); let pen = false;
    for (const p of history) { const v = s(p); if (v === null) { pen = false; continue; }
      if (pen) g.lineTo(x(p.t), y(v)); else { g.moveTo(x(p.t), y(v)); pen = true; } }
    g.stroke(); g.fillStyle = COLORS[k]; g.fillText(labels[k], W - 60 - 50 * (labels.length - 1 - k), 14);
  });
}
function renderPlots() {
  plot('plot-sigma', [0, 1, 2].map((i) => (p) => p.sigma_deg[i]), ['heading', 'pitch', 'roll']);
  plot('plot-drift', [0, 1, 2].map((i) => (p) => p.drift_deg_h[i]), ['x', 'y', 'z']);
}
async function loadHistory() {
  try {
    const r = await fetch('/api/history', { cache: 'no-store' });
    if (r.ok) { history = await r.json(); renderPlots(); }
  } catch (e) { /* the next update retries */ }
}
function updateHistory(s) {
  if (s.history_seq === historySeq) return;
  if (historySeq >= 0 && s.history_seq === historySeq + 1 && s.history_last) {
    history.push(s.history_last);
    while (history.length && s.history_last.t - history[0].t >= 3600) history.shift();
    renderPlots();
  } else {
    loadHistory();
  }
  historySeq = s.history_seq;
}

function render(s) {
  lastUpdate = Date.now();
  document.body.dataset.seq = String(s.seq);
  setText('clock', utc(s.wall_ms) + ' UTC');
  renderNav(s.nav);
  renderManeuver(s.maneuver, s.estimates);
  setText('advice', s.advice ? s.advice.text : 'no advice yet (the advisor speaks about once a minute)');
  renderDaemons(s.daemons);
  renderAlarms(s.alarms);
  renderEvents(s.events);
  updateHistory(s);
  const link = $('link'); link.textContent = 'live'; link.className = 'badge link-ok';
}

buildDial();
const source = new EventSource('/api/events');
source.addEventListener('state', (e) => render(JSON.parse(e.data)));
// EventSource reconnects by itself; the badge says when the page is not live.
setInterval(() => {
  if (Date.now() - lastUpdate > 3000) {
    const link = $('link'); link.className = 'badge link-lost';
    link.textContent = lastUpdate ? 'NO UPDATE since ' + utc(lastUpdate) + ' UTC' : 'not connected';
  }
}, 1000);

// rotorlab ground station: the browser side of `rotorlab web` (docs/monitoring.md). Plain JS, no
// build step. Messages from the bridge: hello, state, status, event, lost, back, auth, reply,
// error; to the bridge: auth, command.
'use strict';

const WINDOW_S = 30;  // plotted history
const COLORS = ['#58a6ff', '#f0883e', '#3fb950', '#d2a8ff', '#ff7b72', '#e3b341'];

// What the browser test reads (tests/web/e2e.mjs); also handy in the devtools console.
const station = window.groundStation = {
  statesReceived: 0, lastState: null, status: null, events: [], replies: [], operator: false, lost: null, connected: false,
};

const $ = (id) => document.getElementById(id);
let socket = null;
let nextId = 1;
const traces = [];  // {t, y, r, u}
let outputs = [], inputs = [];
let outputCanvases = [];

function setBadge(el, text, cls) { el.textContent = text; el.className = 'badge' + (cls ? ' ' + cls : ''); }

function connect() {
  const url = (location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws';
  socket = new WebSocket(url);
  socket.onopen = () => { station.connected = true; setBadge($('link'), 'connected', 'ok'); };
  socket.onclose = () => {
    station.connected = false;
    station.operator = false;
    setBadge($('link'), 'disconnected: retrying', 'bad');
    updateRole();
    setTimeout(connect, 1000);
  };
  socket.onmessage = (e) => handle(JSON.parse(e.data));
}

function send(msg) { if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(msg)); }

function command(verb, fields = {}) {
  const id = nextId++;
  send({ type: 'command', id, verb, rig: station.status ? station.status.rig : '', ...fields });
  showReply(`${verb}: sent…`, '');
  return id;
}

function showReply(text, cls) { const r = $('reply'); r.textContent = text; r.className = 'reply ' + cls; }

function handle(m) {
  switch (m.type) {
    case 'hello':
      // A clear message, not an empty page, when no rig answers.
      setTimeout(() => {
        if (station.status) return;
        $('lost-banner').hidden = false;
        $('lost-banner').textContent = `no rig${m.rig_filter ? " '" + m.rig_filter + "'" : ''} answers on DDS domain ${m.domain}: is rotorlabd running (and on this domain)?`;
      }, 5000);
      $('token').disabled = !m.operator_possible;
      $('token').placeholder = m.operator_possible ? 'operator token' : 'read-only station';
      break;
    case 'state': onState(m.state); break;
    case 'status': onStatus(m.status); break;
    case 'event': onEvent(m.event); break;
    case 'lost':
      station.lost = m;
      $('lost-banner').hidden = false;
      $('lost-banner').textContent = `rig '${m.rig}' LOST: ${m.why} (last Status ${m.silent_s.toFixed(2)} s ago)`;
      setBadge($('alive'), 'LOST', 'bad');
      break;
    case 'back':
      station.lost = null;
      $('lost-banner').hidden = true;
      setBadge($('alive'), 'alive', 'ok');
      break;
    case 'auth':
      station.operator = m.operator;
      updateRole();
      showReply(m.message, m.operator ? 'ok' : 'bad');
      break;
    case 'reply':
      station.replies.push(m);
      showReply(`${m.result === 0 ? 'ok' : 'refused (' + m.result + ')'}: ${m.message}` + (m.effective_cycle ? ` (cycle ${m.effective_cycle})` : ''),
                m.result === 0 ? 'ok' : 'bad');
      if (m.data && m.data.params) showParams(m.data);
      break;
    case 'error': showReply(m.message, 'bad'); break;
  }
}

function onState(s) {
  station.statesReceived++;
  station.lastState = s;
  traces.push({ t: s.t, y: s.y, r: s.r, u: s.u });
  while (traces.length > 0 && traces[0].t < s.t - WINDOW_S) traces.shift();
  if (traces.length > 1 && s.t < traces[traces.length - 2].t) traces.splice(0, traces.length - 1);  // a restarted daemon
  if (outputCanvases.length !== s.y.length) buildOutputPlots(s.y.length);
  // The setpoint fields start at the rig's reference, unless someone is typing.
  s.r.forEach((v, i) => {
    const el = $('ref-' + i);
    if (el && el.value === '' && document.activeElement !== el) el.value = v.toFixed(3);
  });
  setBadge($('controller'), 'controller ' + s.controller);
}

function label(list, prefix, i) { return list[i] || prefix + i; }

function buildOutputPlots(n) {
  const box = $('output-plots');
  box.innerHTML = '';
  outputCanvases = [];
  for (let i = 0; i < n; ++i) {
    const div = document.createElement('div');
    div.className = 'plot-box';
    div.innerHTML = `<div class="plot-title">${label(outputs, 'y', i)}: measured (solid) and reference (dashed)</div><canvas height="220"></canvas>`;
    box.appendChild(div);
    outputCanvases.push(div.querySelector('canvas'));
  }
}

function buildSetpointFields() {
  const box = $('setpoint-fields');
  box.innerHTML = '';
  outputs.forEach((name, i) => {
    const f = document.createElement('label');
    f.className = 'field';
    f.innerHTML = `${name} <input type="number" step="0.01" data-channel="${i}" id="ref-${i}">`;
    box.appendChild(f);
  });
  if (station.lastState) station.lastState.r.forEach((v, i) => { const el = $('ref-' + i); if (el) el.value = v.toFixed(3); });
  updateRole();
}

function onStatus(s) {
  if (!station.status && !station.lost) $('lost-banner').hidden = true;
  const first = !station.status || station.status.rig !== s.rig;
  station.status = s;
  if (JSON.stringify(s.outputs) !== JSON.stringify(outputs) || first) {
    outputs = s.outputs;
    inputs = s.inputs;
    buildOutputPlots(outputs.length);
    buildSetpointFields();
  }
  const select = $('swap-target');
  if (select.options.length !== s.controllers.length) {
    select.innerHTML = s.controllers.map((c) => `<option>${c}</option>`).join('');
  }
  setBadge($('rig'), 'rig ' + s.rig);
  setBadge($('safety'), 'safety ' + s.safety, s.safety === 'ok' ? 'ok' : 'bad');
  if (!station.lost) setBadge($('alive'), s.mode, s.mode === 'running' ? 'ok' : 'warn');
  const t = s.timing;
  const rows = [
    ['mode', s.mode], ['controller', `${s.controller} (params v${s.param_version})` + (s.candidate ? `, shadow: ${s.candidate}` : '')],
    ['swaps', `${s.swaps} (${s.rollbacks} rolled back)` + (s.fault ? `, last fault: ${s.fault}` : '')],
    ['cycle', `${s.cycle} at ${s.rate_hz} Hz, up ${s.uptime_s.toFixed(1)} s`],
    ['wake latency', `p99 ${t.wake_latency_us.p99.toFixed(1)} µs, max ${t.wake_latency_us.max.toFixed(1)} µs`],
    ['cycle time', `p99 ${t.cycle_time_us.p99.toFixed(1)} µs, max ${t.cycle_time_us.max.toFixed(1)} µs`],
    ['controller time', `p99 ${t.controller_time_us.p99.toFixed(2)} µs`],
    ['overruns / missed', `${t.overruns} / ${t.missed}`],
    ['sensor', `${s.sensor_samples} samples, ${s.stale_cycles} stale cycles`],
    ['telemetry', `State every ${s.state_decimation} cycles, ${s.telemetry_dropped} dropped, ${s.events} events`],
    ['rt', s.rt], ['config', s.config_hash],
  ];
  $('status-table').innerHTML = rows.map(([k, v]) => `<tr><td>${k}</td><td>${escapeHtml(String(v))}</td></tr>`).join('');
}

function escapeHtml(s) { return s.replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c])); }

function onEvent(e) {
  station.events.push(e);
  const li = document.createElement('li');
  li.className = e.severity;
  li.innerHTML = `<span class="meta">#${e.seq} cycle ${e.cycle}</span><b>${escapeHtml(e.kind)}</b> ${escapeHtml(e.message)}`;
  $('events').prepend(li);
  while ($('events').children.length > 200) $('events').lastChild.remove();
}

function showParams(data) {
  const schema = new Map((data.schema || []).map((e) => [e.key, e]));
  $('params-table').innerHTML = Object.entries(data.params).map(([k, v]) => {
    const e = schema.get(k) || {};
    const range = e.type === 'number' ? ` [${e.min}, ${e.max}] ${e.unit || ''}` : '';
    const value = Array.isArray(v) ? v.join(',') : String(v);
    return `<tr><td title="${escapeHtml(e.doc || '')}">${escapeHtml(k)}${escapeHtml(range)}</td>` +
           `<td><input data-key="${escapeHtml(k)}" data-original="${escapeHtml(value)}" value="${escapeHtml(value)}"></td></tr>`;
  }).join('');
  $('params-table').dataset.controller = data.controller;
  updateRole();
}

function updateRole() {
  setBadge($('role'), station.operator ? 'operator' : 'viewer', station.operator ? 'ok' : '');
  document.querySelectorAll('button.op, #setpoint input, #swap select, #params-table input').forEach((el) => { el.disabled = !station.operator; });
}

// --- plots ---

function drawPlot(canvas, series, yLabel) {
  const dpr = window.devicePixelRatio || 1;
  if (!canvas.dataset.h) {  // the height attribute is the CSS height; the bitmap follows the pixel ratio
    canvas.dataset.h = canvas.getAttribute('height');
    canvas.style.height = canvas.dataset.h + 'px';
  }
  const width = canvas.clientWidth, height = Number(canvas.dataset.h);
  if (canvas.width !== Math.round(width * dpr) || canvas.height !== Math.round(height * dpr)) {
    canvas.width = Math.round(width * dpr);
    canvas.height = Math.round(height * dpr);
  }
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, width, height);
  const left = 56, right = 10, top = 8, bottom = 22;
  const w = width - left - right, h = height - top - bottom;
  if (traces.length < 2) return;
  const t1 = traces[traces.length - 1].t, t0 = Math.max(traces[0].t, t1 - WINDOW_S);  // fills from the left, then scrolls
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const p of traces) { const v = s.get(p); if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  if (!Number.isFinite(lo)) return;
  const pad = Math.max(0.02, 0.1 * (hi - lo));
  lo -= pad; hi += pad;
  const x = (t) => left + (t - t0) / WINDOW_S * w;
  const y = (v) => top + (hi - v) / (hi - lo) * h;
  g.strokeStyle = '#2a3440'; g.fillStyle = '#8a96a3'; g.font = '11px system-ui'; g.lineWidth = 1;
  for (let k = 0; k <= 4; ++k) {
    const v = lo + (hi - lo) * k / 4;
    g.beginPath(); g.moveTo(left, y(v)); g.lineTo(left + w, y(v)); g.stroke();
    g.fillText(v.toFixed(3), 4, y(v) + 4);
  }
  for (let k = 0; k <= 6; ++k) {
    const t = t0 + WINDOW_S * k / 6;
    g.fillText(t.toFixed(0) + ' s', x(t) - 10, height - 6);
  }
  if (yLabel) g.fillText(yLabel, left + 4, top + 10);
  series.forEach((s) => {
    g.strokeStyle = s.color; g.lineWidth = 1.6; g.setLineDash(s.dashed ? [5, 4] : []);
    g.beginPath();
    let started = false;
    for (const p of traces) {
      const v = s.get(p);
      if (!Number.isFinite(v)) { started = false; continue; }
      if (started) g.lineTo(x(p.t), y(v)); else { g.moveTo(x(p.t), y(v)); started = true; }
    }
    g.stroke();
  });
  g.setLineDash([]);
  let lx = left + w - 4;
  for (const s of [...series].reverse()) {
    const text = s.name;
    lx -= g.measureText(text).width + 22;
    g.strokeStyle = s.color; g.setLineDash(s.dashed ? [5, 4] : []);
    g.beginPath(); g.moveTo(lx, top + 8); g.lineTo(lx + 14, top + 8); g.stroke();
    g.fillStyle = '#d8dee6'; g.fillText(text, lx + 17, top + 12);
  }
  g.setLineDash([]);
}

function render() {
  outputCanvases.forEach((canvas, i) => {
    const name = label(outputs, 'y', i);
    drawPlot(canvas, [
      { name: 'r', color: '#8a96a3', dashed: true, get: (p) => p.r[i] },
      { name: 'y', color: COLORS[i % COLORS.length], get: (p) => p.y[i] },
    ], '');
  });
  const n = station.lastState ? station.lastState.u.length : 0;
  const series = [];
  for (let i = 0; i < n; ++i) series.push({ name: label(inputs, 'u', i), color: COLORS[(i + 2) % COLORS.length], get: (p) => p.u[i] });
  drawPlot($('inputs-plot'), series, '');
  requestAnimationFrame(render);
}

// --- controls ---

$('signin').onsubmit = (e) => { e.preventDefault(); send({ type: 'auth', token: $('token').value }); };
$('setpoint').onsubmit = (e) => {
  e.preventDefault();
  const values = [...document.querySelectorAll('#setpoint-fields input')].map((el) => Number(el.value));
  command('reference', { values, ramp_s: Number($('ramp').value) || 0 });
};
$('swap').onsubmit = (e) => { e.preventDefault(); command('swap', { target: $('swap-target').value }); };
$('params-load').onclick = () => command('params', { target: station.status ? station.status.controller : '' });
$('params').onsubmit = (e) => {
  e.preventDefault();
  const changed = [...document.querySelectorAll('#params-table input')].filter((el) => el.value !== el.dataset.original)
    .map((el) => `${el.dataset.key}=${el.value}`);
  if (changed.length === 0) { showReply('no parameter changed', 'bad'); return; }
  command('params', { target: $('params-table').dataset.controller, text: changed.join('\n') });
};
$('params-rollback').onclick = () => command('params_rollback', { target: $('params-table').dataset.controller || '' });
$('reset').onclick = () => command('reset');
$('stop').onclick = () => { if (window.confirm('Stop the daemon? The rig goes to its safe output.')) command('stop'); };

updateRole();
connect();
requestAnimationFrame(render);

// mimic operator console page: one WebSocket (subprotocol mimic.console.v1, docs/console.md).
// Plain ES module, no libraries, no build step. The DOM/attribute contract the tests rely on is
// listed at the top of tests/console/js/console_page.mjs.
const PROTOCOL = 'mimic.console.v1';
const CONFIRM_S = 5;          // an unconfirmed reset/enable expires after this
const PLOT_WINDOW_S = 10;     // plotted time span
const PLOT_KEEP_S = 12;       // ring buffer span
const MAX_PLOT_JOINTS = 6;
const BACKOFF_MIN_S = 0.5, BACKOFF_MAX_S = 5;
const LIFECYCLE = ['UNCONFIGURED', 'INACTIVE', 'ACTIVE', 'FINALIZED'];
const STATUS = ['OK', 'DEGRADED', 'STALE', 'ERROR'];
const COLOURS = ['#1f5fbf', '#d0551a', '#1b8a3a', '#8e2bb8', '#b8900b', '#0f8f9a'];

const $ = (id) => document.getElementById(id);

// Debug handle (devtools, tests): always the same object, fields replaced/updated in place.
const mc = window.mimicConsole = {
  state: null,          // newest state message
  hello: null,          // the hello of the current (or last) connection
  // plot ring buffers, per series: t (server wall clock, s) and values[joint][sample]
  plot: { joints: [], target: { t: [], values: [] }, command: { t: [], values: [] },
    state: { t: [], values: [] }, received: 0, receivedBy: { target: 0, command: 0, state: 0 } },
  sent: 0,              // requests sent
  results: [],          // last 50 results
  lastId: 0,            // id of the last request sent
  connected: false,
  stale: true,
  lastStateMs: 0,       // performance.now() when the newest state arrived
  stateOnThisSocket: false,  // a state arrived on the current connection (older ones never count)
};

// ---------------------------------------------------------------- helpers
function wallNs() {  // the page's wall clock as an integer ns decimal string
  const origin = performance.timeOrigin;
  const whole = Math.floor(origin);
  const fracMs = origin - whole + performance.now();
  return (BigInt(whole) * 1000000n + BigInt(Math.round(fracMs * 1e6))).toString();
}
function clock() {
  const d = new Date();
  return d.toTimeString().slice(0, 8) + '.' + String(d.getMilliseconds()).padStart(3, '0');
}
function setText(el, s) { s = String(s); if (el.textContent !== s) el.textContent = s; }
function setAttr(el, name, v) { v = String(v); if (el.getAttribute(name) !== v) el.setAttribute(name, v); }
function num(v, digits = 1) { return typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '-'; }
function age(s) {
  if (typeof s !== 'number' || !Number.isFinite(s)) return '-';
  return s < 120 ? `${s.toFixed(1)} s` : s < 7200 ? `${(s / 60).toFixed(1)} min` : `${(s / 3600).toFixed(1)} h`;
}
function bytes(n) {
  if (typeof n !== 'number') return '-';
  return n < 1e6 ? `${(n / 1e3).toFixed(1)} kB` : n < 1e9 ? `${(n / 1e6).toFixed(1)} MB` : `${(n / 1e9).toFixed(2)} GB`;
}
function statusCode(s) {
  if (typeof s === 'number') return s;
  const i = STATUS.indexOf(String(s).toUpperCase());
  return i;
}
function statusName(s) { return typeof s === 'number' ? (STATUS[s] ?? String(s)) : String(s ?? '-'); }
function lifecycleName(s) { return typeof s === 'number' ? (LIFECYCLE[s] ?? String(s)) : String(s ?? '-'); }
// counters, compactly: the non-zero ones as name=value, then the names of the zero ones
function counterTexts(c) {
  if (!c) return ['', ''];
  const entries = Array.isArray(c) ? c.map((x) => [x.name, x.value]) : Object.entries(c);
  const zero = entries.filter(([, v]) => v === 0 || v === '0').map(([k]) => k);
  const other = entries.filter(([, v]) => !(v === 0 || v === '0')).map(([k, v]) => `${k}=${v}`);
  return [other.join(' '), zero.length ? `0: ${zero.join(' ')}` : ''];
}
function sameList(a, b) { return a.length === b.length && a.every((x, i) => x === b[i]); }

const logEl = $('log');
function log(kind, text) {
  const d = document.createElement('div');
  d.className = `entry ${kind}`;
  d.textContent = `${clock()}  ${text}`;
  logEl.prepend(d);
  while (logEl.childElementCount > 200) logEl.lastElementChild.remove();
}

// ---------------------------------------------------------------- connection
let ws = null;
let backoffS = BACKOFF_MIN_S;
let reconnectAt = 0;
const pendingOps = new Map();  // id -> op (for the log)

function wsUrl() {
  const token = new URLSearchParams(location.search).get('token');
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.host}/ws` + (token !== null ? `?token=${encodeURIComponent(token)}` : '');
}

function isOpen() { return ws !== null && ws.readyState === WebSocket.OPEN; }

function connect() {
  reconnectAt = 0;
  let sock;
  try {
    sock = new WebSocket(wsUrl(), PROTOCOL);
  } catch (e) {
    log('error', `cannot open the WebSocket: ${e.message}`);
    scheduleReconnect();
    return;
  }
  ws = sock;
  sock.binaryType = 'arraybuffer';
  let opened = false;
  sock.onopen = () => {
    if (ws !== sock) return;
    opened = true;
    mc.connected = true;
    mc.stateOnThisSocket = false;
    log('info', 'connected');
    if (estopPending) sendEstop();
    updateView();
  };
  sock.onmessage = (ev) => {
    if (ws !== sock) return;
    if (typeof ev.data === 'string') onText(ev.data);
    else onBinary(ev.data);
  };
  sock.onclose = (ev) => {
    if (ws !== sock) return;
    ws = null;
    mc.connected = false;
    mc.stateOnThisSocket = false;
    if (opened) log('error', `connection closed (${ev.code}${ev.reason ? ' ' + ev.reason : ''})`);
    scheduleReconnect();
    updateView();
  };
  sock.onerror = () => {};  // a close event follows
}

function scheduleReconnect() {
  const delay = backoffS;
  backoffS = Math.min(BACKOFF_MAX_S, backoffS * 2);
  reconnectAt = performance.now() + delay * 1000;
  setTimeout(connect, delay * 1000);
}

// Sends a request with a fresh id; returns the id, or 0 when not connected (nothing sent).
function send(obj) {
  if (!isOpen()) {
    log('error', `not connected: ${obj.op} not sent`);
    return 0;
  }
  const id = ++mc.lastId;
  ws.send(JSON.stringify({ ...obj, id }));
  mc.sent++;
  pendingOps.set(id, obj.op);
  if (pendingOps.size > 500) pendingOps.delete(pendingOps.keys().next().value);
  return id;
}

function onText(text) {
  let msg;
  try { msg = JSON.parse(text); } catch { log('error', 'malformed message from the server'); return; }
  if (msg === null || typeof msg !== 'object') return;
  if (msg.op === 'hello') onHello(msg);
  else if (msg.op === 'state') onState(msg);
  else if (msg.op === 'result') onResult(msg);
}

function onResult(msg) {
  mc.results.push(msg);
  if (mc.results.length > 50) mc.results.shift();
  const op = pendingOps.get(msg.id) ?? '?';
  pendingOps.delete(msg.id);
  if (msg.ok === false) log('error', `${op} (#${msg.id}) refused: ${msg.error || 'no reason given'}`);
}

// ---------------------------------------------------------------- view freshness
function staleLimitMs() {
  const s = mc.hello && typeof mc.hello.view_stale_s === 'number' ? mc.hello.view_stale_s : 1.0;
  return s * 1000;
}
function viewFresh() {
  return isOpen() && mc.stateOnThisSocket && performance.now() - mc.lastStateMs <= staleLimitMs();
}

const viewEl = $('view'), viewText = $('view-text'), viewDetail = $('view-detail');
const freshOnly = ['reset', 'enable', 'reset-confirm', 'enable-confirm', 'mode-idle', 'mode-gamepad',
  'mode-full_body', 'posture', 'posture-send'].map($);
const openOnly = ['calibrate', 'say', 'record-start', 'record-stop', 'plot-joints'].map($);

function updateView() {
  const fresh = viewFresh();
  const open = isOpen();
  mc.stale = !fresh;
  setAttr(viewEl, 'data-stale', !fresh);
  setAttr(viewEl, 'data-conn', open ? 'open' : ws ? 'connecting' : 'closed');
  document.body.classList.toggle('stale', !fresh);
  if (!open) {
    setText(viewText, 'DISCONNECTED');
    const left = reconnectAt ? Math.max(0, (reconnectAt - performance.now()) / 1000) : 0;
    setText(viewDetail, ws ? 'connecting…' : `reconnecting in ${left.toFixed(1)} s`);
  } else if (!fresh) {
    setText(viewText, 'STALE');
    setText(viewDetail, !mc.stateOnThisSocket ? 'waiting for the first state'
      : `no update for ${((performance.now() - mc.lastStateMs) / 1000).toFixed(1)} s: reset/enable blocked`);
  } else {
    setText(viewText, 'LIVE');
    setText(viewDetail, `seq ${mc.state.seq}`);
  }
  for (const el of freshOnly) if (el.disabled === fresh) el.disabled = !fresh;
  for (const el of openOnly) if (el.disabled === open) el.disabled = !open;
  if (!fresh) { resetDialog.close(false); enableDialog.close(false); }
}

// ---------------------------------------------------------------- e-stop, reset, enable
const estopBtn = $('estop'), estopNote = $('estop-note');
let estopPending = false;

function sendEstop() {
  const ns = wallNs();
  if (send({ op: 'estop' })) {
    estopPending = false;
    estopBtn.dataset.sentNs = ns;
    setText(estopNote, `sent ${clock()}`);
  }
}
estopBtn.addEventListener('click', () => {
  if (isOpen()) { sendEstop(); return; }
  // never silently lost: sent as soon as the socket opens again
  estopPending = true;
  setText(estopNote, 'NOT SENT: offline, pending');
  log('error', 'E-STOP not sent: disconnected (it is sent on reconnect)');
});

function confirmDialog(op) {
  const btn = $(op), conf = $(`${op}-confirm`), countdown = $(`${op}-countdown`);
  let deadline = 0, expiry = 0, ticker = 0;
  function close(expired) {
    if (!deadline) return;
    deadline = 0;
    clearTimeout(expiry); clearInterval(ticker);
    conf.hidden = true;
    setText(countdown, '');
    if (expired) log('info', `${op} not confirmed within ${CONFIRM_S} s: nothing sent`);
  }
  function tick() { setText(countdown, `${Math.max(0, Math.ceil((deadline - performance.now()) / 1000))} s`); }
  btn.addEventListener('click', () => {
    if (!viewFresh()) return;
    close(false);
    deadline = performance.now() + CONFIRM_S * 1000;
    conf.hidden = false;
    tick();
    ticker = setInterval(tick, 250);
    expiry = setTimeout(() => close(true), CONFIRM_S * 1000);
  });
  conf.addEventListener('click', () => {
    const valid = deadline && performance.now() <= deadline && viewFresh();
    close(false);
    if (valid) send({ op, confirm: true, view_seq: mc.state.seq });
  });
  return { close };
}
const resetDialog = confirmDialog('reset');
const enableDialog = confirmDialog('enable');

// ---------------------------------------------------------------- other requests
for (const b of document.querySelectorAll('button[data-mode]')) {
  b.addEventListener('click', () => { if (viewFresh()) send({ op: 'mode', mode: b.dataset.mode }); });
}
$('posture-send').addEventListener('click', () => {
  if (viewFresh()) send({ op: 'posture', posture: $('posture').value });
});
$('say-form').addEventListener('submit', (ev) => {
  ev.preventDefault();
  const input = $('say-text');
  const text = input.value.trim();
  if (text && send({ op: 'say', text, language: 'en' })) input.value = '';
});
$('record-start').addEventListener('click', () => send({ op: 'record', start: true }));
$('record-stop').addEventListener('click', () => send({ op: 'record', start: false }));
$('calibrate').addEventListener('click', () => {
  const active = !!(mc.state && mc.state.calibration && mc.state.calibration.active);
  send({ op: 'calibrate', start: !active });
});

const plotSelect = $('plot-joints');
let plotChoice = null;  // the operator's choice (kept across reconnects), null = the server's default
plotSelect.addEventListener('change', () => {
  const chosen = [...plotSelect.selectedOptions].map((o) => o.value);
  if (chosen.length > MAX_PLOT_JOINTS) {
    const keep = plotChoice ?? (mc.hello ? mc.hello.plot_joints || [] : []);
    for (const o of plotSelect.options) o.selected = keep.includes(o.value);
    log('info', `at most ${MAX_PLOT_JOINTS} joints can be plotted`);
    return;
  }
  plotChoice = chosen;
  send({ op: 'plot', joints: chosen });
});

// ---------------------------------------------------------------- server messages
function onHello(msg) {
  mc.hello = msg;
  backoffS = BACKOFF_MIN_S;
  setText($('console-name'), msg.console ?? '');
  setText($('robot-name'), msg.robot ?? '');
  if (msg.version !== 1) log('error', `server protocol version ${msg.version}, the page speaks 1`);
  const joints = Array.isArray(msg.joints) ? msg.joints : [];
  if (plotChoice && !plotChoice.every((j) => joints.includes(j))) plotChoice = null;
  const selected = plotChoice ?? (Array.isArray(msg.plot_joints) ? msg.plot_joints : []);
  plotSelect.replaceChildren(...joints.map((j) => {
    const o = document.createElement('option');
    o.value = o.textContent = j;
    o.selected = selected.includes(j);
    return o;
  }));
  if (plotChoice && !sameList(plotChoice, msg.plot_joints || [])) send({ op: 'plot', joints: plotChoice });
}

function onState(msg) {
  mc.state = msg;
  mc.lastStateMs = performance.now();
  mc.stateOnThisSocket = true;
  for (const [fn, arg] of [[renderComponents, msg.components], [renderStages, msg.stages],
    [renderSafety, msg], [renderVideoStats, msg.video], [renderRecording, msg.recording],
    [renderCalibration, msg.calibration], [renderMisc, msg], [ingestPlot, msg]]) {
    try { fn(arg); } catch (e) { reportOnce(fn.name, e); }
  }
  try { drawPlot(); } catch (e) { reportOnce('drawPlot', e); }
  updateView();
}
const reported = new Set();
function reportOnce(where, e) {
  if (reported.has(where)) return;
  reported.add(where);
  log('error', `page: ${where}: ${e.message}`);
  console.error(e);
}

// ---------------------------------------------------------------- tables
const compBody = $('components').tBodies[0];
function renderComponents(list) {
  if (!Array.isArray(list)) return;
  const rows = new Map([...compBody.rows].map((tr) => [tr.dataset.instance, tr]));
  const sorted = [...list].sort((a, b) => String(a.instance).localeCompare(String(b.instance)));
  sorted.forEach((c, i) => {
    const name = String(c.instance);
    let tr = rows.get(name);
    if (!tr) {
      tr = document.createElement('tr');
      tr.dataset.instance = name;
      for (const cls of ['', '', '', '', '', 'err', 'num', 'counters']) {
        const td = document.createElement('td');
        if (cls) td.className = cls;
        tr.append(td);
      }
      tr.cells[7].innerHTML = '<span class="nz"></span> <span class="z"></span>';
    }
    rows.delete(name);
    if (compBody.rows[i] !== tr) compBody.insertBefore(tr, compBody.rows[i] ?? null);
    const alive = c.alive === true;
    const status = statusCode(c.status);
    // a tool that finished (lifecycle finalized, e.g. safety_estop after its action) is not a fault
    const exited = c.exited === true;
    const cls = exited ? 'exited' : !alive || status === 3 ? 'bad' : status === 0 ? 'ok' : 'warn';
    if (tr.className !== cls) tr.className = cls;
    setAttr(tr, 'data-alive', alive);
    setAttr(tr, 'data-status', statusName(c.status));
    const cells = tr.cells;
    setText(cells[0], name);
    setText(cells[1], c.node ?? '');
    setText(cells[2], c.host ? `${c.host}${c.pid ? ':' + c.pid : ''}` : '');
    setText(cells[3], lifecycleName(c.state));
    setText(cells[4], exited ? 'exited' : alive ? statusName(c.status) : `NOT ALIVE (${statusName(c.status)})`);
    setText(cells[5], c.last_error ?? '');
    setText(cells[6], age(c.age_s));
    const [nonzero, zero] = counterTexts(c.counters);
    setText(cells[7].firstChild, nonzero);
    setText(cells[7].lastChild, zero);
  });
  for (const tr of rows.values()) tr.remove();
}

function fillTable(tbody, rows, numeric = []) {
  while (tbody.rows.length > rows.length) tbody.lastElementChild.remove();
  rows.forEach((cells, i) => {
    let tr = tbody.rows[i];
    if (!tr) { tr = document.createElement('tr'); tbody.append(tr); }
    while (tr.cells.length > cells.length) tr.lastElementChild.remove();
    cells.forEach((v, j) => {
      let td = tr.cells[j];
      if (!td) { td = document.createElement(tbody.tagName === 'THEAD' ? 'th' : 'td'); if (numeric.includes(j)) td.className = 'num'; tr.append(td); }
      setText(td, v);
    });
  });
}

function renderStages(stages) {
  if (!Array.isArray(stages)) return;
  fillTable($('stages').tBodies[0], stages.map((s) => [s.topic ?? '', String(s.samples ?? '-'),
    num(s.rate_hz, 1), num(s.p50_ms, 2), num(s.p99_ms, 2)]), [1, 2, 3, 4]);
}

function renderSafety(msg) {
  const s = msg.safety;
  const code = $('safety-code'), latched = $('safety-latched'), enabled = $('safety-enabled');
  if (s) {
    setText(code, `${s.code_name ?? '?'} (${s.code ?? '?'})  ${age(s.age_s)} ago`);
    setText($('safety-reason'), s.reason || '-');
    setText(latched, s.estop_latched ? 'LATCHED' : 'released');
    setText(enabled, s.enabled ? 'ENABLED' : 'disabled');
    code.className = s.code ? 'alarm' : 'good';
    latched.className = s.estop_latched ? 'alarm' : 'good';
    enabled.className = s.enabled ? 'good' : 'alarm';
  } else {
    for (const el of [code, $('safety-reason'), latched, enabled]) { setText(el, 'no safety status'); el.className = 'alarm'; }
  }
  const m = msg.mode;
  setText($('mode-name'), m ? `${m.mode_name ?? m.mode} (${age(m.age_s)} ago)` : '-');
  const active = m && m.mode_name ? String(m.mode_name).toLowerCase() : '';
  for (const b of document.querySelectorAll('button[data-mode]')) b.classList.toggle('active', b.dataset.mode === active);
  const w = msg.walk;
  setText($('walk'), w ? `forward ${num(w.forward_mps, 2)} m/s, side ${num(w.side_mps, 2)} m/s, turn ${num(w.turn_radps, 2)} rad/s (${age(w.age_s)} ago)` : '-');
}

function renderVideoStats(v) {
  for (const name of ['camera', 'stereo']) {
    const s = v && v[name];
    const ch = name === 'camera' ? channels[1] : channels[2];
    setText($(`${name}-stats`), s
      ? `${name}: ${s.frames ?? 0} frames at the server, ${s.width ?? '?'}x${s.height ?? '?'}, ${age(s.age_s)} old; shown ${ch.frames}, dropped ${ch.dropped}`
      : `${name}: no stream; shown ${ch.frames}`);
  }
}

function renderRecording(r) {
  const el = $('record-state');
  if (!r) { setText(el, '-'); return; }
  setAttr(el, 'data-active', !!r.active);
  let text = r.active ? `RECORDING ${r.file ?? ''}  ${num(r.seconds, 1)} s  ${bytes(r.bytes)}`
    : `not recording${r.file ? ` (last: ${r.file}, ${num(r.seconds, 1)} s, ${bytes(r.bytes)})` : ''}`;
  if (r.error) text += `  error: ${r.error}`;
  if (r.available === false) text += '  (recording not available: no mimic_record)';
  setText(el, text);
}

function renderCalibration(c) {
  if (!c) return;
  setText($('calibrate'), c.active ? 'Stop calibration' : 'Start calibration');
  const step = c.training ? 'training' : c.motions ? `motion ${c.motion} of ${c.motions}` : 'running';
  setText($('calib-state'), c.available === false ? 'not available (no mimic executable)'
    : c.active ? step : c.done ? 'done' : 'idle');
  setText($('calib-prompt'), c.active ? (c.prompt ?? '') : '');
  setText($('calib-countdown'), c.active && typeof c.countdown_s === 'number' ? `${Math.ceil(c.countdown_s)} s` : '');
  $('calib-progress').value = typeof c.progress === 'number' ? Math.min(1, Math.max(0, c.progress / 100)) : 0;
  setText($('calib-error'), c.error ?? '');
  const summary = Array.isArray(c.summary) ? c.summary : [];
  setText($('calib-summary'), summary.map((x) => `${x.trainer}: held-out error ${x.heldout_error_pct} %`).join('; '));
  const output = Array.isArray(c.output) ? c.output.join('\n') : '';
  setText($('calib-output'), output);
  $('calib-output').hidden = !output;
  // the session's per-joint plots (PNG, served by the console) once it is done
  const plots = $('calib-plots');
  const urls = Array.isArray(c.plots) ? c.plots.filter((u) => typeof u === 'string' && u.startsWith('/calibration/')) : [];
  if (plots.dataset.urls !== urls.join(' ')) {
    plots.dataset.urls = urls.join(' ');
    plots.replaceChildren(...urls.map((u) => {
      const img = document.createElement('img');
      img.src = u;
      img.alt = img.title = u.split('/').pop().replace(/\.png$/, '');
      img.className = 'calib-plot';
      return img;
    }));
  }
  const table = $('calib-results');
  const results = Array.isArray(c.results) ? c.results : [];
  table.hidden = !results.length;
  if (table.hidden) return;
  const keys = ['joint'];
  for (const r of results) for (const k of Object.keys(r)) if (!keys.includes(k)) keys.push(k);
  fillTable(table.tHead, [keys]);
  fillTable(table.tBodies[0], results.map((r) => keys.map((k) =>
    typeof r[k] === 'number' && !Number.isInteger(r[k]) ? r[k].toFixed(2) : String(r[k] ?? ''))), keys.map((_, i) => i).slice(1));
}

function renderMisc(msg) {
  const sp = msg.speech;
  setText($('speech-last'), sp && sp.text ? `robot said: "${sp.text}" (${age(sp.age_s)} ago)` : '');
  const c = msg.console;
  setText($('clients'), c && typeof c.clients === 'number' ? `${c.clients} page(s), ${c.foxglove_clients ?? 0} Foxglove` : '');
}

// ---------------------------------------------------------------- plot
// state.plot: {joints, target|command|state: {t:[s rel. to stamp_ns], values:[joint][sample]}} (the
// server), or docs/console.md's {joints, t:[...], target|command|state:[sample][joint]}. Values are
// read sample-major or joint-major, whichever the shape shows; null = no value (a gap).
const KINDS = ['target', 'command', 'state'];
function seriesReader(a, n, nj) {
  if (!Array.isArray(a)) return () => NaN;
  const val = (x) => (typeof x === 'number' ? x : NaN);
  if (a.length === nj && (nj === 0 || Array.isArray(a[0]) && a[0].length === n)) return (k, j) => val(a[j][k]);
  if (a.length === n && Array.isArray(a[0]) && a[0].length === nj) return (k, j) => val(a[k][j]);
  return () => NaN;
}

function resetPlot(joints, kinds = KINDS) {
  const p = mc.plot;
  p.joints = [...joints];
  for (const kind of kinds) p[kind] = { t: [], values: joints.map(() => []) };
}

function ingestPlot(msg) {
  const src = msg.plot;
  if (!src || !Array.isArray(src.joints)) return;
  const p = mc.plot;
  const nj = src.joints.length;
  const base = Number(msg.stamp_ns) / 1e9;
  if (!sameList(p.joints, src.joints)) resetPlot(src.joints);
  for (const kind of KINDS) {
    const one = src[kind] && !Array.isArray(src[kind]) ? src[kind] : null;
    const t = one ? one.t : src.t;
    if (!Array.isArray(t)) continue;
    const n = t.length;
    const read = seriesReader(one ? one.values : src[kind], n, nj);
    const buf = p[kind];
    if (n && buf.t.length && base + Number(t[0]) < buf.t[buf.t.length - 1] - 1) resetPlot(src.joints, [kind]);
    const b = p[kind];
    for (let k = 0; k < n; k++) {
      b.t.push(base + Number(t[k]));
      for (let j = 0; j < nj; j++) b.values[j].push(read(k, j));
    }
    p.receivedBy[kind] += n;
    p.received += n;
    let cut = 0;
    const last = b.t[b.t.length - 1];
    while (cut < b.t.length && b.t[cut] < last - PLOT_KEEP_S) cut++;
    if (cut) {
      b.t.splice(0, cut);
      for (const v of b.values) v.splice(0, cut);
    }
  }
  const cv = $('plot');
  setAttr(cv, 'data-samples', p.received);
  for (const kind of KINDS) setAttr(cv, `data-samples-${kind}`, p.receivedBy[kind]);
  setText($('plot-info'), `samples received: ${KINDS.map((k) => `${k} ${p.receivedBy[k]}`).join(', ')}`);
}

function niceStep(span, count) {
  const raw = span / count;
  const pow = 10 ** Math.floor(Math.log10(raw));
  const f = raw / pow;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * pow;
}

function drawPlot() {
  const cv = $('plot');
  const dpr = window.devicePixelRatio || 1;
  const w = cv.clientWidth || 600, h = cv.clientHeight || 280;
  if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) {
    cv.width = Math.round(w * dpr);
    cv.height = Math.round(h * dpr);
  }
  const ctx = cv.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);
  const L = 56, R = 12, T = 30, B = 30;
  const pw = w - L - R, ph = h - T - B;
  const p = mc.plot;
  let end = -Infinity;
  for (const kind of KINDS) if (p[kind].t.length) end = Math.max(end, p[kind].t[p[kind].t.length - 1]);
  const from = end - PLOT_WINDOW_S;
  const first = {};
  let shown = 0;
  let lo = Infinity, hi = -Infinity;
  for (const kind of KINDS) {
    const b = p[kind];
    let f = b.t.length;
    while (f > 0 && b.t[f - 1] >= from) f--;
    first[kind] = f;
    shown += b.t.length - f;
    for (const s of b.values) for (let k = f; k < s.length; k++) {
      const v = s[k];
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  if (!(hi >= lo)) { lo = -1; hi = 1; }
  const pad = Math.max((hi - lo) * 0.08, 0.02);
  lo -= pad; hi += pad;
  const x = (t) => L + ((t - from) / PLOT_WINDOW_S) * pw;
  const y = (v) => T + (1 - (v - lo) / (hi - lo)) * ph;

  // grid, ticks, axis labels
  ctx.font = '11px system-ui, sans-serif';
  ctx.strokeStyle = '#e3e6ea';
  ctx.fillStyle = '#444';
  ctx.lineWidth = 1;
  ctx.setLineDash([]);
  ctx.textAlign = 'center';
  ctx.textBaseline = 'top';
  for (let s = 0; s <= PLOT_WINDOW_S; s += 2) {
    const px = L + (s / PLOT_WINDOW_S) * pw;
    ctx.beginPath(); ctx.moveTo(px, T); ctx.lineTo(px, T + ph); ctx.stroke();
    ctx.fillText(`${s - PLOT_WINDOW_S}`, px, T + ph + 4);
  }
  ctx.textAlign = 'right';
  ctx.textBaseline = 'middle';
  const step = niceStep(hi - lo, 5);
  const digits = Math.max(0, -Math.floor(Math.log10(step)));
  for (let v = Math.ceil(lo / step) * step; v <= hi; v += step) {
    ctx.beginPath(); ctx.moveTo(L, y(v)); ctx.lineTo(L + pw, y(v)); ctx.stroke();
    ctx.fillText(v.toFixed(digits), L - 5, y(v));
  }
  ctx.strokeStyle = '#888';
  ctx.strokeRect(L, T, pw, ph);
  ctx.textAlign = 'right';
  ctx.textBaseline = 'bottom';
  ctx.fillText('time (s)', L + pw, h - 2);
  ctx.save();
  ctx.translate(12, T + ph / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textAlign = 'center';
  ctx.fillText('angle (rad)', 0, 0);
  ctx.restore();

  // lines: target dashed, command dotted, state solid
  ctx.save();
  ctx.beginPath(); ctx.rect(L, T, pw, ph); ctx.clip();
  const styles = { target: [[7, 4], 1.5], command: [[2, 3], 1.5], state: [[], 2] };
  p.joints.forEach((_, j) => {
    for (const kind of KINDS) {
      const s = p[kind].values[j] || [], ts = p[kind].t;
      ctx.strokeStyle = COLOURS[j % COLOURS.length];
      ctx.setLineDash(styles[kind][0]);
      ctx.lineWidth = styles[kind][1];
      ctx.beginPath();
      let pen = false;
      for (let k = first[kind]; k < s.length; k++) {
        if (!Number.isFinite(s[k])) { pen = false; continue; }
        if (pen) ctx.lineTo(x(ts[k]), y(s[k])); else ctx.moveTo(x(ts[k]), y(s[k]));
        pen = true;
      }
      ctx.stroke();
    }
  });
  ctx.restore();

  // legend (top): one colour per joint, then the line styles
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  ctx.font = '12px system-ui, sans-serif';
  let lx = L;
  const ly = 14;
  const item = (label, colour, dash) => {
    ctx.strokeStyle = colour; ctx.setLineDash(dash); ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(lx, ly); ctx.lineTo(lx + 20, ly); ctx.stroke();
    ctx.fillStyle = '#222';
    ctx.fillText(label, lx + 24, ly);
    lx += 32 + ctx.measureText(label).width;
  };
  p.joints.forEach((name, j) => item(name, COLOURS[j % COLOURS.length], []));
  lx += 10;
  item('target', '#555', styles.target[0]);
  item('command', '#555', styles.command[0]);
  item('state', '#555', []);
  ctx.setLineDash([]);
  if (!shown) {
    ctx.fillStyle = '#888'; ctx.textAlign = 'center';
    ctx.fillText('no plot data', L + pw / 2, T + ph / 2);
  }
}

// ---------------------------------------------------------------- video
// Binary frame: byte 0 channel (1 camera, 2 stereo), bytes 1..8 int64 LE source stamp, then JPEG.
// One decode per channel at a time; frames arriving meanwhile replace each other (newest wins).
const channels = { 1: makeChannel('camera'), 2: makeChannel('stereo') };
function makeChannel(id) {
  return { img: $(id), busy: false, pending: null, url: null, frames: 0, received: 0, dropped: 0, errors: 0 };
}

function onBinary(buf) {
  if (!(buf instanceof ArrayBuffer) || buf.byteLength < 10) return;
  const dv = new DataView(buf);
  const ch = channels[dv.getUint8(0)];
  if (!ch) return;
  ch.received++;
  const frame = { stamp: dv.getBigInt64(1, true).toString(), data: new Uint8Array(buf, 9) };
  if (ch.busy) {
    if (ch.pending) ch.dropped++;
    ch.pending = frame;
    return;
  }
  showFrame(ch, frame);
}

async function showFrame(ch, frame) {
  ch.busy = true;
  const url = URL.createObjectURL(new Blob([frame.data], { type: 'image/jpeg' }));
  try {
    ch.img.src = url;
    await ch.img.decode();
    if (ch.url) URL.revokeObjectURL(ch.url);
    ch.url = url;
    ch.frames++;
    ch.img.dataset.frames = ch.frames;
    ch.img.dataset.stamp = frame.stamp;
  } catch (e) {
    URL.revokeObjectURL(url);
    ch.errors++;
    ch.img.dataset.errors = ch.errors;
    if (ch.url) ch.img.src = ch.url;
    if (ch.errors === 1) log('error', `${ch.img.id}: a frame could not be decoded`);
  }
  ch.busy = false;
  const next = ch.pending;
  ch.pending = null;
  if (next) showFrame(ch, next);
}

// ---------------------------------------------------------------- start
window.addEventListener('resize', () => drawPlot());
setInterval(updateView, 50);
updateView();
drawPlot();
connect();

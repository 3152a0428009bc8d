#!/usr/bin/env node
// tests/console: the operator console page (components/console/web) driven in Debian's chromium
// (headless, puppeteer-core pinned by package-lock.json beside this file).
//
//   node console_page.mjs --url URL --scenario load|estop|killed|stale|screenshot
//        [--expect a,b,c] [--expect-stereo] [--instance X] [--cycles N] [--unconfirmed first|all]
//        [--out DIR] [--timeout-s 60] [--chromium /usr/bin/chromium]
//
// Output: one JSON object per line on stdout ({"event": ...}), then a final
// {"ok":true|false,"error":"...",...}; exit code 0 iff ok. Every wait is on a condition, bounded
// by the one overall --timeout-s. Integer nanosecond times (t_ns) are printed as exact JSON
// integers (not rounded through a double).
//
// The page's DOM/attribute contract this script relies on (keep in sync with console.js):
//   #view            data-stale="true|false" (false = socket open and a state message within
//                    hello.view_stale_s), data-conn="open|connecting|closed"
//   #estop           the E-STOP button (fixed, top right, saturated red); data-sent-ns = page wall
//                    clock (performance.timeOrigin + performance.now(), integer ns) of the last
//                    e-stop request sent
//   #reset, #enable  first click shows #reset-confirm / #enable-confirm (attribute `hidden`
//                    removed) for 5 s; only a click on the confirm button sends the request; all
//                    four buttons are `disabled` while #view is stale
//   #components tbody tr[data-instance=NAME][data-alive=true|false][data-status=OK|DEGRADED|..]
//                    class ok (green) / warn (amber) / bad (red)
//   #plot            <canvas>, data-samples = plot samples received so far (in state messages,
//                    all three series), data-samples-target|command|state = per series
//   #camera, #stereo <img>, data-frames = frames shown, data-stamp = source stamp (decimal ns)
//   #log             the messages (every refused request)
//   window.mimicConsole = {state, hello, plot:{joints, target|command|state:{t:[server wall s],
//                    values:[joint][sample]}, received, receivedBy}, sent, results (last 50),
//                    lastId, connected, stale, lastStateMs}
import fs from 'node:fs';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

// ---------------------------------------------------------------- arguments
const opts = { url: '', scenario: '', expect: [], expectStereo: false, instance: '', cycles: 10,
  unconfirmed: 'first', out: '.', timeoutS: 60, chromium: '/usr/bin/chromium' };
{
  const a = process.argv.slice(2);
  const value = (i) => { if (i + 1 >= a.length) usage(`${a[i]} needs a value`); return a[i + 1]; };
  for (let i = 0; i < a.length; i++) {
    switch (a[i]) {
      case '--url': opts.url = value(i++); break;
      case '--scenario': opts.scenario = value(i++); break;
      case '--expect': opts.expect = value(i++).split(',').map((s) => s.trim()).filter(Boolean); break;
      case '--expect-stereo': opts.expectStereo = true; break;
      case '--instance': opts.instance = value(i++); break;
      case '--cycles': opts.cycles = Number(value(i++)); break;
      case '--unconfirmed': opts.unconfirmed = value(i++); break;
      case '--out': opts.out = value(i++); break;
      case '--timeout-s': opts.timeoutS = Number(value(i++)); break;
      case '--chromium': opts.chromium = value(i++); break;
      case '--help': case '-h': usage(); break;
      default: usage(`unknown argument ${a[i]}`);
    }
  }
  if (!opts.url) usage('--url is required');
  if (!['load', 'estop', 'killed', 'stale', 'screenshot'].includes(opts.scenario)) usage('bad --scenario');
  if (opts.scenario === 'killed' && !opts.instance) usage('--instance is required for killed');
  if (!(opts.cycles >= 1) || !(opts.timeoutS > 0)) usage('bad --cycles / --timeout-s');
  if (!['first', 'all'].includes(opts.unconfirmed)) usage('--unconfirmed first|all');
}
function usage(error) {
  const text = 'usage: node console_page.mjs --url URL --scenario load|estop|killed|stale|screenshot ' +
    '[--expect a,b] [--expect-stereo] [--instance X] [--cycles N] [--unconfirmed first|all] [--out DIR] ' +
    '[--timeout-s 60] [--chromium PATH]';
  if (!error) { process.stdout.write(text + '\n'); process.exit(0); }
  process.stdout.write(JSON.stringify({ ok: false, error: `${error}; ${text}` }) + '\n');
  process.exit(2);
}

// ---------------------------------------------------------------- output, time
// raw: {key: 'decimal integer string'} appended as exact JSON integers.
function emit(obj, raw = {}) {
  let s = JSON.stringify(obj);
  for (const [k, v] of Object.entries(raw)) {
    if (!/^-?\d+$/.test(String(v))) throw new Error(`${k} is not an integer: ${v}`);
    s = `${s.slice(0, -1)}${s.length > 2 ? ',' : ''}${JSON.stringify(k)}:${v}}`;
  }
  process.stdout.write(s + '\n');
}
const deadline = Date.now() + opts.timeoutS * 1000;
const remaining = () => Math.max(1, deadline - Date.now());
let finished = false;
function finish(result, raw) {
  if (finished) return;
  finished = true;
  emit(result, raw);
  process.exitCode = result.ok ? 0 : 1;
}

// In-page helpers, installed before the page's own scripts.
function pageHelpers() {
  const mc = () => window.mimicConsole;
  const fnv = (data) => {
    let h = 0x811c9dc5;
    for (let i = 0; i < data.length; i++) { h ^= data[i]; h = Math.imul(h, 0x01000193) >>> 0; }
    return h;
  };
  window.__t = {
    wallNs() {
      const o = performance.timeOrigin, whole = Math.floor(o);
      return (BigInt(whole) * 1000000n + BigInt(Math.round((o - whole + performance.now()) * 1e6))).toString();
    },
    connected() { const v = document.getElementById('view'); return !!(v && v.dataset.conn === 'open' && mc() && mc().hello); },
    fresh() { const v = document.getElementById('view'); return !!(v && v.dataset.stale === 'false' && mc().state); },
    safety() { const s = mc() && mc().state; return s && s.safety ? s.safety : null; },
    row(name) {
      for (const tr of document.querySelectorAll('#components tbody tr')) if (tr.dataset.instance === name) return tr;
      return null;
    },
    visible(el) { return !!el && !el.hidden && el.offsetParent !== null && el.getClientRects().length > 0; },
    // a result with ok:false for a request sent after sinceId
    refused(sinceId) { return mc().results.find((r) => typeof r.id === 'number' && r.id > sinceId && r.ok === false) || null; },
    // the largest range of a plotted joint's state over the last `windowS` of the plot buffer,
    // counting only samples after plot time `since`; null while there is less data than that
    range(windowS, since) {
      const p = mc().plot.state;
      if (!p.t.length) return null;
      const end = p.t[p.t.length - 1];
      const first = p.t.find((t) => t > since);
      if (first === undefined || end - first < windowS) return null;
      let widest = 0;
      for (const s of p.values) {
        let lo = Infinity, hi = -Infinity;
        for (let k = p.t.length - 1; k >= 0 && p.t[k] >= end - windowS; k--) {
          if (s[k] < lo) lo = s[k];
          if (s[k] > hi) hi = s[k];
        }
        widest = Math.max(widest, hi - lo);
      }
      return widest;
    },
    // the robot moving (a joint ranged over more than minDelta) / holding (none over maxDelta)
    moving(minDelta, windowS, since) { const r = this.range(windowS, since); return r !== null && r > minDelta; },
    still(maxDelta, windowS, since) { const r = this.range(windowS, since); return r !== null && r <= maxDelta; },
    plotEnd() { const p = mc().plot.state; return p.t.length ? p.t[p.t.length - 1] : -Infinity; },
    imgHash(img) {
      const w = Math.min(img.naturalWidth, 320), h = Math.max(1, Math.round(img.naturalHeight * w / img.naturalWidth));
      const c = document.createElement('canvas');
      c.width = w; c.height = h;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0, w, h);
      return fnv(g.getImageData(0, 0, w, h).data);
    },
    // counts changes of an <img>: data-stamp changed AND the pixels differ
    watch: {},
    imgChanges(id) {
      const img = document.getElementById(id);
      const w = (this.watch[id] ??= { stamp: null, hash: null, changes: 0 });
      if (!img || !img.complete || !img.naturalWidth || !img.dataset.stamp) return w.changes;
      if (img.dataset.stamp === w.stamp) return w.changes;
      const hash = this.imgHash(img);
      if (w.stamp !== null && hash !== w.hash) w.changes++;
      w.stamp = img.dataset.stamp;
      w.hash = hash;
      return w.changes;
    },
    snapshot() {
      const s = mc() && mc().state;
      const v = document.getElementById('view');
      return { conn: v && v.dataset.conn, stale: v && v.dataset.stale, seq: s ? s.seq : null,
        safety: s ? s.safety : null, sent: mc() ? mc().sent : null,
        rows: [...document.querySelectorAll('#components tbody tr')].map((tr) => `${tr.dataset.instance}:${tr.dataset.alive}`),
        results: mc() ? mc().results.slice(-3) : [] };
    },
  };
}

// ---------------------------------------------------------------- browser
let browser = null;
const pageErrors = [];

async function openPage() {
  browser = await puppeteer.launch({
    executablePath: opts.chromium, headless: true, protocolTimeout: opts.timeoutS * 1000 + 10000,
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
  });
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900, deviceScaleFactor: 1 });
  page.on('pageerror', (e) => { pageErrors.push(String(e.message || e)); emit({ event: 'page_error', message: String(e.message || e) }); });
  page.on('console', (m) => { if (m.type() === 'error') emit({ event: 'console', type: m.type(), text: m.text() }); });
  await page.evaluateOnNewDocument(pageHelpers);
  await page.goto(opts.url, { waitUntil: 'load', timeout: remaining() });
  await waitFor(page, 'connected (hello received)', () => window.__t.connected());
  emit({ event: 'connected', hello: await page.evaluate(() => window.mimicConsole.hello) });
  return page;
}

// Waits until fn (run in the page) returns something truthy; returns it.
async function waitFor(page, what, fn, arg = null, polling = 25) {
  try {
    const handle = await page.waitForFunction(fn, { timeout: remaining(), polling }, arg);
    const v = await handle.jsonValue();
    await handle.dispose();
    if (v && typeof v === 'object' && v.refused) throw new Error(`request refused while waiting for ${what}: ${JSON.stringify(v.refused)}`);
    if (pageErrors.length) throw new Error(`page error: ${pageErrors[0]}`);
    return v;
  } catch (e) {
    if (/refused|page error/.test(e.message)) throw e;
    let snap = null;
    try { snap = await page.evaluate(() => window.__t.snapshot()); } catch { /* page gone */ }
    throw new Error(`timed out waiting for ${what} (${e.message.split('\n')[0]}); page: ${JSON.stringify(snap)}`);
  }
}

const waitRowsAlive = (page, names) => waitFor(page, `rows alive: ${names.join(',')}`,
  (n) => n.every((name) => { const tr = window.__t.row(name); return tr && tr.dataset.alive === 'true'; }), names);
const waitFresh = (page, what = 'a fresh view') => waitFor(page, what, () => window.__t.fresh());

// ---------------------------------------------------------------- screenshot check
async function measure(page) {
  return page.evaluate(() => {
    window.scrollTo(0, 0);
    const box = (el) => { const b = el.getBoundingClientRect(); return { x: b.left + scrollX, y: b.top + scrollY, w: b.width, h: b.height }; };
    return {
      estop: box(document.getElementById('estop')),
      rows: [...document.querySelectorAll('#components tbody tr')].map((tr) => ({
        instance: tr.dataset.instance, alive: tr.dataset.alive, status: tr.dataset.status, cls: tr.className, box: box(tr) })),
    };
  });
}

async function screenshotChecked(page, file) {
  let shot = null, layout = null;
  for (let attempt = 0; attempt < 5 && !shot; attempt++) {  // the layout must not move under the shot
    const before = await measure(page);
    const png = await page.screenshot({ path: file, fullPage: true, type: 'png' });
    const after = await measure(page);
    if (JSON.stringify(before) === JSON.stringify(after)) { shot = Buffer.from(png); layout = after; }
  }
  if (!shot) throw new Error('the page layout kept changing during the screenshot');
  const checker = await browser.newPage();
  try {
    return await checker.evaluate(async (b64, lay) => {
      const img = new Image();
      img.src = `data:image/png;base64,${b64}`;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.naturalWidth; c.height = img.naturalHeight;
      const g = c.getContext('2d', { willReadFrequently: true });
      g.drawImage(img, 0, 0);
      const fraction = (b, pred) => {
        const x0 = Math.max(0, Math.ceil(b.x) + 1), y0 = Math.max(0, Math.ceil(b.y) + 1);
        const x1 = Math.min(c.width, Math.floor(b.x + b.w) - 1), y1 = Math.min(c.height, Math.floor(b.y + b.h) - 1);
        if (x1 <= x0 || y1 <= y0) return 0;
        const d = g.getImageData(x0, y0, x1 - x0, y1 - y0).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 4) if (pred(d[i], d[i + 1], d[i + 2])) n++;
        return n / (d.length / 4);
      };
      const red = (r, gg, b) => r > 150 && gg < 90 && b < 90;
      const green = (r, gg, b) => gg > 120 && gg > r + 20 && gg > b + 20;
      const amber = (r, gg, b) => r > 200 && gg > 150 && b < 170 && r > b + 60;
      const checks = { width: c.width, height: c.height, estop_red: fraction(lay.estop, red), rows: {} };
      const failures = [];
      if (checks.estop_red < 0.6) failures.push(`E-STOP box only ${(checks.estop_red * 100).toFixed(0)}% saturated red`);
      for (const r of lay.rows) {
        if (r.alive !== 'true') continue;
        const ok = r.status === 'OK';
        const f = fraction(r.box, ok ? green : amber);
        checks.rows[r.instance] = { status: r.status, colour: ok ? 'green' : 'amber', fraction: Number(f.toFixed(3)) };
        if (f < 0.5) failures.push(`row ${r.instance} (alive, ${r.status}) only ${(f * 100).toFixed(0)}% ${ok ? 'green' : 'amber'}`);
      }
      const all = g.getImageData(0, 0, c.width, c.height).data;
      const colours = new Set();
      let sum = 0, sum2 = 0;
      const step = 4 * 7;  // every 7th pixel is plenty
      for (let i = 0; i < all.length; i += step) {
        colours.add(((all[i] >> 4) << 8) | ((all[i + 1] >> 4) << 4) | (all[i + 2] >> 4));
        const l = 0.299 * all[i] + 0.587 * all[i + 1] + 0.114 * all[i + 2];
        sum += l; sum2 += l * l;
      }
      const n = all.length / step;
      checks.distinct_colours = colours.size;
      checks.luma_std = Number(Math.sqrt(Math.max(0, sum2 / n - (sum / n) ** 2)).toFixed(1));
      if (colours.size < 16 || checks.luma_std < 8) failures.push('the screenshot is (nearly) uniform');
      checks.estop_red = Number(checks.estop_red.toFixed(3));
      return { checks, failures };
    }, shot.toString('base64'), layout);
  } finally {
    await checker.close();
  }
}

// ---------------------------------------------------------------- scenarios
async function scenarioLoad(page) {
  await waitRowsAlive(page, opts.expect);
  emit({ event: 'rows_alive', instances: opts.expect });
  await page.evaluate(() => {
    const cv = document.getElementById('plot');
    window.__t.plotBase = { samples: Number(cv.dataset.samples), url: cv.toDataURL() };
  });
  const plot = await waitFor(page, 'the plot: >= 20 new samples and changed pixels', () => {
    const cv = document.getElementById('plot');
    const b = window.__t.plotBase;
    const samples = Number(cv.dataset.samples);
    return samples >= b.samples + 20 && cv.toDataURL() !== b.url ? { from: b.samples, to: samples } : false;
  }, null, 100);
  emit({ event: 'plot', samples: plot });
  for (const id of opts.expectStereo ? ['camera', 'stereo'] : ['camera']) {
    const changes = await waitFor(page, `#${id} changed twice (stamp and pixels)`,
      (i) => { const n = window.__t.imgChanges(i); return n >= 2 ? n : false; }, id, 30);
    emit({ event: 'video', id, changes, frames: await page.$eval(`#${id}`, (e) => Number(e.dataset.frames)) });
  }
  fs.mkdirSync(opts.out, { recursive: true });
  const file = path.resolve(opts.out, 'console.png');
  const { checks, failures } = await screenshotChecked(page, file);
  const missing = opts.expect.filter((n) => !checks.rows[n]);
  if (missing.length) failures.push(`expected rows not alive in the screenshot: ${missing.join(',')}`);
  if (failures.length) return { ok: false, error: failures.join('; '), screenshot: file, checks };
  return { ok: true, screenshot: file, checks };
}

async function clickConfirmed(page, op) {
  await waitFor(page, `a fresh view and #${op} enabled`, (o) => window.__t.fresh() && !document.getElementById(o).disabled, op);
  const id0 = await page.evaluate(() => window.mimicConsole.lastId);
  await page.click(`#${op}`);
  await waitFor(page, `#${op}-confirm shown`, (o) => { const c = document.getElementById(`${o}-confirm`); return window.__t.visible(c) && !c.disabled; }, op);
  await page.click(`#${op}-confirm`);
  await waitFor(page, `the ${op} request sent`, (i) => window.mimicConsole.lastId > i, id0);
  return id0;
}

async function scenarioEstop(page) {
  await page.evaluate(() => { window.__t.enabledAt = -Infinity; });
  for (let cycle = 1; cycle <= opts.cycles; cycle++) {
    await waitFor(page, `cycle ${cycle}: fresh view, enabled, not latched, robot moving`, () => {
      const s = window.__t.safety();
      return window.__t.fresh() && s && s.enabled === true && !s.estop_latched &&
        window.__t.moving(0.005, 0.5, window.__t.enabledAt);
    });
    const before = await page.$eval('#estop', (e) => e.dataset.sentNs);
    const id0 = await page.evaluate(() => window.mimicConsole.lastId);
    const clickedAt = await page.evaluate(() => window.__t.plotEnd());
    await page.click('#estop');
    const tNs = await waitFor(page, 'data-sent-ns of the e-stop', (b) => {
      const v = document.getElementById('estop').dataset.sentNs;
      return v && v !== b ? v : false;
    }, before);
    emit({ event: 'estop_click', cycle }, { t_ns: tNs });
    await waitFor(page, 'estop_latched', (i) => window.__t.refused(i) ? { refused: window.__t.refused(i) }
      : window.__t.safety() && window.__t.safety().estop_latched === true, id0);
    // the page shows the robot holding: its plotted joints still (1 mrad) for 0.5 s
    await waitFor(page, 'the robot holding (state plot still for 0.5 s)',
      (since) => window.__t.still(0.001, 0.5, since), clickedAt);
    emit({ event: 'held', cycle });

    if (cycle === 1 || opts.unconfirmed === 'all') {
      await waitFor(page, 'a fresh view and #reset enabled', () => window.__t.fresh() && !document.getElementById('reset').disabled);
      const sent0 = await page.evaluate(() => window.mimicConsole.sent);
      const shownAt = Date.now();
      await page.click('#reset');
      await waitFor(page, '#reset-confirm shown', () => window.__t.visible(document.getElementById('reset-confirm')));
      await page.evaluate(() => { window.__t.expSeq = null; });
      const expSeq = await waitFor(page, 'the unconfirmed reset to expire', () => {
        if (window.__t.visible(document.getElementById('reset-confirm'))) return false;
        window.__t.expSeq ??= window.mimicConsole.state.seq;
        return window.__t.expSeq;
      });
      const expiryS = (Date.now() - shownAt) / 1000;
      const after = await waitFor(page, 'a state newer than the expiry',
        (seq) => { const s = window.mimicConsole.state; return s.seq > seq ? { seq: s.seq, safety: s.safety } : false; }, expSeq);
      const sent1 = await page.evaluate(() => window.mimicConsole.sent);
      if (sent1 !== sent0) throw new Error(`an unconfirmed reset sent ${sent1 - sent0} request(s)`);
      if (!after.safety || after.safety.estop_latched !== true) throw new Error(`not latched after an unconfirmed reset: ${JSON.stringify(after)}`);
      if (expiryS < 4.5 || expiryS > 7) throw new Error(`the confirmation expired after ${expiryS.toFixed(2)} s, not 5 s`);
      emit({ event: 'unconfirmed_reset_ignored', cycle, expiry_s: Number(expiryS.toFixed(2)), seq: after.seq });
    }

    let id = await clickConfirmed(page, 'reset');
    await waitFor(page, 'the e-stop released', (i) => window.__t.refused(i) ? { refused: window.__t.refused(i) }
      : window.__t.safety() && window.__t.safety().estop_latched === false, id);
    emit({ event: 'reset', cycle });
    id = await clickConfirmed(page, 'enable');
    await waitFor(page, 'enabled', (i) => window.__t.refused(i) ? { refused: window.__t.refused(i) }
      : window.__t.safety() && window.__t.safety().enabled === true, id);
    await page.evaluate(() => { const t = window.mimicConsole.plot.state.t; window.__t.enabledAt = t.length ? t[t.length - 1] : -Infinity; });
    emit({ event: 'enabled', cycle });
  }
  return { ok: true, cycles: opts.cycles };
}

async function scenarioKilled(page) {
  await waitRowsAlive(page, [opts.instance]);
  emit({ event: 'ready', instance: opts.instance });
  const seen = await waitFor(page, `${opts.instance}'s row red`, (name) => {
    const tr = window.__t.row(name);
    if (!tr) return { gone: true };
    return tr.dataset.alive === 'false' ? { t_ns: window.__t.wallNs(), cls: tr.className } : false;
  }, opts.instance, 20);
  if (seen.gone) throw new Error(`${opts.instance}'s row disappeared instead of turning red`);
  if (seen.cls !== 'bad') throw new Error(`${opts.instance}'s row is not alive but its class is '${seen.cls}'`);
  emit({ event: 'red', instance: opts.instance }, { t_ns: seen.t_ns });
  return { ok: true, instance: opts.instance };
}

async function scenarioStale(page) {
  await waitFor(page, 'a fresh view with the e-stop latched',
    () => window.__t.fresh() && window.__t.safety() && window.__t.safety().estop_latched === true);
  emit({ event: 'ready' });
  const tNs = await waitFor(page, '#view data-stale="true"',
    () => document.getElementById('view').dataset.stale === 'true' ? window.__t.wallNs() : false, null, 20);
  const probe = await page.evaluate(() => {
    const ids = ['reset', 'enable', 'reset-confirm', 'enable-confirm'];
    const disabled = Object.fromEntries(ids.map((i) => [i, document.getElementById(i).disabled]));
    const sent0 = window.mimicConsole.sent;
    for (const i of ids) document.getElementById(i).click();
    for (const i of ids) document.getElementById(i).click();  // a confirm shown by the first would be clicked now
    return { disabled, sent0, sent1: window.mimicConsole.sent, banner: document.getElementById('view').textContent.replace(/\s+/g, ' ').trim() };
  });
  const enabled = Object.entries(probe.disabled).filter(([, d]) => !d).map(([i]) => i);
  if (enabled.length) throw new Error(`enabled while stale: ${enabled.join(',')}`);
  if (probe.sent1 !== probe.sent0) throw new Error(`clicks on a stale view sent ${probe.sent1 - probe.sent0} request(s)`);
  emit({ event: 'stale', banner: probe.banner }, { t_ns: tNs });
  await waitFresh(page, 'a fresh view again');
  const safety = await page.evaluate(() => window.__t.safety());
  if (!safety || safety.estop_latched !== true) throw new Error(`the e-stop is not latched after the stale period: ${JSON.stringify(safety)}`);
  emit({ event: 'fresh' });
  return { ok: true };
}

async function scenarioScreenshot(page) {
  await waitRowsAlive(page, opts.expect);
  await waitFor(page, 'a camera frame shown', () => {
    const img = document.getElementById('camera');
    return Number(img.dataset.frames) >= 1 && img.complete && img.naturalWidth > 0;
  });
  fs.mkdirSync(opts.out, { recursive: true });
  const file = path.resolve(opts.out, 'console.png');
  await page.screenshot({ path: file, type: 'png' });
  return { ok: true, screenshot: file };
}

// ---------------------------------------------------------------- main
const watchdog = setTimeout(() => {
  finish({ ok: false, error: `overall timeout (${opts.timeoutS} s) exceeded`, scenario: opts.scenario });
  if (browser && browser.process()) browser.process().kill('SIGKILL');
  process.exit(1);
}, opts.timeoutS * 1000 + 5000);

let result;
try {
  const page = await openPage();
  const run = { load: scenarioLoad, estop: scenarioEstop, killed: scenarioKilled, stale: scenarioStale,
    screenshot: scenarioScreenshot }[opts.scenario];
  result = await run(page);
  if (pageErrors.length && result.ok) result = { ok: false, error: `page errors: ${pageErrors.join(' | ')}` };
} catch (e) {
  result = { ok: false, error: String(e && e.message ? e.message : e) };
}
result.scenario = opts.scenario;
if (browser) {
  const proc = browser.process();
  await Promise.race([browser.close().catch(() => {}), new Promise((r) => setTimeout(r, 5000))]);
  if (proc && proc.exitCode === null && proc.signalCode === null) proc.kill('SIGKILL');
}
clearTimeout(watchdog);
finish(result);

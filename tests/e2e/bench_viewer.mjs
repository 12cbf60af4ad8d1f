// Viewer benchmark (not a test; BENCHMARKS.md, "Viewer"): a 30 s run at 1 kHz (30 001 samples)
// in headless Chromium against the real server.
//   node tests/e2e/bench_viewer.mjs PATH/TO/rollout-server [scenario] [formats] [opens]
// Prints, for the stored run: time to open it with each samples form in `formats` (default
// "json,arrow": the JSON document and the Arrow IPC stream), `opens` times each (default 5),
// alternating, after one uncounted first open per form (module compilation and texture warm-up,
// printed as first_open). click_to_plotted runs from setting the page's hash to the run (what a
// click on its link does) until the page has fetched the samples, built and plotted the views and
// two animation frames have passed (the plotted frame is on screen); its parts are the viewer's
// User Timing measures. Then the cost of one slider move (seek: animation + values + plot
// cursors), and the frame intervals while the replay plays at 1x; for a live run of the same
// length at 10x: the per-frame cost of live updates (new frames appended, animation redrawn, and
// every 250 ms the plots re-decimated), and the frame intervals meanwhile. Costs are the viewer's
// own User Timing measures (run_view.js, enabled by __rolloutPerf); intervals come from rAF.
import path from 'node:path';
import { startServer, launchBrowser, until } from './harness.mjs';

const binary = path.resolve(process.argv[2] || process.env.ROLLOUT_SERVER);
const scenario = process.argv[3] || 'unicycle.straight';
const formats = (process.argv[4] || 'json,arrow').split(',');
const opens = Number(process.argv[5] || 5);
const PARAMS = { duration: 30, output_dt: 0.001 };

function stats(xs) {
  if (!xs.length) return { n: 0 };
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  const r = (v) => Math.round(v * 100) / 100;
  return { n: s.length, median: r(q(0.5)), p95: r(q(0.95)), max: r(s[s.length - 1]) };
}

async function post(base, body) {
  const res = await fetch(`${base}/api/runs`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const doc = await res.json();
  if (res.status !== 202) throw new Error(`POST /api/runs ${res.status}: ${JSON.stringify(doc)}`);
  return doc.id;
}

// rAF intervals (ms) collected in the page for `ms` milliseconds.
function frameIntervals(page, ms) {
  return page.evaluate((dur) => new Promise((resolve) => {
    const out = [];
    let last = performance.now();
    const t0 = last;
    const step = (now) => {
      out.push(now - last);
      last = now;
      if (now - t0 < dur) requestAnimationFrame(step); else resolve(out.slice(1));
    };
    requestAnimationFrame(step);
  }), ms);
}

const measures = (page, name) => page.evaluate((n) => performance.getEntriesByName(n).map((e) => e.duration), name);

// Opens the stored run from the new-run page with the given samples form: the ms from setting the
// hash to two animation frames after the summary is ready, the open's User Timing measures, and
// the samples request's first and last byte (Resource Timing, ms after the hash was set).
async function openStored(page, id, format) {
  await page.evaluate((f) => { globalThis.__rolloutSamplesFormat = f; location.hash = '#/new'; }, format);
  await page.waitForSelector('.param-row');
  await page.evaluate(() => { performance.clearMeasures(); performance.clearResourceTimings(); });
  return page.evaluate((rid) => new Promise((resolve) => {
    const t0 = performance.now();
    location.hash = `#/runs/${rid}`;
    const done = () => {
      const ms = performance.now() - t0;
      const measures = Object.fromEntries(['rollout:open-stored', 'rollout:open-fetch+decode', 'rollout:open-setup'].map((n) => [n, performance.getEntriesByName(n).map((e) => e.duration)]));
      const r = performance.getEntriesByType('resource').find((e) => /\/samples\?/.test(e.name));
      const samples = r && { firstByte: r.responseStart - t0, lastByte: r.responseEnd - t0, transferred: r.encodedBodySize };
      resolve({ ms, measures, samples });
    };
    const poll = () => {
      if (document.querySelector('[data-testid=summary][data-ready=true]')) requestAnimationFrame(() => requestAnimationFrame(done));
      else setTimeout(poll, 2);
    };
    poll();
  }), id);
}

const server = await startServer(binary);
const browser = await launchBrowser();
try {
  const page = await browser.context.newPage();
  await page.addInitScript(() => { globalThis.__rolloutPerf = true; });
  const id = await post(server.base, { scenario, params: PARAMS });
  await until(async () => ['succeeded', 'failed', 'cancelled'].includes((await (await fetch(`${server.base}/api/runs/${id}`)).json()).status), { timeout: 120000, message: 'batch run done' });
  const rows = (await (await fetch(`${server.base}/api/runs/${id}/samples?format=json`)).json()).rows.length;
  const gpu = await (async () => {
    await page.goto(`${server.base}/#/new`);
    await page.waitForSelector('.param-row');
    return page.evaluate(() => {
      const gl = document.createElement('canvas').getContext('webgl');
      const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
      return gl ? (ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : 'webgl') : 'none';
    });
  })();

  // the bytes of each form from the server's route, decoded (a form the server does not answer
  // is an error, not a figure)
  const bytes = {};
  for (const f of formats) {
    const res = await fetch(`${server.base}/api/runs/${id}/samples?format=${f}`);
    if (!res.ok) throw new Error(`GET samples?format=${f}: HTTP ${res.status} ${await res.text()}`);
    bytes[f] = (await res.arrayBuffer()).byteLength;
  }
  const first = {};
  const open = Object.fromEntries(formats.map((f) => [f, []]));
  const openApp = Object.fromEntries(formats.map((f) => [f, []]));
  const openParts = {};
  const samplesTransfer = Object.fromEntries(formats.map((f) => [f, []]));
  for (let k = -1; k < opens; k++) for (const format of formats) {
    const o = await openStored(page, id, format);
    if (k < 0) {
      first[format] = Math.round(o.ms);
      continue;
    }
    open[format].push(o.ms);
    openApp[format].push(...o.measures['rollout:open-stored']);
    for (const m of ['rollout:open-fetch+decode', 'rollout:open-setup']) ((openParts[format] ||= {})[m] ||= []).push(...o.measures[m]);
    if (o.samples) samplesTransfer[format].push(o.samples);
  }
  // how many points each plot draws per series (decimated) against the samples it holds
  const plotPoints = await page.evaluate(() => [...document.querySelectorAll('.plot')].map((p) => Number(p.dataset.points)));

  // slider moves: 200 seeks across the run, one per animation frame
  await page.evaluate(() => performance.clearMeasures());
  const seekFrames = await page.evaluate(() => new Promise((resolve) => {
    const slider = document.getElementById('replay-slider');
    const out = [];
    let k = 0;
    let last = performance.now();
    const step = (now) => {
      out.push(now - last);
      last = now;
      slider.value = String((k * 37) % 1001);
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      if (++k < 200) requestAnimationFrame(step); else resolve(out.slice(1));
    };
    requestAnimationFrame(step);
  }));
  const seek = await measures(page, 'rollout:seek');

  // replay playing at 1x for 3 s
  await page.focus('#replay-slider');
  await page.keyboard.press('Home');
  await page.click('.timeline .play');
  const playFrames = await frameIntervals(page, 3000);
  await page.click('.timeline .play');

  // live: the same run length streamed at 10x (3 s of wall time)
  const liveId = await post(server.base, { scenario, params: PARAMS, mode: 'live', speed: 10 });
  await page.evaluate(() => performance.clearMeasures());
  await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, liveId);
  await page.waitForSelector('.live-controls:not([hidden])', { timeout: 20000 });
  const liveFrames = await frameIntervals(page, 2500);
  await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 60000 });
  const live = await measures(page, 'rollout:live-frame');
  const livePlots = await measures(page, 'rollout:live-frame+plots');
  const liveRows = Number(await page.getAttribute('.page[data-samples]', 'data-samples'));
  // where the live page's time went: every measure by name (count, total, max)
  const liveBreakdown = await page.evaluate(() => {
    const by = {};
    for (const e of performance.getEntriesByType('measure')) {
      const b = (by[e.name] ||= { n: 0, total_ms: 0, max_ms: 0 });
      b.n++;
      b.total_ms = Math.round((b.total_ms + e.duration) * 10) / 10;
      b.max_ms = Math.max(b.max_ms, Math.round(e.duration * 10) / 10);
    }
    return by;
  });

  console.log(JSON.stringify({
    scenario, params: PARAMS, stored_rows: rows, samples_bytes: bytes, samples_source: 'server', live_rows_on_page: liveRows, webgl_renderer: gpu, points_per_plot: plotPoints,
    open_stored_ms: Object.fromEntries(formats.map((f) => [f, {
      click_to_plotted: stats(open[f]), runs: open[f].map((v) => Math.round(v)), first_open: first[f],
      app_synchronous: stats(openApp[f]), parts: Object.fromEntries(Object.entries(openParts[f] || {}).map(([m, v]) => [m, stats(v)])),
      samples_request: { first_byte: stats(samplesTransfer[f].map((x) => x.firstByte)), last_byte: stats(samplesTransfer[f].map((x) => x.lastByte)), transferred_bytes: samplesTransfer[f].length ? samplesTransfer[f][0].transferred : undefined },
    }])),
    slider_move_ms: { seek_cost: stats(seek), frame_interval: stats(seekFrames) },
    replay_1x_frame_interval_ms: stats(playFrames),
    live_10x_ms: { frame_cost: stats(live), frame_cost_with_plot_refresh: stats(livePlots), frame_interval: stats(liveFrames), breakdown: liveBreakdown },
  }, null, 2));
} finally {
  await browser.close();
  await server.stop();
}

// Studies viewer benchmark (not a test; BENCHMARKS.md, "Studies viewer"): a 1 000-member grid
// study (unicycle.circle_start, 40 start angles x 25 final times, keep decimated) in headless
// Chromium against the real server.
//   node tests/e2e/bench_studies.mjs PATH/TO/rollout-server [repeats]
// Prints, over `repeats` openings of the study page (the first includes module warm-up): wall
// time from the route change to the heat map drawn and to the overlay of every member's path
// drawn (two animation frames after each view marks itself drawn: the pixels are on screen), and
// to the first paths on the overlay (it draws them as they arrive),
// and the viewer's own User Timing measures (studies/*_view.js, enabled by __rolloutPerf): the
// heat map's draw, the overlay's draw (each partial draw while paths arrive, and the last), and
// the overlay's reading of the 1 000 paths (one samples request per member); then 20 redraws of
// each view with its data in hand. CPU times (main thread, renderer process) come from the
// DevTools protocol's Performance metrics, next to the wall times.
import os from 'node:os';
import path from 'node:path';
import { startServer, launchBrowser, until } from './harness.mjs';

const binary = path.resolve(process.argv[2] || process.env.ROLLOUT_SERVER);
const repeats = Number(process.argv[3] || 5);
const REDRAWS = 20;
const SPEC = {
  scenario: 'unicycle.circle_start',
  vary: { grid: [{ param: 'start_angle_deg', range: { from: 0, to: 351, steps: 40 } }, { param: 't_f', range: { from: 1, to: 3, steps: 25 } }] },
  keep: 'decimated',
  label: 'bench-studies',
};

function stats(xs) {
  if (!xs.length) return { n: 0 };
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  const r = (v) => Math.round(v * 10) / 10;
  return { n: s.length, median: r(q(0.5)), max: r(s[s.length - 1]), runs: xs.map(r) };
}

const server = await startServer(binary);
const browser = await launchBrowser();
try {
  const t0 = Date.now();
  // ROLLOUT_BENCH_STUDY=ID (with ROLLOUT_E2E_URL) measures a study the server already holds
  let study = { id: process.env.ROLLOUT_BENCH_STUDY };
  if (!study.id) {
    const res = await fetch(`${server.base}/api/studies`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(SPEC) });
    study = await res.json();
    if (res.status !== 202) throw new Error(`POST /api/studies ${res.status}: ${JSON.stringify(study)}`);
  }
  const done = await until(async () => {
    const s = await (await fetch(`${server.base}/api/studies/${study.id}`)).json();
    return ['succeeded', 'failed', 'cancelled'].includes(s.status) ? s : null;
  }, { timeout: 600000, interval: 250, message: 'study done' });
  const studySeconds = (Date.now() - t0) / 1000;
  const page = await browser.context.newPage();
  await page.addInitScript(() => { globalThis.__rolloutPerf = true; });
  // CPU time of the page's main thread (ThreadTime) and of the whole renderer process
  // (ProcessTime: also raster and network threads), in s, from the DevTools protocol: on a loaded
  // machine these, unlike wall time, count only the work the page did.
  const cdp = await browser.context.newCDPSession(page);
  await cdp.send('Performance.enable', { timeDomain: 'threadTicks' });
  const cpu = async () => {
    const m = Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((x) => [x.name, x.value]));
    return { thread: m.ThreadTime * 1000, process: m.ProcessTime * 1000 };
  };
  const openCpu = { thread: [], process: [] };
  await page.goto(`${server.base}/#/studies`);
  await page.waitForSelector('[data-testid=studies-table]');
  const heat = [];
  const overlay = [];
  const first = [];
  const names = ['rollout:study-heatmap', 'rollout:study-overlay-draw', 'rollout:study-overlay-fetch'];
  const own = Object.fromEntries(names.map((n) => [n, []]));
  for (let k = 0; k < repeats; k++) {
    await page.evaluate(() => { location.hash = '#/studies'; });
    await page.waitForSelector('[data-testid=studies-table]');
    await page.evaluate(() => performance.clearMeasures());
    const c0 = await cpu();
    const t = await page.evaluate((id) => new Promise((resolve) => {
      const start = performance.now();
      const out = {};
      location.hash = `#/studies/${id}`;
      const poll = () => {
        if (out.first === undefined && Number(document.querySelector('[data-view=overlay]')?.dataset.paths) > 0) {
          out.first = performance.now() - start;
        }
        for (const v of ['heatmap', 'overlay']) {
          if (out[v] === undefined && document.querySelector(`[data-view=${v}][data-drawn=true]`)) {
            out[v] = null;
            requestAnimationFrame(() => requestAnimationFrame(() => {
              out[v] = performance.now() - start;
              if (out.heatmap != null && out.overlay != null) resolve(out);
            }));
          }
        }
        if (out.heatmap === undefined || out.overlay === undefined) setTimeout(poll, 2);
      };
      poll();
    }), study.id);
    const c1 = await cpu();
    openCpu.thread.push(c1.thread - c0.thread);
    openCpu.process.push(c1.process - c0.process);
    heat.push(t.heatmap);
    overlay.push(t.overlay);
    first.push(t.first);
    for (const n of names) {
      const xs = await page.evaluate((m) => performance.getEntriesByName(m).map((e) => e.duration), n);
      // of the overlay's draws, the last: the one with every path
      own[n].push(...(n === 'rollout:study-overlay-draw' ? xs.slice(-1) : xs));
    }
  }
  const paths = await page.getAttribute('[data-view=overlay]', 'data-paths');
  // Redraws with the data in hand: the machine is shared and loaded, so besides the median the
  // minimum of REDRAWS is given as the closest wall-clock figure to the draw's own cost. Each is
  // a change of the view's picker (another figure, another colouring), which redraws it whole.
  const redraw = async (selector, measureName) => {
    const options = await page.$$eval(`${selector} option`, (os) => os.map((o) => o.value));
    await page.evaluate(() => performance.clearMeasures());
    const c0 = await cpu();
    for (let k = 0; k < REDRAWS; k++) {
      await page.selectOption(selector, options[(k + 1) % options.length]);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
    }
    const c1 = await cpu();
    const xs = await page.evaluate((m) => performance.getEntriesByName(m).map((e) => e.duration), measureName);
    const per = (v) => Math.round((v / REDRAWS) * 10) / 10;
    return { ...stats(xs), min: Math.round(Math.min(...xs) * 10) / 10, main_thread_cpu_per_redraw: per(c1.thread - c0.thread), renderer_cpu_per_redraw: per(c1.process - c0.process) };
  };
  const heatmapRedraw = await redraw('[data-testid=heatmap-figure]', 'rollout:study-heatmap');
  const overlayRedraw = await redraw('[data-testid=overlay-by]', 'rollout:study-overlay-draw');
  console.log(JSON.stringify({
    spec: SPEC, members: done.members, status: done.status, study_wall_s: Math.round(studySeconds * 10) / 10, overlay_paths: Number(paths),
    route_to_heatmap_drawn_ms: stats(heat),
    route_to_first_paths_drawn_ms: stats(first),
    route_to_overlay_drawn_ms: stats(overlay),
    open_cpu_ms: { main_thread: stats(openCpu.thread), renderer_process: stats(openCpu.process) },
    viewer_measures_ms: Object.fromEntries(names.map((n) => [n, stats(own[n])])),
    heatmap_redraw_ms: heatmapRedraw,
    overlay_redraw_ms: overlayRedraw,
    load_average: os.loadavg().map((v) => Math.round(v * 10) / 10),
  }, null, 2));
} finally {
  await browser.close();
  await server.stop();
}

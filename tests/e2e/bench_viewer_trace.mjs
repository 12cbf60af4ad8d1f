// Viewer benchmark, where an open's time goes (not a test; BENCHMARKS.md, "Viewer"): opens a
// stored 30 s run at 1 kHz as bench_viewer.mjs does (from the new-run page, Arrow samples, after
// one uncounted first open) under a Chromium trace of the renderer's main thread, and prints per
// open and as medians: the moments of the open (ms after setting the hash: the samples' first and
// last byte, the column store ready, the views set up, the open's synchronous part done, uPlot's
// draws done, the summary seen ready, two animation frames later) and the main thread's busy
// time in that window by what Chromium ran (its top-level tasks, by the source that posted them;
// the task in which the views are set up on its own).
//   node tests/e2e/bench_viewer_trace.mjs PATH/TO/rollout-server [scenario] [opens]
// The trace ("toplevel" and User Timing only) adds a few ms per open.
import path from 'node:path';
import { startServer, launchBrowser, until } from './harness.mjs';

const binary = path.resolve(process.argv[2] || process.env.ROLLOUT_SERVER);
const scenario = process.argv[3] || 'unicycle.straight';
const opens = Number(process.argv[4] || 7);

// what posted a main-thread task (its src_file), named for the table
const KINDS = [
  [/proxy_impl|proxy_main/, 'frame (style, layout, paint, commit)'],
  [/response_body_loader|simple_watcher|background_url_loader|resource_load_info|data_pipe/, 'network: response bodies, loads'],
  [/event_target/, 'hashchange (route, page built)'],
  [/dom_timer/, 'timers'],
  [/incremental-marking|marker|sweeper|heap/, 'garbage collection'],
];
const kindOf = (src) => (KINDS.find(([re]) => re.test(src)) || [null, 'other'])[1];

const median = (xs) => {
  const s = xs.filter(Number.isFinite).sort((a, b) => a - b);
  return s.length ? Math.round(s[Math.floor(s.length / 2)] * 10) / 10 : null;
};

const server = await startServer(binary);
const browser = await launchBrowser();
try {
  const res = await fetch(`${server.base}/api/runs`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ scenario, params: { duration: 30, output_dt: 0.001 } }) });
  const { id } = await res.json();
  await until(async () => ['succeeded', 'failed', 'cancelled'].includes((await (await fetch(`${server.base}/api/runs/${id}`)).json()).status), { timeout: 120000, message: 'batch run done' });
  const page = await browser.context.newPage();
  await page.addInitScript(() => { globalThis.__rolloutPerf = true; globalThis.__rolloutSamplesFormat = 'arrow'; });
  await page.goto(`${server.base}/#/new`);
  const cdp = await page.context().newCDPSession(page);
  // one open as bench_viewer.mjs times it, its moments read from User and Resource Timing
  const open = async () => {
    await page.evaluate(() => { location.hash = '#/new'; });
    await page.waitForSelector('.param-row');
    await page.evaluate(() => { performance.clearMeasures(); performance.clearMarks(); performance.clearResourceTimings(); });
    return page.evaluate((rid) => new Promise((resolve) => {
      performance.mark('bench:click');
      const t0 = performance.now();
      location.hash = `#/runs/${rid}`;
      const end = (name) => { const e = performance.getEntriesByName(name).at(-1); return e ? e.startTime + e.duration - t0 : NaN; };
      let ready;
      const done = () => {
        performance.mark('bench:plotted');
        const r = performance.getEntriesByType('resource').find((e) => /\/samples\?/.test(e.name));
        resolve({
          samples_first_byte: r ? r.responseStart - t0 : NaN, samples_last_byte: r ? r.responseEnd - t0 : NaN,
          column_store: end('rollout:open-fetch+decode'), views_set_up: end('rollout:open-setup'), open_synchronous_done: end('rollout:open-stored'),
          plots_drawn: end('rollout:seek'), summary_seen_ready: ready, click_to_plotted: performance.now() - t0,
        });
      };
      const poll = () => {
        if (document.querySelector('[data-testid=summary][data-ready=true]')) { ready = performance.now() - t0; requestAnimationFrame(() => requestAnimationFrame(done)); }
        else setTimeout(poll, 2);
      };
      poll();
    }), id);
  };
  await open();
  const rows = [];
  for (let k = 0; k < opens; k++) {
    const events = [];
    const collect = (e) => events.push(...e.value);
    cdp.on('Tracing.dataCollected', collect);
    await cdp.send('Tracing.start', { categories: 'toplevel,blink.user_timing', transferMode: 'ReportEvents' });
    const moments = await open();
    const complete = new Promise((r) => cdp.once('Tracing.tracingComplete', r));
    await cdp.send('Tracing.end');
    await complete;
    cdp.off('Tracing.dataCollected', collect);
    const click = events.find((e) => e.name === 'bench:click');
    const plotted = events.find((e) => e.name === 'bench:plotted');
    // the task in which the views are set up: the last body chunk read, then (in its microtasks)
    // the column store, the views, the plots and uPlot's draws
    const setup = events.find((e) => e.name === 'rollout:open-setup' && e.ph === 'b');
    const busy = {};
    // a task is the posted task (ThreadControllerImpl::RunTask, which names its source) and the
    // microtask checkpoint after it, where most of the viewer's script runs
    const onMain = events.filter((e) => e.ph === 'X' && e.pid === click.pid && e.tid === click.tid).sort((a, b) => a.ts - b.ts);
    const tasks = [];
    for (const e of onMain) {
      if (e.name === 'ThreadControllerImpl::RunTask') tasks.push({ ts: e.ts, end: e.ts + e.dur, src: (e.args && e.args.src_file) || '' });
      else if (e.name === 'BlinkScheduler_PerformMicrotaskCheckpoint' && tasks.length && e.ts >= tasks.at(-1).end) tasks.at(-1).end = e.ts + e.dur;
    }
    for (const t of tasks) {
      const ms = (Math.min(t.end, plotted.ts) - Math.max(t.ts, click.ts)) / 1000;
      if (ms <= 0) continue;
      const builds = setup && setup.ts >= t.ts && setup.ts <= t.end;
      const kind = builds ? 'the task that sets the views up (last chunk, views, plots, draws)' : kindOf(t.src);
      busy[kind] = (busy[kind] || 0) + ms;
    }
    busy.total = Object.values(busy).reduce((a, b) => a + b, 0);
    rows.push({ moments, busy });
    console.error(JSON.stringify({ moments, busy }));
  }
  const kinds = [...new Set(rows.flatMap((r) => Object.keys(r.busy)))];
  console.log(JSON.stringify({
    scenario, opens,
    moments_ms_median: Object.fromEntries(Object.keys(rows[0].moments).map((k) => [k, median(rows.map((r) => r.moments[k]))])),
    main_thread_busy_ms_median: Object.fromEntries(kinds.map((k) => [k, median(rows.map((r) => r.busy[k] || 0))])),
  }, null, 1));
} finally {
  await browser.close();
  await server.stop();
}

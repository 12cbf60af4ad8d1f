// CPU-time companion of bench_viewer.mjs (BENCHMARKS.md, "Viewer"), for a loaded machine where
// wall times in the browser say little: the viewer's own modules under node's V8 (the engine
// Chromium runs them with), timed with process.cpuUsage (user + system of this process), median
// of 7 after a warm-up.
//   node tests/e2e/bench_viewer_cpu.mjs
// 1. A live plot refresh of a 25 001 x 23 run at 1 kHz streamed at 10x (2 500 new rows per
//    250 ms): the full re-decimation of every plot's rows (decimateMinMax) against the
//    incremental time buckets (TimeBucketDecimator.update + output).
// 2. Opening a stored run of that size: JSON text -> parse -> column store, against Arrow IPC
//    stream bytes -> column store (samples_load.js).
import { decimateMinMax, TimeBucketDecimator } from '../../web/src/decimate.js';
import { parseSamples } from '../../web/src/api.js';
import { parseArrowSamples } from '../../web/src/samples_load.js';
import { SeriesStore } from '../../web/src/series.js';

const A = await import('../../web/node_modules/apache-arrow/Arrow.node.mjs');
const ROWS = 25001;
const CH = 23;
const GROUPS = [4, 4, 4, 4, 3, 3];   // the ball-plate page's six plots: channels per plot
const WIDTH = 644;                   // a plot's width in pixels at 1366 x 900 (two columns)

function cpuMs(fn) {
  const a = process.cpuUsage();
  fn();
  const d = process.cpuUsage(a);
  return (d.user + d.system) / 1000;
}
async function cpuMsAsync(fn) {
  const a = process.cpuUsage();
  await fn();
  const d = process.cpuUsage(a);
  return (d.user + d.system) / 1000;
}
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const r2 = (v) => Math.round(v * 100) / 100;

const channels = Array.from({ length: CH }, (_, c) => ({ name: c ? `c${c}` : 't', unit: 'm', description: `channel ${c}` }));
const LIVE_ROWS = 100001;   // a 100 s run at 1 kHz, to show how each refresh grows with the run
const rows = Array.from({ length: LIVE_ROWS }, (_, i) => channels.map((_, c) => (c ? Math.sin(i * 1e-3 * (c + 1)) * (1 + c / 7) + 1e-9 * i : i * 1e-3)));
const store = SeriesStore.fromRows(channels, rows);
const colsOf = (g, n) => [store.t.subarray(0, n), ...Array.from({ length: g }, (_, k) => store.column(1 + k).subarray(0, n))];

// 1. a live refresh when `at` rows have arrived: the full re-decimation grows with the run, the
// incremental one reads the 2 500 new rows and writes the buckets
const live = {};
const REPS = 10;   // refreshes per timing, so the figures are above the clock's resolution
for (const at of [5000, 25000, 100000]) {
  const full = [];
  const incr = [];
  for (let rep = 0; rep < 8; rep++) {
    full.push(cpuMs(() => { for (let k = 0; k < REPS; k++) for (const g of GROUPS) decimateMinMax(colsOf(g, at), 2 * WIDTH); }) / REPS);
    const decs = Array.from({ length: REPS }, () => GROUPS.map((g) => {
      const d = new TimeBucketDecimator(g, { width: 1e-3, maxBuckets: WIDTH });
      d.update(colsOf(g, at - 2500));
      return d;
    }));
    incr.push(cpuMs(() => { for (let k = 0; k < REPS; k++) GROUPS.forEach((g, j) => { decs[k][j].update(colsOf(g, at)); decs[k][j].output(colsOf(g, at)); }); }) / REPS);
  }
  live[`${at}_rows`] = { full_redecimation: r2(median(full.slice(1))), incremental: r2(median(incr.slice(1))) };
}

// 2. decoding a stored run
const jsonText = JSON.stringify({ channels, rows: rows.slice(0, ROWS) });
const schema = new A.Schema(channels.map((c) => new A.Field(c.name, new A.Float64(), false, new Map([['unit', c.unit], ['description', c.description]]))));
const children = channels.map((_, c) => A.makeData({ type: new A.Float64(), length: ROWS, nullCount: 0, data: store.column(c).slice(0, ROWS) }));
const arrowBytes = A.tableToIPC(new A.Table(schema, [new A.RecordBatch(schema, A.makeData({ type: new A.Struct(schema.fields), length: ROWS, nullCount: 0, children }))]), 'stream');
const json = [];
const arrow = [];
await parseArrowSamples(arrowBytes);   // module warm-up
for (let rep = 0; rep < 8; rep++) {
  json.push(cpuMs(() => parseSamples(JSON.parse(jsonText))));
  const copy = arrowBytes.slice();   // a fresh response buffer each time, copied outside the timing
  arrow.push(await cpuMsAsync(() => parseArrowSamples(copy)));
}

console.log(JSON.stringify({
  node: process.version,
  live_refresh_cpu_ms: { new_rows: 2500, plots: GROUPS.length, channels_per_plot: GROUPS, ...live },
  open_decode_cpu_ms: { rows: ROWS, channels: CH, json_bytes: jsonText.length, arrow_bytes: arrowBytes.byteLength, json_parse_to_store: r2(median(json.slice(1))), arrow_to_store: r2(median(arrow.slice(1))) },
}, null, 2));

// Min/max decimation keeps every bucket's extremes, so a spike survives any zoom level.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { decimateMinMax, strideIndices, TimeBucketDecimator, decimateTimeBuckets } from '../../web/src/decimate.js';

test('short series pass through unchanged, non-finite becomes null', () => {
  const [x, y] = decimateMinMax([[0, 1, 2], [5, NaN, 7]], 100);
  assert.deepEqual(x, [0, 1, 2]);
  assert.deepEqual(y, [5, null, 7]);
});

test('30 s at 1 kHz decimated to 1000 points keeps the global min, max and a one-sample spike', () => {
  const n = 30001;
  const t = Float64Array.from({ length: n }, (_, i) => i * 1e-3);
  const y = Float64Array.from(t, (ti) => Math.sin(2 * Math.PI * 0.5 * ti));
  y[12345] = 42;  // a disturbance jump one sample wide
  y[20000] = -17;
  const [xd, yd] = decimateMinMax([t, y], 1000);
  assert.equal(xd.length, 1000);
  assert.equal(yd.length, 1000);
  assert.equal(Math.max(...yd), 42);
  assert.equal(Math.min(...yd), -17);
  // The first and last sample times bound the decimated x exactly.
  assert.equal(xd[0], 0);
  assert.equal(xd[xd.length - 1], t[n - 1]);
  // x stays non-decreasing (uPlot requires it).
  for (let i = 1; i < xd.length; i++) assert.ok(xd[i] >= xd[i - 1]);
});

test('each bucket emits its extremes in time order', () => {
  // bucket of 4 samples: max first then min
  const x = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11];
  const y = [0, 9, 1, -5, 0, 0, 0, 0, 3, 2, 1, 0];
  const [xd, yd] = decimateMinMax([x, y], 6);  // 3 buckets of 4
  assert.deepEqual(xd, [0, 3, 4, 7, 8, 11]);
  assert.deepEqual(yd, [9, -5, 0, 0, 3, 0]);
});

test('several series share the decimated x; an all-NaN bucket is a gap', () => {
  const x = Array.from({ length: 8 }, (_, i) => i);
  const a = [1, 2, 3, 4, 5, 6, 7, 8];
  const b = [NaN, NaN, NaN, NaN, 1, 1, 1, 2];
  const [xd, ad, bd] = decimateMinMax([x, a, b], 4);
  assert.deepEqual(xd, [0, 3, 4, 7]);
  assert.deepEqual(ad, [1, 4, 5, 8]);
  assert.deepEqual(bd, [null, null, 1, 2]);
});

test('a range [start, end) decimates only that window', () => {
  const x = Array.from({ length: 100 }, (_, i) => i);
  const [xd] = decimateMinMax([x, x], 10, 50, 100);
  assert.equal(xd[0], 50);
  assert.equal(xd[xd.length - 1], 99);
});

test('strideIndices ends at the last index and respects the budget', () => {
  const idx = strideIndices(0, 30001, 2000);
  assert.ok(idx.length <= 2001);
  assert.equal(idx[0], 0);
  assert.equal(idx[idx.length - 1], 30000);
  assert.deepEqual(strideIndices(3, 3, 10), []);
});

// A deterministic pseudo-random sequence (LCG), so a failure reproduces.
function lcg(seed) {
  let s = seed >>> 0;
  return () => {
    s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
    return s / 2 ** 32;
  };
}

// Rows as a live run delivers them: t at a fixed step from t0 (some repeated, as at a reset), two
// channels with NaN stretches and spikes.
function liveColumns(n, rand, { t0 = 0.5, dt = 1e-3 } = {}) {
  const t = new Float64Array(n);
  const a = new Float64Array(n);
  const b = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    t[i] = i === 0 ? t0 : t[i - 1] + (rand() < 0.02 ? 0 : dt);
    a[i] = Math.sin(7 * t[i]) + (rand() < 0.001 ? 40 * (rand() - 0.5) : 0);
    b[i] = rand() < 0.05 ? NaN : Math.round(rand() * 4);  // many ties between min and max rows
  }
  return [t, a, b];
}

const prefix = (cols, n) => cols.map((c) => c.subarray(0, n));

test('incremental time buckets equal a full decimation of the same rows after every chunk', () => {
  for (const seed of [1, 2, 3]) {
    const rand = lcg(seed);
    const cols = liveColumns(12000, rand);
    const opts = { width: 1e-3, maxBuckets: 300 };
    const dec = new TimeBucketDecimator(2, opts);
    let n = 0;
    while (n < cols[0].length) {
      n = Math.min(cols[0].length, n + 1 + Math.floor(rand() * 400));
      const view = prefix(cols, n);
      dec.update(view);
      assert.deepEqual(dec.output(view), decimateTimeBuckets(view, opts), `seed ${seed}, ${n} rows`);
    }
    // merged down to at most maxBuckets buckets of two points, and the width doubled to get there
    assert.ok(dec.count <= 300 && dec.count > 150, `buckets ${dec.count}`);
    assert.equal(dec.width, 1e-3 * 2 ** Math.round(Math.log2(dec.width / 1e-3)));
  }
});

test('the columns picked from a decimator of several equal a decimator of only those', () => {
  const rand = lcg(5);
  const [t, y1, y2] = liveColumns(12000, rand);
  const opts = { width: 1e-3, maxBuckets: 300 };
  const all = new TimeBucketDecimator(2, opts);
  const one = new TimeBucketDecimator(1, opts);
  for (const n of [1, 500, 7000, 12000]) {
    all.update(prefix([t, y1, y2], n));
    one.update(prefix([t, y2], n));
    assert.deepEqual(all.output(prefix([t, y1, y2], n), [1]), one.output(prefix([t, y2], n)), `${n} rows`);
    assert.deepEqual(all.output(prefix([t, y1, y2], n), [1, 0]), decimateTimeBuckets(prefix([t, y2, y1], n), opts), `${n} rows, reordered`);
  }
});

test('time buckets keep the global extremes, the first and last time, and a one-sample spike', () => {
  const n = 30001;
  const t = Float64Array.from({ length: n }, (_, i) => i * 1e-3);
  const y = Float64Array.from(t, (ti) => Math.sin(2 * Math.PI * 0.5 * ti));
  y[12345] = 42;
  y[20000] = -17;
  const dec = new TimeBucketDecimator(1, { width: 30 / 643, maxBuckets: 644 });
  dec.update([t, y]);
  const [xd, yd] = dec.output([t, y]);
  assert.ok(xd.length <= 2 * 644 && xd.length > 1000, `points ${xd.length}`);
  assert.equal(Math.max(...yd), 42);
  assert.equal(Math.min(...yd), -17);
  assert.equal(xd[0], 0);
  assert.equal(xd[xd.length - 1], 30);
  for (let i = 1; i < xd.length; i++) assert.ok(xd[i] >= xd[i - 1]);
});

test('a live update reads only the new rows: the cost of a frame does not grow with the run', () => {
  const rand = lcg(7);
  const cols = liveColumns(30000, rand);
  const dec = new TimeBucketDecimator(2, { width: 30 / 643, maxBuckets: 644 });
  dec.update(prefix(cols, 29900));
  const before = dec.rowsVisited;
  dec.update(prefix(cols, 29950));
  assert.equal(dec.rowsVisited - before, 50);
  dec.update(prefix(cols, 29950));  // no new rows: nothing read
  assert.equal(dec.rowsVisited - before, 50);
});

test('one-row buckets are one point; a bucket without finite values is a gap', () => {
  const x = [0, 1, 1.5, 2];
  const y = [5, NaN, NaN, 7];
  assert.deepEqual(decimateTimeBuckets([x, y], { width: 1, maxBuckets: 10 }), [[0, 1, 1.5, 2], [5, null, null, 7]]);
  assert.throws(() => new TimeBucketDecimator(1, { width: 0, maxBuckets: 4 }), /width/);
});

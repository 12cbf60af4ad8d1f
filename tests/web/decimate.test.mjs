// Min/max decimation keeps every bucket's extremes, so a spike survives any zoom level.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { decimateMinMax, strideIndices } from '../../web/src/decimate.js';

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

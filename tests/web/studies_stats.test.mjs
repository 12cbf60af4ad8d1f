// The distribution views' numbers: histogram bins, empirical CDF and quantiles of a figure over
// a study's members, against counts done by hand.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { finiteSorted, binCount, histogram, ecdf, quantile } from '../../web/src/studies/stats.js';

test('finite values of a column are sorted and skip failed members (null, NaN, missing)', () => {
  const rows = [{ e: 3 }, { e: null }, { e: -1 }, {}, { e: NaN }, { e: 2 }, { e: 'x' }];
  assert.deepEqual([...finiteSorted(rows, 'e')], [-1, 2, 3]);
});

test('Sturges bin count: ceil(log2 n) + 1, capped', () => {
  assert.equal(binCount(0), 1);
  assert.equal(binCount(1), 1);
  assert.equal(binCount(8), 4);
  assert.equal(binCount(9), 5);
  assert.equal(binCount(1000), 11);
  assert.equal(binCount(1e9), 31);
  assert.equal(binCount(1e30), 40);
});

test('histogram: equal-width bins, the maximum in the last bin, counts sum to n', () => {
  const v = Float64Array.from([0, 1, 2, 3, 4, 5, 6, 7, 8, 10]);
  const h = histogram(v, 5);
  assert.deepEqual(h.edges, [0, 2, 4, 6, 8, 10]);
  // [0,2): 0 1 | [2,4): 2 3 | [4,6): 4 5 | [6,8): 6 7 | [8,10]: 8 10
  assert.deepEqual(h.counts, [2, 2, 2, 2, 2]);
  const one = histogram(Float64Array.from([0.1, 0.1, 0.1]));
  assert.deepEqual(one, { edges: [-0.4, 0.6], counts: [3] });
  assert.deepEqual(histogram(new Float64Array(0)), { edges: [], counts: [] });
  const u = Float64Array.from({ length: 1000 }, (_, k) => k / 999).sort();
  const hu = histogram(u);
  assert.equal(hu.counts.length, 11);
  assert.equal(hu.counts.reduce((a, b) => a + b, 0), 1000);
});

test('empirical CDF steps at each distinct value by its multiplicity and ends at 1', () => {
  const c = ecdf(Float64Array.from([1, 2, 2, 2, 5]));
  assert.deepEqual(c, { x: [1, 2, 5], p: [0.2, 0.8, 1] });
  assert.deepEqual(ecdf(new Float64Array(0)), { x: [], p: [] });
});

test('quantiles interpolate between order statistics (position q (n - 1))', () => {
  const s = Float64Array.from([1, 2, 3, 4]);
  assert.equal(quantile(s, 0.5), 2.5);
  assert.equal(quantile(s, 0), 1);
  assert.equal(quantile(s, 1), 4);
  assert.equal(quantile(Float64Array.from([7]), 0.5), 7);
  assert.ok(Number.isNaN(quantile(new Float64Array(0), 0.5)));
});

// The overlay's reader of member paths: bounded concurrency, results in list order, a failed
// call in its place without failing the rest.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mapPool } from '../../web/src/studies/fetch_pool.js';

test('at most `limit` calls in flight; results keep the order; errors stay in their slot', async () => {
  let inFlight = 0;
  let peak = 0;
  const seen = [];
  const out = await mapPool([5, 1, 4, 2, 3, 0, 6], 3, async (v, k) => {
    inFlight++;
    peak = Math.max(peak, inFlight);
    await new Promise((r) => setTimeout(r, v));
    inFlight--;
    if (v === 4) throw new Error('four');
    return v * 10 + k;
  }, (k) => seen.push(k));
  assert.equal(peak, 3);
  assert.deepEqual(out.map((o) => (o && o.error ? o.error.message : o)), [50, 11, 'four', 23, 34, 5, 66]);
  assert.deepEqual([...seen].sort(), [0, 1, 2, 3, 4, 5, 6]);
  assert.deepEqual(await mapPool([], 4, async () => 1), []);
});

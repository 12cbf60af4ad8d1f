// The compared runs' paths widen a view's bounds by every sample, not a stride of them: a spike
// between strided samples would otherwise be drawn off the canvas.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { overlayBounds, mergeBounds } from '../../web/src/views/path_view.js';
import { SeriesStore } from '../../web/src/series.js';

test('overlay bounds cover every sample of every overlay and skip non-finite values', () => {
  const rows = Array.from({ length: 100 }, (_, i) => [i * 0.01, i * 0.1, -i * 0.05]);
  rows[37][1] = 99;    // not a multiple of any stride
  rows[50][2] = NaN;
  const a = { store: SeriesStore.fromRows(['t', 'x', 'y'], rows) };
  const b = { store: SeriesStore.fromRows(['t', 'x', 'y'], [[0, -3, 4]]) };
  const box = overlayBounds([a, b], 'x', 'y');
  assert.deepEqual(box, { xmin: -3, xmax: 99, ymin: -99 * 0.05, ymax: 4 });
  // a run without the path channels adds nothing
  const c = { store: SeriesStore.fromRows(['t', 'q1'], [[0, 1]]) };
  assert.deepEqual(overlayBounds([c], 'x', 'y'), { xmin: Infinity, xmax: -Infinity, ymin: Infinity, ymax: -Infinity });
});

test('merging with empty overlay bounds leaves a view\'s bounds as they are', () => {
  const b = { xmin: -1, xmax: 2, ymin: 0, ymax: 3 };
  assert.deepEqual(mergeBounds(b, overlayBounds([], 'x', 'y')), b);
  assert.deepEqual(mergeBounds(b, { xmin: -5, xmax: 0, ymin: 1, ymax: 7 }), { xmin: -5, xmax: 2, ymin: 0, ymax: 7 });
});

test('an overlay is drawn as its whole path plus a dot where that run is at the cursor time', async () => {
  const { drawOverlayPaths } = await import('../../web/src/views/path_view.js');
  // a recording 2-D context: only what drawPath and the dot use
  const calls = [];
  const ctx = new Proxy({}, {
    get: (_, name) => (name in ctxState ? ctxState[name] : (...args) => calls.push([name, ...args])),
    set: (_, name, v) => { ctxState[name] = v; return true; },
  });
  const ctxState = {};
  const T = { toScreen: (x, y) => [10 * x, -10 * y] };
  const rows = Array.from({ length: 11 }, (_, i) => [i * 0.1, i, 2 * i]);
  const o = { store: SeriesStore.fromRows(['t', 'x', 'y'], rows), color: '#e8590c' };
  drawOverlayPaths(ctx, T, [o], 'x', 'y', 0.45);   // sample 4 is the last with t <= 0.45
  const arcs = calls.filter((c) => c[0] === 'arc');
  assert.equal(arcs.length, 1);
  assert.deepEqual(arcs[0].slice(1, 3), [40, -80]);
  assert.ok(calls.filter((c) => c[0] === 'lineTo').length >= 9, 'the whole path');
  calls.length = 0;
  drawOverlayPaths(ctx, T, [o], 'x', 'y');         // no time: path only
  assert.equal(calls.filter((c) => c[0] === 'arc').length, 0);
});

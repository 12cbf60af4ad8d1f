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

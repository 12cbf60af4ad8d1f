// A study's axes and result views: grid entries (vector parameters spread as x0[0], x0[1], ...)
// become axes, their levels are the distinct values, the heat map puts the median of a figure
// over each cell's members into an equal-cell layout, the line takes the median per value.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { studyAxes, axisLevels, levelIndex, figureColumns, resultViews } from '../../web/src/studies/study_axes.js';
import { heatmapCells, cellRect, cellAt, labelStride } from '../../web/src/studies/heatmap_layout.js';
import { lineSeries } from '../../web/src/studies/line_series.js';
import { memberColors, samplesEvery, groupByColor, COLOR_STEPS } from '../../web/src/studies/member_colors.js';

const GRID = {
  vary: { grid: [{ param: 'rho_true', values: [0.1, 0.05] }, { param: 'sigma', range: { from: 0, to: 0.02, steps: 3 } }] },
  varied: [{ name: 'rho_true', unit: 'm' }, { name: 'sigma', unit: 'm' }],
  seeds: 2,
  keep: 'decimated',
};

// 2 x 3 points x 2 seeds = 12 members in the order the server numbers them (last axis fastest).
function gridRows() {
  const rows = [];
  let m = 0;
  for (const rho of [0.1, 0.05]) for (const sigma of [0, 0.01, 0.02]) for (let s = 0; s < 2; s++) {
    rows.push({ member: m, run_id: `r${m}`, status: 'succeeded', rho_true: rho, sigma, err: rho * 100 + sigma * 1000 + s });
    m++;
  }
  return rows;
}

test('grid entries are axes; a vector parameter is one axis over its spread columns', () => {
  assert.deepEqual(studyAxes(GRID), [{ param: 'rho_true', columns: ['rho_true'] }, { param: 'sigma', columns: ['sigma'] }]);
  const vec = { vary: { grid: [{ param: 'x0', values: [[1, 2, 0], [3, 4, 0]] }] }, varied: [{ name: 'x0[0]' }, { name: 'x0[1]' }, { name: 'x0[2]' }] };
  assert.deepEqual(studyAxes(vec), [{ param: 'x0', columns: ['x0[0]', 'x0[1]', 'x0[2]'] }]);
  const zip = { vary: { zip: [{ param: 'a', values: [1, 2] }, { param: 'b', values: [3, 4] }] }, varied: [{ name: 'a' }, { name: 'b' }] };
  assert.deepEqual(studyAxes(zip), [{ param: 'a + b', columns: ['a', 'b'] }]);
  assert.deepEqual(studyAxes({ vary: { random: { samples: 5, dists: {} } }, varied: [{ name: 'a' }] }), []);
});

test('levels: a scalar axis sorted by value, a vector axis in list order, labelled', () => {
  const rows = gridRows();
  assert.deepEqual(axisLevels(rows, { columns: ['rho_true'] }).map((l) => l.value), [0.05, 0.1]);
  const vrows = [{ member: 1, 'x0[0]': -10, 'x0[1]': 0 }, { member: 0, 'x0[0]': 10, 'x0[1]': 5 }, { member: 2, 'x0[0]': 10, 'x0[1]': 5 }];
  const axis = { columns: ['x0[0]', 'x0[1]'] };
  const levels = axisLevels(vrows, axis);
  assert.deepEqual(levels.map((l) => [l.label, l.value]), [['[10, 5]', 0], ['[-10, 0]', 1]]);
  assert.deepEqual(levelIndex(vrows, axis, levels), [1, 0, 0]);
});

test('figure columns are those neither fixed nor varied', () => {
  const cols = [{ name: 'member' }, { name: 'run_id' }, { name: 'status' }, { name: 'rho_true' }, { name: 'final_e', unit: 'm' }];
  assert.deepEqual(figureColumns(cols, [{ name: 'rho_true' }]), [{ name: 'final_e', unit: 'm' }]);
});

test('heat map cells hold the median of their seeds; a failed member counts but has no value', () => {
  const rows = gridRows();
  rows[11].err = null;  // rho 0.05, sigma 0.02, seed 1 failed
  rows[11].status = 'failed';
  const hm = heatmapCells(rows, { columns: ['sigma'] }, { columns: ['rho_true'] }, 'err');
  assert.equal(hm.nx, 3);
  assert.equal(hm.ny, 2);
  // row j = 0 is rho 0.05 (sorted), cell (i, j) = values[j * nx + i]; seeds give +0 and +1
  assert.deepEqual([...hm.values], [5.5, 15.5, 25, 10.5, 20.5, 30.5]);
  assert.deepEqual([...hm.counts], [2, 2, 2, 2, 2, 2]);
  const empty = heatmapCells(rows.map((r) => ({ ...r, err: NaN })), { columns: ['sigma'] }, { columns: ['rho_true'] }, 'err');
  assert.ok([...empty.values].every(Number.isNaN));
});

test('cells are equal rectangles with j = 0 at the bottom; a pixel finds its cell', () => {
  const box = { left: 40, top: 10, width: 300, height: 200 };
  assert.deepEqual(cellRect(3, 2, box, 0, 0), { x: 40, y: 110, w: 100, h: 100 });
  assert.deepEqual(cellRect(3, 2, box, 2, 1), { x: 240, y: 10, w: 100, h: 100 });
  assert.deepEqual(cellAt(3, 2, box, 41, 209), { i: 0, j: 0 });
  assert.deepEqual(cellAt(3, 2, box, 339, 11), { i: 2, j: 1 });
  assert.equal(cellAt(3, 2, box, 39, 50), null);
  assert.equal(cellAt(3, 2, box, 100, 211), null);
  assert.equal(labelStride(40, 400, 30), 3);
  assert.equal(labelStride(5, 400, 30), 1);
});

test('line: median, min and max over the seeds at each value; null where none finished', () => {
  const rows = gridRows().filter((r) => r.rho_true === 0.1);
  rows[5].err = null;
  const l = lineSeries(rows, { columns: ['sigma'] }, 'err');
  assert.deepEqual(l.x, [0, 0.01, 0.02]);
  assert.deepEqual(l.median, [10.5, 20.5, 30]);
  assert.deepEqual(l.min, [10, 20, 30]);
  assert.deepEqual(l.max, [11, 21, 30]);
  assert.deepEqual(l.n, [2, 2, 1]);
  const none = lineSeries(rows.map((r) => ({ ...r, err: null })), { columns: ['sigma'] }, 'err');
  assert.deepEqual(none.median, [null, null, null]);
});

test('result views follow what the study varies and what it kept', () => {
  assert.deepEqual(resultViews(GRID, true), ['heatmap', 'distribution', 'overlay']);
  assert.deepEqual(resultViews({ ...GRID, seeds: 1, keep: 'summary' }, true), ['heatmap']);
  const one = { vary: { grid: [{ param: 't_f', values: [1, 2, 3] }] }, varied: [{ name: 't_f' }], keep: 'full' };
  assert.deepEqual(resultViews(one, true), ['line', 'overlay']);
  assert.deepEqual(resultViews(one, false), ['line']);
  const rnd = { vary: { random: { samples: 100, seed: 1, dists: { a: { uniform: [0, 1] } } } }, varied: [{ name: 'a' }] };
  assert.deepEqual(resultViews(rnd, true), ['distribution', 'overlay']);
});

test('overlay colours: a palette for a few levels, the continuous scale for many', () => {
  const rows = gridRows();
  const few = memberColors(rows, { columns: ['sigma'] });
  assert.equal(few.kind, 'categorical');
  assert.deepEqual(few.entries.map((e) => e.label), ['0', '0.01', '0.02']);
  assert.equal(few.colors[0], few.entries[0].color);
  assert.equal(few.colors[2], few.entries[1].color);
  const many = Array.from({ length: 21 }, (_, k) => ({ member: k, a: k / 20 }));
  const c = memberColors(many, { columns: ['a'] });
  assert.equal(c.kind, 'continuous');
  assert.equal(c.colors[0], 'rgb(68, 1, 84)');
  assert.equal(c.colors[20], 'rgb(253, 231, 37)');
  // 64 steps of the ramp: a value between steps takes the nearest one
  assert.equal(COLOR_STEPS, 64);
  const near = memberColors([...many, { member: 21, a: 0.5 / 63 * 0.9 }], { columns: ['a'] });
  assert.equal(near.colors[21], 'rgb(68, 1, 84)');
  assert.deepEqual([...groupByColor(['r', 'g', 'r', 'b', 'g'])], [['r', [0, 2]], ['g', [1, 4]], ['b', [3]]]);
  assert.equal(samplesEvery(1001, 250), 5);
  assert.equal(samplesEvery(100, 250), 1);
});

// The colour scale of the heat map and the overlay: viridis at its table's stops, values mapped
// linearly or by log10, round legend ticks.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { viridis, colorScale, extent, niceTicks, NO_VALUE } from '../../web/src/studies/color_scale.js';

test('viridis passes through its stops and clamps outside [0, 1]', () => {
  assert.equal(viridis(0), 'rgb(68, 1, 84)');      // #440154
  assert.equal(viridis(0.5), 'rgb(38, 130, 142)'); // #26828e
  assert.equal(viridis(1), 'rgb(253, 231, 37)');   // #fde725
  assert.equal(viridis(-3), viridis(0));
  assert.equal(viridis(7), viridis(1));
  // half way between stops 0 (#440154) and 1/8 (#482878): the mean of the two, rounded
  assert.equal(viridis(1 / 16), 'rgb(70, 21, 102)');
});

test('a scale maps min to the first colour, max to the last, log by decades', () => {
  const s = colorScale(2, 4);
  assert.equal(s.t(3), 0.5);
  assert.equal(s.color(2), viridis(0));
  assert.equal(s.color(4), viridis(1));
  assert.equal(s.color(NaN), NO_VALUE);
  assert.equal(s.color(null), NO_VALUE);
  const l = colorScale(1e-3, 10, { log: true });
  assert.ok(Math.abs(l.t(0.1) - 0.5) < 1e-12);
  assert.equal(l.color(0), NO_VALUE);
  assert.equal(colorScale(5, 5).color(5), viridis(0.5));
});

test('extent skips what is not a finite number', () => {
  assert.deepEqual(extent([3, NaN, -2, null, 8, 'a']), [-2, 8]);
  assert.equal(extent([NaN]), null);
});

test('legend ticks are round numbers at steps of 1, 2 or 5 x 10^k inside the range', () => {
  assert.deepEqual(niceTicks(0, 1), [0, 0.2, 0.4, 0.6, 0.8, 1]);
  assert.deepEqual(niceTicks(0.013, 0.087, 4), [0.02, 0.04, 0.06, 0.08]);
  assert.deepEqual(niceTicks(-3, 12, 5), [0, 5, 10]);
  assert.deepEqual(niceTicks(0.1, 0.3, 2), [0.1, 0.2, 0.3]);
  assert.deepEqual(niceTicks(4, 4), [4]);
  assert.deepEqual(niceTicks(NaN, 1), []);
});

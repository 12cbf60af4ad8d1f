// The pool of charts kept between pages: taken by key, bounded, the oldest destroyed.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { takePlot, keepPlot } from '../../web/src/plot_pool.js';

const chart = (name, log) => ({ name, u: { destroy: () => log.push(name) } });

test('a kept chart is taken once, by its key', () => {
  const log = [];
  const a = chart('a', log);
  keepPlot('k1', a);
  assert.equal(takePlot('k2'), null);
  assert.equal(takePlot('k1'), a);
  assert.equal(takePlot('k1'), null, 'taken out of the pool');
  assert.deepEqual(log, []);
});

test('the pool is bounded: the oldest charts are destroyed, the newest kept', () => {
  const log = [];
  for (let i = 0; i < 20; i++) keepPlot(`n${i}`, chart(i, log));
  assert.deepEqual(log, [0, 1, 2, 3, 4, 5, 6, 7], 'twelve kept, the eight oldest destroyed');
  assert.equal(takePlot('n0'), null);
  assert.equal(takePlot('n19').name, 19);
  for (let i = 8; i < 19; i++) assert.equal(takePlot(`n${i}`).name, i);
});

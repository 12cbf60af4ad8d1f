import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SeriesStore, indexAtTime } from '../../web/src/series.js';

test('append grows past the initial capacity and keeps every row in order', () => {
  const s = new SeriesStore([{ name: 't' }, { name: 'x' }]);
  for (let k = 0; k < 30; k++) {
    s.append(Array.from({ length: 1000 }, (_, i) => [(k * 1000 + i) * 1e-3, k * 1000 + i]));
  }
  assert.equal(s.length, 30000);
  assert.equal(s.column('x')[29999], 29999);
  assert.equal(s.column('x').length, 30000);
  assert.equal(s.value('x', 12345), 12345);
  assert.equal(s.tEnd, 29999 * 1e-3);  // the same double the row carried
});

test('null on the wire becomes NaN; unknown channels are null', () => {
  const s = SeriesStore.fromRows(['t', 'a'], [[0, null], [1, 2]]);
  assert.ok(Number.isNaN(s.column('a')[0]));
  assert.equal(s.column('nope'), null);
});

test('indexAtTime finds the last sample at or before t', () => {
  const ts = [0, 0.5, 1, 1.5];
  assert.equal(indexAtTime(ts, -1), 0);
  assert.equal(indexAtTime(ts, 0.75), 1);
  assert.equal(indexAtTime(ts, 1), 2);
  assert.equal(indexAtTime(ts, 9), 3);
  assert.equal(indexAtTime([], 1), -1);
});

test('fromColumns equals fromRows', () => {
  const a = SeriesStore.fromColumns(['t', 'x'], [[0, 1, 2], [3, 4, 5]]);
  const b = SeriesStore.fromRows(['t', 'x'], [[0, 3], [1, 4], [2, 5]]);
  assert.deepEqual(Array.from(a.column('x')), Array.from(b.column('x')));
});

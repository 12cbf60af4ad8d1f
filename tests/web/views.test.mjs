// The pure parts of the per-system views: link lengths and targets from run parameters, and the
// comparison paths a unicycle run may carry.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { linkLengths, armTarget } from '../../web/src/views/arm.js';
import { comparisonPairs } from '../../web/src/views/unicycle.js';
import { SeriesStore } from '../../web/src/series.js';
import { armPoints } from '../../web/src/transforms.js';

test('link lengths come from params.l, else l1..ln, else a fit to ee_x, ee_y', () => {
  const q = ['q1', 'q2', 'q3'];
  assert.deepEqual(linkLengths({ l: [1, 1.5, 0.5] }, null, q), [1, 1.5, 0.5]);
  assert.deepEqual(linkLengths({ l1: 1, l2: 2, l3: 3 }, null, q), [1, 2, 3]);
  const l = [1.0, 1.5, 0.5];
  const rows = Array.from({ length: 50 }, (_, i) => {
    const qs = [Math.PI + 0.01 * i, -2.8 + 0.02 * i, -1.0 + 0.015 * i];
    const ee = armPoints(qs, l)[3];
    return [i * 0.1, ...qs, ...ee];
  });
  const store = SeriesStore.fromRows(['t', 'q1', 'q2', 'q3', 'ee_x', 'ee_y'], rows);
  // 1e-9: least squares on exact kinematics, well conditioned over this range of postures
  linkLengths({}, store, q).forEach((v, i) => assert.ok(Math.abs(v - l[i]) < 1e-9, `l${i + 1} = ${v}`));
});

test('the arm target: x* = (0, 1.5) for the 3-link preset; polar (2 pi, 0.2) about P = (0, 0.4) is (0.2, 0.4)', () => {
  assert.deepEqual(armTarget({ x_target: [0, 1.5] }).point, [0, 1.5]);
  const polar = armTarget({ P: [0, 0.4], x_target: [2 * Math.PI, 0.2] });
  assert.ok(Math.abs(polar.point[0] - 0.2) < 1e-12 && Math.abs(polar.point[1] - 0.4) < 1e-12);
  assert.deepEqual(polar.pole, [0, 0.4]);
  assert.equal(armTarget({}).point, null);
});

test('comparison paths are x_<name>/y_<name> or <name>_x/<name>_y pairs, not the arm EE', () => {
  assert.deepEqual(comparisonPairs(['t', 'x', 'y', 'x_cdw', 'y_cdw', 'ee_x', 'ee_y', 'ref_x', 'ref_y']), [['x_cdw', 'y_cdw', 'cdw'], ['ref_x', 'ref_y', 'ref']]);
  assert.deepEqual(comparisonPairs(['t', 'x', 'y', 'x_only']), []);
});

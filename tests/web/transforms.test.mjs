// The chart of ball-plate.md section 2 and the arm kinematics of tbg-arm-unicycle.md 4.1.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { chartToRotation, rotationToChart, matMul, matVec, fitTransform, padBounds, boundsOf, armPoints, inferLinkLengths } from '../../web/src/transforms.js';

const close = (a, b, tol, msg) => assert.ok(Math.abs(a - b) <= tol, `${msg}: ${a} vs ${b}`);

test('target attitude u = v = psi = 0 is R0 = +90 deg about ground y (section 2)', () => {
  const R = chartToRotation(0, 0, 0);
  const R0 = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]];
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) close(R[i][j], R0[i][j], 1e-15, `R[${i}][${j}]`);
  // The desired contact point Q (chart +x) is then at the bottom of the ball.
  const q = matVec(R, [1, 0, 0]);
  assert.deepEqual(q.map((v) => Math.round(v * 1e12) / 1e12), [0, 0, -1]);
});

test('R is a rotation, puts the contact point n(u,v) at the bottom, and round-trips to 1e-12', () => {
  // 1e-12: a few ulps of trig and asin/atan2 on O(1) values.
  for (const [u, v, psi] of [[0.3, -0.7, 0.2], [-1.2, 2.9, -3.0], [0.01, 0.02, 1.5]]) {
    const R = chartToRotation(u, v, psi);
    const RRt = matMul(R, [[R[0][0], R[1][0], R[2][0]], [R[0][1], R[1][1], R[2][1]], [R[0][2], R[1][2], R[2][2]]]);
    for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) close(RRt[i][j], i === j ? 1 : 0, 1e-12, 'orthogonal');
    const n = [Math.cos(u) * Math.cos(v), -Math.cos(u) * Math.sin(v), Math.sin(u)];
    const down = matVec(R, n);
    close(down[2], -1, 1e-12, 'contact at bottom');
    const back = rotationToChart(R);
    close(back.u, u, 1e-12, 'u');
    close(back.v, v, 1e-12, 'v');
    close(back.psi, psi, 1e-12, 'psi');
  }
});

test('psi is clockwise from above: e_u of the contact point maps to (cos psi, -sin psi, 0)', () => {
  const psi = 0.4;
  const R = chartToRotation(0, 0, psi);
  const a = matVec(R, [0, 0, 1]);  // e_u at u = v = 0 is chart +z
  close(a[0], Math.cos(psi), 1e-15, 'a_x');
  close(a[1], -Math.sin(psi), 1e-15, 'a_y');
});

test('fitTransform keeps aspect, centres, and flips y', () => {
  const f = fitTransform({ xmin: 0, xmax: 2, ymin: 0, ymax: 1 }, 400, 400);
  assert.equal(f.scale, 200);
  assert.deepEqual(f.toScreen(1, 0.5), [200, 200]);
  assert.deepEqual(f.toScreen(0, 1), [0, 100]);
  assert.deepEqual(f.toWorld(200, 200), [1, 0.5]);
  const p = padBounds(boundsOf([[0, 0], [0, 0]]), 0, 1);
  assert.deepEqual(p, { xmin: -0.5, xmax: 0.5, ymin: -0.5, ymax: 0.5 });
});

test('3-link arm of Table I starts with the EE at x0 (tbg-arm-unicycle.md 4.5)', () => {
  const l = [1.0, 1.5, 0.5];
  const q = [Math.PI, -11 * Math.PI / 12, -Math.PI / 3];
  const pts = armPoints(q, l);
  // x0 = (0.8024421301, 0.0346751771) printed to 1e-10.
  close(pts[3][0], 0.8024421301, 1e-9, 'ee x');
  close(pts[3][1], 0.0346751771, 1e-9, 'ee y');
});

test('link lengths are recovered from (q, ee) samples', () => {
  const l = [0.2, 0.2, 0.2, 0.2];
  const samples = [[0, 0.5, 1, 1], [0.3, -0.2, 1.5, 0.9], [0.1, 1, 0.2, -0.4], [1, 0.2, 0.3, 0.4]].map((q) => ({ q, ee: armPoints(q, l)[4] }));
  const got = inferLinkLengths(samples);
  got.forEach((v, i) => close(v, l[i], 1e-9, `l${i + 1}`));
  assert.equal(inferLinkLengths([]), null);
});

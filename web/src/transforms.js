// Geometry for the views: world (SI, y up) -> screen (pixels, y down) fits, and the ball's chart
// (u, v, psi) -> rotation matrix of ball-plate.md section 2. Pure: no DOM.

// Bounds {xmin, xmax, ymin, ymax} of points given as [x, y] pairs (non-finite skipped).
export function boundsOf(points, into = null) {
  const b = into ? { ...into } : { xmin: Infinity, xmax: -Infinity, ymin: Infinity, ymax: -Infinity };
  for (const [x, y] of points) {
    if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
    if (x < b.xmin) b.xmin = x;
    if (x > b.xmax) b.xmax = x;
    if (y < b.ymin) b.ymin = y;
    if (y > b.ymax) b.ymax = y;
  }
  return b;
}

export function isEmptyBounds(b) {
  return !(b.xmin <= b.xmax && b.ymin <= b.ymax);
}

// Grows bounds by a margin fraction and to at least minSpan on each axis (so a still point is
// not blown up to fill the screen).
export function padBounds(b, margin = 0.08, minSpan = 1e-3) {
  if (isEmptyBounds(b)) return { xmin: -1, xmax: 1, ymin: -1, ymax: 1 };
  let { xmin, xmax, ymin, ymax } = b;
  const cx = (xmin + xmax) / 2;
  const cy = (ymin + ymax) / 2;
  const w = Math.max(xmax - xmin, minSpan) * (1 + 2 * margin);
  const h = Math.max(ymax - ymin, minSpan) * (1 + 2 * margin);
  return { xmin: cx - w / 2, xmax: cx + w / 2, ymin: cy - h / 2, ymax: cy + h / 2 };
}

// A uniform-scale map of world bounds into a width x height viewport (pixels), centred, y up on
// screen. Returns {scale, toScreen([x, y]) -> [sx, sy], toWorld([sx, sy]) -> [x, y]}.
export function fitTransform(bounds, width, height, padPx = 0) {
  const w = Math.max(1e-12, bounds.xmax - bounds.xmin);
  const h = Math.max(1e-12, bounds.ymax - bounds.ymin);
  const availW = Math.max(1, width - 2 * padPx);
  const availH = Math.max(1, height - 2 * padPx);
  const scale = Math.min(availW / w, availH / h);
  const cx = (bounds.xmin + bounds.xmax) / 2;
  const cy = (bounds.ymin + bounds.ymax) / 2;
  const ox = width / 2;
  const oy = height / 2;
  return {
    scale,
    toScreen: (x, y) => [ox + (x - cx) * scale, oy - (y - cy) * scale],
    toWorld: (sx, sy) => [cx + (sx - ox) / scale, cy - (sy - oy) / scale],
  };
}

// ---- Ball attitude chart (ball-plate.md section 2) ----
// n(u,v) = (cos u cos v, -cos u sin v, sin u), e_u = dn/du, e_v = (dn/dv)/cos u;
// R = G(psi) E(u,v)^T with E = [e_u | e_v | n] and
// G(psi) = [[cos psi, -sin psi, 0], [-sin psi, -cos psi, 0], [0, 0, -1]].
// Matrices are row-major nested arrays [[r00, r01, r02], ...]; R maps chart vectors to ground.
export function chartBasis(u, v) {
  const cu = Math.cos(u), su = Math.sin(u), cv = Math.cos(v), sv = Math.sin(v);
  return {
    n: [cu * cv, -cu * sv, su],
    e_u: [-su * cv, su * sv, cu],
    e_v: [-sv, -cv, 0],
  };
}

export function chartToRotation(u, v, psi) {
  const { n, e_u, e_v } = chartBasis(u, v);
  const c = Math.cos(psi), s = Math.sin(psi);
  const G = [[c, -s, 0], [-s, -c, 0], [0, 0, -1]];
  // E^T has rows e_u, e_v, n.
  const Et = [e_u, e_v, n];
  return matMul(G, Et);
}

// Inverse of chartToRotation away from the poles (|u| < pi/2).
export function rotationToChart(R) {
  const n = [-R[2][0], -R[2][1], -R[2][2]];
  const u = Math.asin(Math.max(-1, Math.min(1, n[2])));
  const v = Math.atan2(-n[1], n[0]);
  const { e_u } = chartBasis(u, v);
  const a = matVec(R, e_u);
  const psi = Math.atan2(-a[1], a[0]);
  return { u, v, psi };
}

export function matMul(A, B) {
  const C = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  for (let i = 0; i < 3; i++)
    for (let j = 0; j < 3; j++)
      C[i][j] = A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j];
  return C;
}

export function matVec(A, x) {
  return [0, 1, 2].map((i) => A[i][0] * x[0] + A[i][1] * x[1] + A[i][2] * x[2]);
}

// Rotation by angle a about the vertical, applied to a 2-D vector.
export function rot2(a, x, y) {
  const c = Math.cos(a), s = Math.sin(a);
  return [c * x - s * y, s * x + c * y];
}

// ---- Planar arm (tbg-arm-unicycle.md section 4.1) ----
// Relative joint angles q, link lengths l: joint 1 at the origin, joint i+1 = joint i +
// l_i (cos th_i, sin th_i), th_i = q_1 + ... + q_i. Returns n+1 points, the last the EE.
export function armPoints(q, l) {
  const pts = [[0, 0]];
  let th = 0, x = 0, y = 0;
  for (let i = 0; i < q.length; i++) {
    th += q[i];
    x += l[i] * Math.cos(th);
    y += l[i] * Math.sin(th);
    pts.push([x, y]);
  }
  return pts;
}

// Link lengths when the run does not state them: least squares on samples of ee = sum_i l_i
// u(th_i), which is linear in l. samples: [{q: [...], ee: [x, y]}]. Returns null if ill-posed.
export function inferLinkLengths(samples) {
  if (!samples.length) return null;
  const n = samples[0].q.length;
  const AtA = Array.from({ length: n }, () => new Array(n).fill(0));
  const Atb = new Array(n).fill(0);
  for (const { q, ee } of samples) {
    let th = 0;
    const cs = [], sn = [];
    for (let i = 0; i < n; i++) {
      th += q[i];
      cs.push(Math.cos(th));
      sn.push(Math.sin(th));
    }
    for (let i = 0; i < n; i++) {
      Atb[i] += cs[i] * ee[0] + sn[i] * ee[1];
      for (let j = 0; j < n; j++) AtA[i][j] += cs[i] * cs[j] + sn[i] * sn[j];
    }
  }
  const l = solve(AtA, Atb);
  if (!l || l.some((v) => !Number.isFinite(v) || v <= 0)) return null;
  return l;
}

// Gaussian elimination with partial pivoting; null when singular.
export function solve(A, b) {
  const n = b.length;
  const M = A.map((row, i) => [...row, b[i]]);
  for (let k = 0; k < n; k++) {
    let p = k;
    for (let i = k + 1; i < n; i++) if (Math.abs(M[i][k]) > Math.abs(M[p][k])) p = i;
    if (Math.abs(M[p][k]) < 1e-12) return null;
    [M[k], M[p]] = [M[p], M[k]];
    for (let i = k + 1; i < n; i++) {
      const f = M[i][k] / M[k][k];
      for (let j = k; j <= n; j++) M[i][j] -= f * M[k][j];
    }
  }
  const x = new Array(n).fill(0);
  for (let i = n - 1; i >= 0; i--) {
    let s = M[i][n];
    for (let j = i + 1; j < n; j++) s -= M[i][j] * x[j];
    x[i] = s / M[i][i];
  }
  return x;
}

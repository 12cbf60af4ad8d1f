// The heat map of a grid study: members placed on the cells of two axes, each cell coloured by
// the median of a summary figure over the members it holds (noise seeds and the grid's other
// axes fall into the same cell), and where each cell goes on the canvas. Pure.
import { axisLevels, levelIndex } from './study_axes.js';
import { quantile } from './stats.js';

// {xs, ys (levels), nx, ny, values (Float64Array nx * ny, NaN for a cell without a finite value),
// counts (members per cell, finite or not)}. Cell (i, j) is values[j * nx + i].
export function heatmapCells(rows, xAxis, yAxis, figure) {
  const xs = axisLevels(rows, xAxis);
  const ys = axisLevels(rows, yAxis);
  const xi = levelIndex(rows, xAxis, xs);
  const yi = levelIndex(rows, yAxis, ys);
  const nx = xs.length;
  const ny = ys.length;
  const bucket = Array.from({ length: nx * ny }, () => []);
  const counts = new Int32Array(nx * ny);
  rows.forEach((r, k) => {
    if (xi[k] < 0 || yi[k] < 0) return;
    const c = yi[k] * nx + xi[k];
    counts[c]++;
    const v = r[figure];
    if (typeof v === 'number' && Number.isFinite(v)) bucket[c].push(v);
  });
  const values = Float64Array.from(bucket, (b) => (b.length ? quantile(Float64Array.from(b).sort(), 0.5) : NaN));
  return { xs, ys, nx, ny, values, counts };
}

// The pixel rectangle {x, y, w, h} of cell (i, j) inside box {left, top, width, height}: equal
// cells whatever the spacing of the values (a log range reads evenly), j = 0 at the bottom.
export function cellRect(nx, ny, box, i, j) {
  const w = box.width / nx;
  const h = box.height / ny;
  return { x: box.left + i * w, y: box.top + (ny - 1 - j) * h, w, h };
}

// The cell under a pixel, or null outside the box.
export function cellAt(nx, ny, box, px, py) {
  const i = Math.floor(((px - box.left) / box.width) * nx);
  const j = ny - 1 - Math.floor(((py - box.top) / box.height) * ny);
  return i >= 0 && i < nx && j >= 0 && j < ny ? { i, j } : null;
}

// Which level labels fit along an axis of `pixels` length at `minGap` pixels per label: every
// k-th, k the smallest that fits (always the first).
export function labelStride(count, pixels, minGap) {
  if (count <= 0) return 1;
  return Math.max(1, Math.ceil((count * minGap) / Math.max(1, pixels)));
}

// The colour of each member in the overlay of paths, by the level of one varied axis: a few
// levels (<= 10) get the viewer's palette and a legend list, more get the continuous scale with a
// colour bar (by value for a scalar axis, by position in the list for a vector one). Pure.
import { PALETTE } from '../palette.js';
import { axisLevels, levelIndex } from './study_axes.js';
import { colorScale, viridis, NO_VALUE } from './color_scale.js';

export const MAX_CATEGORIES = 10;

// The continuous scale in 64 steps: indistinguishable from the full ramp by eye, and the
// overlay strokes all paths of one colour as one canvas path (a few dozen strokes, not 1 000).
export const COLOR_STEPS = 64;

// {kind: 'categorical', entries: [{label, color}]} or {kind: 'continuous', scale, levels};
// colors: one CSS colour per row, in row order.
export function memberColors(rows, axis) {
  const levels = axisLevels(rows, axis);
  const at = levelIndex(rows, axis, levels);
  if (levels.length <= MAX_CATEGORIES) {
    const entries = levels.map((l, k) => ({ label: l.label, color: PALETTE[k % PALETTE.length] }));
    return { kind: 'categorical', entries, colors: at.map((k) => (k >= 0 ? entries[k].color : NO_VALUE)) };
  }
  const scale = colorScale(levels[0].value, levels[levels.length - 1].value);
  const step = (v) => viridis(Math.round(scale.t(v) * (COLOR_STEPS - 1)) / (COLOR_STEPS - 1));
  return { kind: 'continuous', scale, levels, colors: at.map((k) => (k >= 0 ? step(levels[k].value) : NO_VALUE)) };
}

// Member indices by colour, in the order colours first appear: Map colour -> [index].
export function groupByColor(colors) {
  const out = new Map();
  colors.forEach((c, k) => {
    if (!out.has(c)) out.set(c, []);
    out.get(c).push(k);
  });
  return out;
}

// The decimation step of the samples request that keeps about maxPoints rows of a member of
// `rows` rows (every >= 1).
export function samplesEvery(rows, maxPoints = 250) {
  return Math.max(1, Math.ceil(rows / maxPoints));
}

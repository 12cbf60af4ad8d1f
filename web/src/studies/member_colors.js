// The colour of each member in the overlay of paths, by the level of one varied axis: a few
// levels (<= 10) get the viewer's palette and a legend list, more get the continuous scale with a
// colour bar (by value for a scalar axis, by position in the list for a vector one). Pure.
import { PALETTE } from '../plots.js';
import { axisLevels, levelIndex } from './study_axes.js';
import { colorScale, NO_VALUE } from './color_scale.js';

export const MAX_CATEGORIES = 10;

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
  return { kind: 'continuous', scale, levels, colors: at.map((k) => (k >= 0 ? scale.color(levels[k].value) : NO_VALUE)) };
}

// The decimation step of the samples request that keeps about maxPoints rows of a member of
// `rows` rows (every >= 1).
export function samplesEvery(rows, maxPoints = 250) {
  return Math.max(1, Math.ceil(rows / maxPoints));
}

// What a study varies, as axes of its result views: a grid has one axis per entry (a vector
// parameter's spread columns "x0[0]", "x0[1]", ... together make one axis), a zip one axis for
// all its lists (they move together), random samples none. The levels of an axis are its
// distinct values over the members. Also which result views a study gets. Pure.
import { formatNumber } from '../channels.js';

const FIXED_COLUMNS = new Set(['member', 'run_id', 'status']);

// The varied columns that belong to parameter `param` (itself, or its spread elements).
export function columnsOf(param, varied) {
  return varied.map((v) => v.name).filter((n) => n === param || n.startsWith(`${param}[`));
}

// [{param, columns}] of a study (its vary and varied as the server returns them).
export function studyAxes(study) {
  const vary = (study && study.vary) || {};
  const varied = study.varied || [];
  if (Array.isArray(vary.grid)) return vary.grid.map((e) => ({ param: e.param, columns: columnsOf(e.param, varied) })).filter((a) => a.columns.length);
  if (Array.isArray(vary.zip) && vary.zip.length) return [{ param: vary.zip.map((e) => e.param).join(' + '), columns: varied.map((v) => v.name) }];
  return [];
}

// The summary figures of a members table: every column that is not fixed or varied.
export function figureColumns(columns, varied) {
  const v = new Set((varied || []).map((c) => c.name));
  return (columns || []).filter((c) => !FIXED_COLUMNS.has(c.name) && !v.has(c.name));
}

function keyOf(row, columns) {
  return columns.map((c) => row[c]).join('|');
}

// The distinct values of an axis over rows: [{key, label, value}] in display order. A scalar
// axis is sorted by value (value is the number); a vector axis keeps the order in which members
// first reach each value (the order of the study's list), value is its position.
export function axisLevels(rows, axis) {
  const seen = new Map();
  const byMember = [...rows].sort((a, b) => a.member - b.member);
  for (const r of byMember) {
    const key = keyOf(r, axis.columns);
    if (!seen.has(key)) seen.set(key, axis.columns.map((c) => r[c]));
  }
  const levels = [...seen].map(([key, vals]) => ({ key, vals }));
  const scalar = axis.columns.length === 1 && levels.every((l) => typeof l.vals[0] === 'number');
  if (scalar) levels.sort((a, b) => a.vals[0] - b.vals[0]);
  return levels.map((l, k) => ({
    key: l.key,
    label: l.vals.length === 1 ? formatNumber(l.vals[0]) : `[${l.vals.map((v) => formatNumber(v)).join(', ')}]`,
    value: scalar ? l.vals[0] : k,
  }));
}

// Index of each row's level on the axis (same order as rows); -1 for a row without one.
export function levelIndex(rows, axis, levels) {
  const at = new Map(levels.map((l, k) => [l.key, k]));
  return rows.map((r) => at.get(keyOf(r, axis.columns)) ?? -1);
}

// The result views a study gets: a heat map for two or more grid axes, a line for one axis,
// distributions when members are random samples or noise seeds, the overlay of paths when the
// system has one and the members kept samples.
export function resultViews(study, hasPath) {
  const axes = studyAxes(study);
  const out = [];
  if (axes.length >= 2) out.push('heatmap');
  if (axes.length === 1) out.push('line');
  if ((study.vary && study.vary.random) || Number(study.seeds) > 1) out.push('distribution');
  if (hasPath && study.keep !== 'summary') out.push('overlay');
  return out;
}

// An axis's label with its unit ("t_f [s]"), from the study's varied [{name, unit}]; a vector
// or zipped axis has its name alone.
export function axisTitle(axis, varied) {
  const v = axis.columns.length === 1 ? (varied || []).find((c) => c.name === axis.columns[0]) : null;
  return v && v.unit && v.unit !== '1' ? `${axis.param} [${v.unit}]` : axis.param;
}

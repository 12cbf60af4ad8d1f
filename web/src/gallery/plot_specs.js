// A catalogue entry's plots (the Plot specs of the gallery format) as plot_svg.js models, from a
// stored result: channel plots of a run or of a study's members, a summary figure against a
// varied parameter (one series per value of another), a heat map of a figure's reduce or of the
// fraction of members for which a condition holds. Pure: data in, models out.
import { PALETTE } from '../palette.js';
import { axisLevels, levelIndex, columnsOf } from '../studies/study_axes.js';
import { lineSeries } from '../studies/line_series.js';
import { quantile } from '../studies/stats.js';
import { colorScale, extent, viridis } from '../studies/color_scale.js';
import { heatmapModel } from '../plot_model.js';
import { formatNumber } from '../channels.js';

const DASHES = [null, [6, 3], [2, 3], [10, 3, 2, 3]];
const SYMBOL = { lt: '<', le: '≤', gt: '>', ge: '≥', eq: '=' };

export function plotKind(spec) {
  if (spec.heatmap !== undefined) return 'heatmap';
  if (spec.summary !== undefined) return 'summary';
  return 'channels';
}

// "v [m/s]"; no unit, or the dimensionless "1": the name alone.
export function withUnit(name, unit) {
  return unit && unit !== '1' ? `${name} [${unit}]` : name;
}

// The channels a run's or member's samples must be read with for the entry's channel plots.
export function channelsNeeded(plots) {
  const out = new Set(['t']);
  for (const p of plots) if (plotKind(p) === 'channels') [p.x, ...(p.y || [])].forEach((c) => out.add(c));
  return [...out];
}

// sources: [{name, columns: Map|{channel: number[]}}] (one for a run, one per member); units:
// {channel: unit}. One series per source and y channel; several sources get a colour each and a
// dash per channel, one source a colour per channel.
export function channelPlotModel(spec, sources, units = {}) {
  const ys = spec.y || [];
  const get = (cols, name) => (cols instanceof Map ? cols.get(name) : cols[name]);
  const series = [];
  const multi = sources.length > 1;
  sources.forEach((src, si) => {
    const x = get(src.columns, spec.x);
    if (!x) return;
    ys.forEach((ch, ci) => {
      const y = get(src.columns, ch);
      if (!y) return;
      series.push({
        name: multi ? (ys.length > 1 ? `${src.name} · ${ch}` : src.name) : ch,
        color: multi ? memberColor(si, sources.length) : PALETTE[ci % PALETTE.length],
        dash: multi ? DASHES[ci % DASHES.length] : null,
        x, y,
      });
    });
  });
  const shown = ys.filter((c) => series.some((s) => s.name === c || s.name.endsWith(` · ${c}`)) || sources.length > 1);
  const yUnits = [...new Set(shown.map((c) => units[c] || ''))];
  return {
    kind: 'line',
    title: spec.title,
    x: { label: withUnit(spec.x, units[spec.x]) },
    y: { label: withUnit(shown.join(', '), yUnits.length === 1 ? yUnits[0] : yUnits.join(', ')) },
    // a path in the plane (x against y, both lengths) keeps its shape
    equalAspect: spec.x !== 't' && ys.length === 1 && !!units[spec.x] && units[spec.x] === units[ys[0]],
    series,
  };
}

// "t_f = 2, start_angle_deg = 30" for a member row; a noise seed (a 16-digit number) is not a
// name a reader can use: seeded members are told apart by their member number instead.
export function memberName(row, varied) {
  const named = (varied || []).filter((v) => v.name !== 'seed');
  const parts = named.map((v) => `${v.name} = ${formatNumber(row[v.name])}`);
  if (named.length < (varied || []).length) parts.push(`member ${row.member}`);
  return parts.length ? parts.join(', ') : `member ${row.member}`;
}

// A member's colour: the palette for a few, viridis in member order for many.
export function memberColor(k, n) {
  return n <= PALETTE.length ? PALETTE[k % PALETTE.length] : viridis(n > 1 ? k / (n - 1) : 0);
}

// The axis of a varied parameter in a members table (a vector one spans its spread columns).
export function paramAxis(param, varied) {
  const cols = columnsOf(param, varied || []);
  return { param, columns: cols.length ? cols : [param] };
}

function unitOf(columns, name) {
  const c = (columns || []).find((col) => col.name === name);
  return c ? c.unit : '';
}

// Each member's summary figure against `over`, the median over members at the same value (noise
// seeds), one series per level of `group`.
export function summaryPlotModel(spec, rows, { columns = [], varied = [] } = {}) {
  const over = paramAxis(spec.over, varied);
  const groups = spec.group ? groupRows(rows, paramAxis(spec.group, varied)) : [{ label: '', rows }];
  const levels = axisLevels(rows, over);
  const vector = over.columns.length > 1;
  const series = groups.map((g, k) => {
    const s = lineSeries(g.rows, over, spec.summary);
    return { name: spec.group ? `${spec.group} = ${g.label}` : spec.summary, color: PALETTE[k % PALETTE.length], style: 'linepoints', x: vector ? s.levels.map((l) => levels.findIndex((m) => m.key === l.key)) : s.x, y: s.median };
  });
  return {
    kind: 'line',
    title: spec.title,
    x: { label: withUnit(spec.over, unitOf(columns, over.columns[0])), ticks: vector ? levels.map((l, k) => ({ v: k, label: l.label })) : undefined },
    y: { label: withUnit(spec.summary, unitOf(columns, spec.summary)), log: spansDecades(series.flatMap((s) => s.y)) },
    series,
  };
}

// Positive values over more than three decades (errors of 1e-12 .. 1e-3): a log axis shows them
// all, where a linear one shows the largest and a flat line at 0.
export function spansDecades(values) {
  const v = values.filter((x) => typeof x === 'number' && Number.isFinite(x));
  if (!v.length || v.some((x) => x <= 0)) return false;
  return Math.max(...v) / Math.min(...v) > 1e3;
}

function groupRows(rows, axis) {
  const levels = axisLevels(rows, axis);
  const at = levelIndex(rows, axis, levels);
  return levels.map((l, k) => ({ label: l.label, rows: rows.filter((_, i) => at[i] === k) }));
}

const REDUCE = {
  mean: (s) => s.reduce((a, b) => a + b, 0) / s.length,
  median: (s) => quantile(s, 0.5),
  min: (s) => s[0],
  max: (s) => s[s.length - 1],
};

// "|end_t - t_f| < 0.001" for a heat-map condition.
export function conditionText(c) {
  const op = Object.keys(SYMBOL).find((k) => k in c);
  let q = c.minus !== undefined ? `${c.of} - ${c.minus}` : c.of;
  if (c.abs) q = `|${q}|`;
  return `${q} ${SYMBOL[op] || '?'} ${typeof c[op] === 'number' ? formatNumber(c[op]) : c[op]}`;
}

// The cells of a heat-map spec: {xs, ys, nx, ny, values, counts}; a cell's value is the reduce
// of the figure over its members' finite values, or the fraction of its members for which the
// condition holds (holds(condition, row), claims.js); NaN for a cell without a value.
export function heatmapCellsOf(spec, rows, varied, holds) {
  const xAxis = paramAxis(spec.x, varied);
  const yAxis = paramAxis(spec.y, varied);
  const xs = axisLevels(rows, xAxis);
  const ys = axisLevels(rows, yAxis);
  const xi = levelIndex(rows, xAxis, xs);
  const yi = levelIndex(rows, yAxis, ys);
  const nx = xs.length;
  const buckets = Array.from({ length: nx * ys.length }, () => []);
  rows.forEach((r, k) => { if (xi[k] >= 0 && yi[k] >= 0) buckets[yi[k] * nx + xi[k]].push(r); });
  const condition = typeof spec.heatmap === 'object' && spec.heatmap !== null;
  const reduce = REDUCE[spec.reduce] || REDUCE.median;
  const values = Float64Array.from(buckets, (b) => {
    if (condition) return b.length ? b.filter((r) => holds(spec.heatmap, r)).length / b.length : NaN;
    const v = b.map((r) => r[spec.heatmap]).filter((x) => typeof x === 'number' && Number.isFinite(x)).sort((a, c) => a - c);
    return v.length ? reduce(v) : NaN;
  });
  return { xs, ys, nx, ny: ys.length, values, counts: buckets.map((b) => b.length) };
}

export function heatmapPlotModel(spec, rows, { columns = [], varied = [], holds }) {
  const hm = heatmapCellsOf(spec, rows, varied, holds);
  const condition = typeof spec.heatmap === 'object' && spec.heatmap !== null;
  const ext = extent(hm.values) || [0, 1];
  // a figure spanning more than two decades (an error of 1e-12 .. 1e-9 m) reads by log10
  const log = !condition && ext[0] > 0 && ext[1] / ext[0] > 100;
  const scale = condition ? colorScale(0, 1) : colorScale(ext[0], ext[1], { log });
  const what = condition ? `fraction with ${conditionText(spec.heatmap)}` : `${spec.reduce || 'median'} of ${withUnit(spec.heatmap, unitOf(columns, spec.heatmap))}`;
  return heatmapModel({
    title: spec.title,
    xLabel: withUnit(spec.x, unitOf(columns, spec.x)),
    yLabel: withUnit(spec.y, unitOf(columns, spec.y)),
    hm,
    scale,
    legendTitle: `${what}${log ? ' (log colour)' : ''}`,
    cellTitle: (i, j) => `${spec.x} = ${hm.xs[i].label}, ${spec.y} = ${hm.ys[j].label}: ${formatNumber(hm.values[j * hm.nx + i])} (${hm.counts[j * hm.nx + i]} members)`,
  });
}

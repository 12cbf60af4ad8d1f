// The data of a plot the viewer drew, as plot_svg.js's models: a uPlot chart (its data, series,
// axis labels, the x and y range on screen and the ticks it drew), a heat map's cells, the overlay
// of paths. The export writes exactly what is plotted (a run's plots are decimated for the
// screen: the export has the same points). Pure.
import { viridis } from './studies/color_scale.js';
import { barTicks } from './studies/color_legend.js';

const cssColor = (c, u, k) => (typeof c === 'function' ? c(u, k) : c) || '#1f2328';

// The ticks uPlot drew on axis k (its splits and their labels), or undefined before a draw.
function uplotTicks(u, k) {
  const a = u.axes && u.axes[k];
  if (!a || !Array.isArray(a._splits) || !Array.isArray(a._values)) return undefined;
  const out = [];
  a._splits.forEach((v, i) => {
    const label = a._values[i];
    if (label !== null && label !== undefined && label !== '') out.push({ v, label: String(label) });
  });
  return out.length ? out : undefined;
}

// u: a uPlot instance. opts: {title, xLabel?, yLabel?, styles?: ['line'|'step'|'bars'|...] per
// y series}. Hidden series are left out, as on screen.
export function modelFromUplot(u, { title = '', xLabel, yLabel, styles = [] } = {}) {
  const x = u.data[0] || [];
  const series = [];
  for (let k = 1; k < u.series.length; k++) {
    const s = u.series[k];
    if (s.show === false) continue;
    series.push({ name: String(s.label ?? `series ${k}`), color: cssColor(s.stroke, u, k), dash: Array.isArray(s.dash) && s.dash.length ? s.dash : null, style: styles[k - 1] || 'line', x, y: u.data[k] || [] });
  }
  const scale = (key) => (u.scales && u.scales[key]) || {};
  const yKey = (u.series[1] && u.series[1].scale) || 'y';
  return {
    kind: 'line',
    title,
    x: { label: xLabel ?? axisLabel(u, 0, u.series[0] && u.series[0].label), min: scale('x').min, max: scale('x').max, ticks: uplotTicks(u, 0) },
    y: { label: yLabel ?? axisLabel(u, 1, ''), min: scale(yKey).min, max: scale(yKey).max, ticks: uplotTicks(u, 1) },
    series,
  };
}

function axisLabel(u, k, fallback) {
  const a = u.axes && u.axes[k];
  return (a && a.label) || fallback || '';
}

// A colour bar's content for the SVG: viridis stops and the legend's ticks at [0, 1] positions.
export function colorLegend(scale, title) {
  return { title, stops: Array.from({ length: 9 }, (_, k) => viridis(k / 8)), ticks: barTicks(scale).map((t) => ({ t: scale.t(t.v), label: t.label })) };
}

// hm: heatmapCells(...) (or the gallery's reduce of a condition); scale: colorScale(...).
export function heatmapModel({ title, xLabel, yLabel, hm, scale, legendTitle, cellTitle }) {
  return {
    kind: 'heatmap',
    title,
    x: { label: xLabel, levels: hm.xs.map((l) => l.label) },
    y: { label: yLabel, levels: hm.ys.map((l) => l.label) },
    nx: hm.nx,
    ny: hm.ny,
    values: Array.from(hm.values),
    colors: Array.from(hm.values, (v) => scale.color(v)),
    legend: colorLegend(scale, legendTitle),
    cellTitle,
  };
}

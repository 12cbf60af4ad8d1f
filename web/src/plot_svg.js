// A plot written as SVG from its own data (for a paper, not a screenshot): axes with tick labels,
// axis labels with units, one path per series named by its legend entry, a heat map's cells as
// rects with the colour bar. The gallery draws its cards with it too, so what is downloaded is
// what is shown. Pure: a model in, a string out.
//
// Line model: {kind: 'line', title, x: Axis, y: Axis, series: [Series], equalAspect?}
//   Axis   = {label, min?, max?, ticks?: [{v, label}], log?}  (no min/max: the data's extent; log:
//            log10 scale, values <= 0 left out)
//   Series = {name, color, dash?: [on, off...], style?: 'line'|'linepoints'|'points'|'step'|'bars',
//             x: number[], y: number[]}                  (null or NaN breaks the line)
// Heat-map model: {kind: 'heatmap', title, x: {label, levels: [string]}, y: {label, levels},
//   nx, ny, values: number[] (cell (i, j) at j * nx + i), colors: [css], legend: {title, stops:
//   [css], ticks: [{t in [0, 1], label}]}, cellTitle?: (i, j) -> string}
import { niceTicks } from './studies/color_scale.js';
import { cellRect, labelStride } from './studies/heatmap_layout.js';
import { formatNumber } from './channels.js';

export const SVG_NS = 'http://www.w3.org/2000/svg';
const FONT = 'system-ui, -apple-system, Segoe UI, Roboto, sans-serif';
const INK = '#1f2328';
const GRID = '#e5e7eb';
// Legend rows drawn at most per column; every series still has its own named path.
const LEGEND_ROWS = 6;
// Average advance of a 12 px legend character, to shorten names to their column.
const CHAR_PX = 6.6;
// A line plot's side margins: the y tick labels and the axis label on the left.
const LEFT = 84;
const RIGHT = 16;

export function escapeXml(s) {
  return String(s).replace(/[<>&"']/g, (c) => ({ '<': '&lt;', '>': '&gt;', '&': '&amp;', '"': '&quot;', "'": '&apos;' })[c]);
}

// Pixel coordinates to 0.01 px: finer than any screen or print needs, and short.
const px = (v) => String(Math.round(v * 100) / 100);

function attrs(a) {
  return Object.entries(a).filter(([, v]) => v !== undefined && v !== null && v !== false)
    .map(([k, v]) => ` ${k}="${escapeXml(v)}"`).join('');
}

function tag(name, a, inner) {
  return inner === undefined ? `<${name}${attrs(a)}/>` : `<${name}${attrs(a)}>${inner}</${name}>`;
}

function text(x, y, s, a = {}) {
  return tag('text', { x: px(x), y: px(y), ...a }, escapeXml(s));
}

function svgRoot(width, height, title, body) {
  return `<svg xmlns="${SVG_NS}" width="${width}" height="${height}" viewBox="0 0 ${width} ${height}" font-family="${FONT}" font-size="12" fill="${INK}">`
    + `${tag('title', {}, escapeXml(title || 'plot'))}${tag('rect', { width, height, fill: '#fff' })}${body}</svg>`;
}

export function plotSvg(model, size) {
  return model.kind === 'heatmap' ? heatmapSvg(model, size) : lineSvg(model, size);
}

// The [min, max] an axis shows: its own, else the finite data's, widened when empty or flat.
export function axisRange(axis, values) {
  let lo = Number.isFinite(axis.min) ? axis.min : Infinity;
  let hi = Number.isFinite(axis.max) ? axis.max : -Infinity;
  if (!Number.isFinite(axis.min) || !Number.isFinite(axis.max)) {
    let dlo = Infinity;
    let dhi = -Infinity;
    for (const list of values) {
      for (const v of list) {
        if (v === null || !Number.isFinite(v)) continue;
        if (v < dlo) dlo = v;
        if (v > dhi) dhi = v;
      }
    }
    if (!Number.isFinite(axis.min)) lo = dlo;
    if (!Number.isFinite(axis.max)) hi = dhi;
  }
  if (!(lo <= hi)) return [0, 1];
  if (lo === hi) {
    const pad = Math.abs(lo) * 0.1 || 1;
    return [lo - pad, hi + pad];
  }
  return [lo, hi];
}

// Widens one of the ranges so a unit is as long on x as on y (a path in the plane).
export function equalAspect(xr, yr, width, height) {
  const sx = (xr[1] - xr[0]) / width;
  const sy = (yr[1] - yr[0]) / height;
  const grow = (r, s, n) => {
    const mid = (r[0] + r[1]) / 2;
    return [mid - (s * n) / 2, mid + (s * n) / 2];
  };
  return sx > sy ? [xr, grow(yr, sx, height)] : [grow(xr, sy, width), yr];
}

function ticksOf(axis, [lo, hi]) {
  const eps = (hi - lo) * 1e-9;
  const given = axis.ticks && axis.ticks.length ? axis.ticks : niceTicks(lo, hi, 6).map((v) => ({ v, label: formatNumber(v) }));
  return given.filter((t) => t.v >= lo - eps && t.v <= hi + eps);
}

// Which legend entries fit under a plot `width` wide: one or two columns of at most LEGEND_ROWS,
// names shortened to their column, the rest counted on a last line.
export function legendLayout(series, width) {
  const named = series.filter((s) => s.name);
  const cols = width >= 520 && named.length > LEGEND_ROWS ? 2 : 1;
  const room = cols * LEGEND_ROWS;
  const shown = named.length > room ? named.slice(0, room - 1) : named;
  const colWidth = width / cols;
  const chars = Math.max(8, Math.floor((colWidth - 30) / CHAR_PX));
  const entries = shown.map((s) => ({ s, label: s.name.length > chars ? `${s.name.slice(0, chars - 1)}…` : s.name }));
  const more = named.length - shown.length;
  const rows = Math.ceil((entries.length + (more ? 1 : 0)) / cols);
  return { entries, more, rows, cols, colWidth };
}

// The scale of an axis: range [lo, hi] (value space) and the map of a value to [0, 1]; a log axis
// maps log10 and drops values <= 0. pad: a range read off the data gets 5 % each side (a point on
// the frame's edge would hide in it).
function axisScale(axis, values, pad) {
  const log = !!axis.log;
  const own = (v) => (log ? Math.log10(v) : v);
  const data = log ? values.map((l) => Array.from(l, (v) => (v > 0 ? Math.log10(v) : NaN))) : values;
  let [lo, hi] = axisRange({ min: Number.isFinite(axis.min) ? own(axis.min) : undefined, max: Number.isFinite(axis.max) ? own(axis.max) : undefined }, data);
  if (pad && !Number.isFinite(axis.min) && !Number.isFinite(axis.max)) {
    const d = (hi - lo) * 0.05;
    [lo, hi] = [lo - d, hi + d];
  }
  return { log, lo, hi, t: (v) => ((log ? (v > 0 ? Math.log10(v) : NaN) : v) - lo) / (hi - lo) };
}

function logTicks(lo, hi) {
  let exps = [];
  for (let e = Math.ceil(lo - 1e-9); e <= hi + 1e-9; e++) exps.push(e);
  // many decades: every second or third power of ten
  const step = Math.ceil(exps.length / 7);
  exps = exps.filter((e) => e % step === 0);
  const vals = exps.length >= 2 ? exps : niceTicks(lo, hi, 4);
  return vals.map((e) => ({ v: e, label: formatNumber(10 ** e, 3) }));
}

export function lineSvg(model, { width = 720, height, plotHeight = 300, id } = {}) {
  const series = model.series || [];
  const legend = legendLayout(series, width - LEFT - RIGHT);
  const legendH = legend.rows * 16;
  const m = { left: LEFT, right: RIGHT, top: model.title ? 30 : 12, bottom: 48 + (legendH ? legendH + 8 : 0) };
  const total = height ?? m.top + plotHeight + m.bottom;
  const box = { left: m.left, top: m.top, width: Math.max(40, width - m.left - m.right), height: Math.max(40, total - m.top - m.bottom) };
  let xs = axisScale(model.x || {}, series.map((s) => s.x), false);
  let ys = axisScale(model.y || {}, series.map((s) => s.y), true);
  if (model.equalAspect && !xs.log && !ys.log) {
    const [xr, yr] = equalAspect([xs.lo, xs.hi], [ys.lo, ys.hi], box.width, box.height);
    xs = { ...xs, lo: xr[0], hi: xr[1], t: (v) => (v - xr[0]) / (xr[1] - xr[0]) };
    ys = { ...ys, lo: yr[0], hi: yr[1], t: (v) => (v - yr[0]) / (yr[1] - yr[0]) };
  }
  const X = (v) => box.left + xs.t(v) * box.width;
  const Y = (v) => box.top + box.height - ys.t(v) * box.height;
  // ids are document-wide once SVGs sit inline in a page: the caller names each plot
  const clip = `${id || `p${Math.abs(hashString(model.title || ''))}`}-clip`;
  const parts = [
    model.title ? text(box.left, 19, model.title, { 'font-size': 14, 'font-weight': 600 }) : '',
    tag('defs', {}, tag('clipPath', { id: clip }, tag('rect', { x: box.left, y: box.top, width: px(box.width), height: px(box.height) }))),
    axesSvg(model, box, xs, ys),
    // the mapping back from pixels to values (log axes: of log10 of the values)
    tag('g', {
      class: 'plot-area', 'clip-path': `url(#${clip})`,
      'data-x-min': xs.lo, 'data-x-max': xs.hi, 'data-y-min': ys.lo, 'data-y-max': ys.hi,
      'data-x-log': xs.log ? 'true' : null, 'data-y-log': ys.log ? 'true' : null,
      'data-left': box.left, 'data-top': box.top, 'data-width': box.width, 'data-height': box.height,
    }, series.map((s) => seriesSvg(s, X, Y, ys)).join('')),
    legendSvg(legend, box.left, box.top + box.height + 48),
  ];
  return svgRoot(width, total, model.title, parts.join(''));
}

function hashString(s) {
  let h = 0;
  for (let k = 0; k < s.length; k++) h = (h * 31 + s.charCodeAt(k)) | 0;
  return h;
}

// Tick positions in the scale's own space (log10 for a log axis) with their labels.
function scaleTicks(axis, sc) {
  if (sc.log) return logTicks(sc.lo, sc.hi);
  return ticksOf(axis, [sc.lo, sc.hi]);
}

function axesSvg(model, box, xs, ys) {
  const bottom = box.top + box.height;
  const at = (sc, v) => (v - sc.lo) / (sc.hi - sc.lo);
  const out = [tag('rect', { x: box.left, y: box.top, width: px(box.width), height: px(box.height), fill: 'none', stroke: '#9ca3af' })];
  for (const t of scaleTicks(model.x || {}, xs)) {
    const x = box.left + at(xs, t.v) * box.width;
    out.push(tag('line', { x1: px(x), x2: px(x), y1: box.top, y2: px(bottom), stroke: GRID }),
      tag('line', { x1: px(x), x2: px(x), y1: px(bottom), y2: px(bottom + 4), stroke: INK }),
      text(x, bottom + 17, t.label, { 'text-anchor': 'middle', class: 'tick-x' }));
  }
  for (const t of scaleTicks(model.y || {}, ys)) {
    const y = bottom - at(ys, t.v) * box.height;
    out.push(tag('line', { x1: box.left, x2: px(box.left + box.width), y1: px(y), y2: px(y), stroke: GRID }),
      tag('line', { x1: box.left - 4, x2: box.left, y1: px(y), y2: px(y), stroke: INK }),
      text(box.left - 7, y + 4, t.label, { 'text-anchor': 'end', class: 'tick-y' }));
  }
  const xl = (model.x && model.x.label) || '';
  const yl = (model.y && model.y.label) || '';
  if (xl) out.push(text(box.left + box.width / 2, bottom + 36, xl, { 'text-anchor': 'middle', class: 'axis-label-x' }));
  if (yl) out.push(text(0, 0, yl, { 'text-anchor': 'middle', class: 'axis-label-y', transform: `translate(16 ${px(box.top + box.height / 2)}) rotate(-90)` }));
  return out.join('');
}

// "M x y L x y ..." over the finite points; a gap (null, NaN) starts a new piece.
export function pathData(xs, ys, X, Y) {
  let d = '';
  let pen = false;
  const n = Math.min(xs.length, ys.length);
  for (let k = 0; k < n; k++) {
    const x = xs[k];
    const y = ys[k];
    // a gap, or a value a log axis cannot show (<= 0)
    const sx = x === null ? NaN : X(x);
    const sy = y === null ? NaN : Y(y);
    if (!Number.isFinite(sx) || !Number.isFinite(sy)) { pen = false; continue; }
    d += `${pen ? 'L' : 'M'}${px(sx)} ${px(sy)}`;
    pen = true;
  }
  return d;
}

function stepData(xs, ys, X, Y) {
  let d = '';
  for (let k = 0; k < Math.min(xs.length, ys.length); k++) {
    const sx = X(xs[k]);
    const sy = Y(ys[k]);
    if (!Number.isFinite(sx) || !Number.isFinite(sy)) continue;
    d += d ? `H${px(sx)}V${px(sy)}` : `M${px(sx)} ${px(sy)}`;
  }
  return d;
}

function seriesSvg(s, X, Y, ys) {
  const style = s.style || 'line';
  const base = { class: 'series', 'data-series': s.name || '', 'data-style': style };
  const named = s.name ? tag('title', {}, escapeXml(s.name)) : '';
  if (style === 'bars') return tag('g', { ...base, fill: s.color, 'fill-opacity': 0.6, stroke: s.color }, named + barsSvg(s, X, Y, ys));
  const parts = [];
  if (style !== 'points') {
    const d = style === 'step' ? stepData(s.x, s.y, X, Y) : pathData(s.x, s.y, X, Y);
    parts.push(tag('path', { ...base, d, fill: 'none', stroke: s.color, 'stroke-width': 1.5, 'stroke-dasharray': s.dash && s.dash.length ? s.dash.join(' ') : null, 'stroke-linejoin': 'round' }, named));
  }
  if (style === 'points' || style === 'linepoints') {
    const dots = [];
    for (let k = 0; k < Math.min(s.x.length, s.y.length); k++) {
      const cx = s.x[k] === null ? NaN : X(s.x[k]);
      const cy = s.y[k] === null ? NaN : Y(s.y[k]);
      if (Number.isFinite(cx) && Number.isFinite(cy)) dots.push(tag('circle', { cx: px(cx), cy: px(cy), r: 3 }));
    }
    parts.push(tag('g', { ...base, class: 'series-points', fill: s.color }, named + dots.join('')));
  }
  return parts.join('');
}

// One bar per x, as wide as the spacing of the x values (a histogram's bins), from 0 (or the
// bottom of the range) to y.
function barsSvg(s, X, Y, ys) {
  const n = Math.min(s.x.length, s.y.length);
  const step = n > 1 ? Math.abs(X(s.x[1]) - X(s.x[0])) : 20;
  const y0 = ys.log ? Y(10 ** ys.lo) : Y(Math.max(ys.lo, Math.min(ys.hi, 0)));
  const out = [];
  for (let k = 0; k < n; k++) {
    if (!Number.isFinite(s.x[k]) || !Number.isFinite(s.y[k])) continue;
    const y = Y(s.y[k]);
    out.push(tag('rect', { x: px(X(s.x[k]) - step / 2 + 0.5), y: px(Math.min(y, y0)), width: px(Math.max(1, step - 1)), height: px(Math.abs(y0 - y)) }));
  }
  return out.join('');
}

function legendSvg(legend, left, top) {
  const { entries, more, rows, colWidth } = legend;
  if (!entries.length) return '';
  const spot = (k) => [left + Math.floor(k / rows) * colWidth, top + (k % rows) * 16];
  const out = entries.map(({ s, label }, k) => {
    const [x, y] = spot(k);
    return tag('g', { class: 'legend-entry' },
      tag('line', { x1: px(x), x2: px(x + 18), y1: px(y - 4), y2: px(y - 4), stroke: s.color, 'stroke-width': 2, 'stroke-dasharray': s.dash && s.dash.length ? s.dash.join(' ') : null })
      + text(x + 24, y, label) + (label !== s.name ? tag('title', {}, escapeXml(s.name)) : ''));
  });
  if (more) {
    const [x, y] = spot(entries.length);
    out.push(text(x + 24, y, `… and ${more} more`, { fill: '#6b7280' }));
  }
  return tag('g', { class: 'legend' }, out.join(''));
}

export function heatmapSvg(model, { width = 720, height = 460, id } = {}) {
  const m = { left: 96, right: 16, top: model.title ? 30 : 12, bottom: 104 };
  const box = { left: m.left, top: m.top, width: Math.max(40, width - m.left - m.right), height: Math.max(40, height - m.top - m.bottom) };
  const { nx, ny } = model;
  const cells = [];
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      const r = cellRect(nx, ny, box, i, j);
      const k = j * nx + i;
      const tip = model.cellTitle ? model.cellTitle(i, j) : `${model.x.levels[i]}, ${model.y.levels[j]}: ${formatNumber(model.values[k])}`;
      // cells grown by a hair overlap their neighbours: no white seams when rasterized
      cells.push(tag('rect', { x: px(r.x), y: px(r.y), width: px(r.w + 0.3), height: px(r.h + 0.3), fill: model.colors[k], 'data-i': i, 'data-j': j, 'data-value': Number.isFinite(model.values[k]) ? model.values[k] : '' }, tag('title', {}, escapeXml(tip))));
    }
  }
  const parts = [
    model.title ? text(box.left, 19, model.title, { 'font-size': 14, 'font-weight': 600 }) : '',
    tag('g', { class: 'cells', 'data-nx': nx, 'data-ny': ny }, cells.join('')),
    heatmapLabels(model, box),
    colorBarSvg(model.legend, box.left, box.top + box.height + 56, Math.min(box.width, 360), `${id || `p${Math.abs(hashString(model.title || ''))}`}-ramp`),
  ];
  return svgRoot(width, height, model.title, parts.join(''));
}

function heatmapLabels(model, box) {
  const { nx, ny } = model;
  const out = [];
  const bottom = box.top + box.height;
  for (let i = 0; i < nx; i += labelStride(nx, box.width, 56)) {
    const r = cellRect(nx, ny, box, i, 0);
    out.push(text(r.x + r.w / 2, bottom + 16, model.x.levels[i], { 'text-anchor': 'middle', class: 'tick-x' }));
  }
  for (let j = 0; j < ny; j += labelStride(ny, box.height, 16)) {
    const r = cellRect(nx, ny, box, 0, j);
    out.push(text(box.left - 6, r.y + r.h / 2 + 4, model.y.levels[j], { 'text-anchor': 'end', class: 'tick-y' }));
  }
  out.push(text(box.left + box.width / 2, bottom + 34, model.x.label, { 'text-anchor': 'middle', class: 'axis-label-x' }),
    text(0, 0, model.y.label, { 'text-anchor': 'middle', class: 'axis-label-y', transform: `translate(16 ${px(box.top + box.height / 2)}) rotate(-90)` }));
  return out.join('');
}

function colorBarSvg(legend, left, top, width, id) {
  if (!legend) return '';
  const stops = legend.stops.map((c, k) => tag('stop', { offset: `${((k / (legend.stops.length - 1)) * 100).toFixed(1)}%`, 'stop-color': c })).join('');
  const ticks = (legend.ticks || []).map((t) => text(left + t.t * width, top + 26, t.label, { 'text-anchor': 'middle', 'font-size': 11 }));
  return tag('g', { class: 'color-bar' },
    tag('defs', {}, tag('linearGradient', { id }, stops))
    + text(left, top - 6, legend.title || '', { 'font-size': 11 })
    + tag('rect', { x: left, y: top, width: px(width), height: 12, fill: `url(#${id})`, stroke: GRID })
    + ticks.join(''));
}

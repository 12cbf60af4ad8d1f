// Every member's path in the plane (the unicycle's x-y, the arm's end effector, the ball's
// centre), like the papers' multi-start figures, coloured by one varied parameter with a legend.
// Each member's samples are read decimated to about MAX_POINTS rows (member_colors.js).
import { WorldCanvas, drawGrid } from '../views/canvas.js';
import { fitTransform, padBounds } from '../transforms.js';
import { studiesApi } from './studies_api.js';
import { memberColors, samplesEvery, groupByColor } from './member_colors.js';
import { mapPool } from './fetch_pool.js';
import { colorBar, swatchList } from './color_legend.js';
import { picker } from './figure_picker.js';
import { exportButtons } from '../plot_export.js';
import { api } from '../api.js';
import { measure } from '../perf.js';
import { h, fill } from '../dom.js';

const FETCHES_IN_FLIGHT = 6;
const PARTIAL_MS = 500;
// Rows read per member: enough for the curves of a path across a canvas a few hundred pixels
// wide; 1 000 such paths, in opaque 1-px strokes, draw several times faster than at 250 rows,
// 1.2 px and alpha 0.85 (BENCHMARKS.md, Studies viewer).
const MAX_POINTS = 120;

// [t, x, y] rows of a samples document -> {xs, ys} (Float64Array; null on the wire -> NaN).
function pathOf(doc) {
  const rows = (doc && doc.rows) || [];
  const xs = new Float64Array(rows.length);
  const ys = new Float64Array(rows.length);
  rows.forEach((r, k) => {
    xs[k] = r[1] ?? NaN;
    ys[k] = r[2] ?? NaN;
  });
  return { xs, ys };
}

export class OverlayView {
  // axes: what a member can be coloured by ([{param, columns}]); channels: the [x, y] path.
  constructor(container, { axes, channels, units, prefix = 'study' }) {
    this.axes = axes;
    this.prefix = prefix;
    this.channels = channels;
    this.units = units || 'm';
    this.by = 0;
    this.legend = h('div', { class: 'view-legend' });
    this.status = h('p', { class: 'small muted', 'aria-live': 'polite' });
    this.el = h('section', { class: 'card study-view', 'data-view': 'overlay', 'aria-label': 'Paths of every member' },
      h('h3', {}, h('span', { text: `Paths (${channels.join(', ')})` }), exportButtons(() => this.exported(), 'the paths')),
      h('div', { class: 'view-controls' }, axes.length ? picker('Colour by', axes.map((a, k) => ({ value: String(k), text: a.param })), '0', (v) => { this.by = Number(v); this.draw(); }, 'overlay-by') : null));
    container.append(this.el);
    this.cv = new WorldCanvas(this.el, { label: 'Paths of every member of the study', aspect: 1.6 });
    this.cv.canvas.dataset.testid = 'overlay-canvas';
    this.cv.onResize = () => this.draw();
    this.el.append(this.legend, this.status);
  }

  async setRows(rows) {
    this.rows = rows.filter((r) => r.run_id && (r.status === 'succeeded' || r.status === 'failed'));
    const seq = (this.seq = (this.seq || 0) + 1);
    if (!this.rows.length) {
      this.status.textContent = 'No finished members yet.';
      return;
    }
    const t0 = performance.now();
    const first = await api.run(this.rows[0].run_id);
    const every = samplesEvery(Number(first.samples) || 1, MAX_POINTS);
    this.status.textContent = `Reading ${this.rows.length} paths…`;
    // One request per member: paths are drawn as they arrive (at most every PARTIAL_MS), so a
    // large study shows its shape long before the last path is read.
    this.paths = new Array(this.rows.length).fill(null);
    this.complete = false;
    this.drawnOnce = false;
    const docs = await mapPool(this.rows, FETCHES_IN_FLIGHT, (r) => (seq === this.seq ? studiesApi.path(r.run_id, this.channels, every) : null), (k, d) => {
      if (seq !== this.seq) return;
      if (d && !d.error) this.paths[k] = pathOf(d);
      if (this.partial) return;
      // the first arrival draws at the next frame, later ones at most every PARTIAL_MS
      const wait = this.drawnOnce ? PARTIAL_MS : 0;
      this.drawnOnce = true;
      this.partial = setTimeout(() => { this.partial = null; if (!this.complete) this.draw(); }, wait);
    });
    if (seq !== this.seq) return;
    clearTimeout(this.partial);
    this.partial = null;
    this.complete = true;
    measure('rollout:study-overlay-fetch', t0);
    const failed = docs.filter((d) => !d || d.error).length;
    this.status.textContent = `${this.paths.length - failed} paths, ${every === 1 ? 'every sample' : `one sample in ${every}`}${failed ? `; ${failed} could not be read` : ''}.`;
    this.draw();
  }

  draw() {
    if (!this.paths) return;
    const t0 = performance.now();
    const axis = this.axes[this.by];
    const colors = axis ? memberColors(this.rows, axis) : { kind: 'none', colors: this.rows.map(() => '#1c7ed6') };
    const b = { xmin: Infinity, xmax: -Infinity, ymin: Infinity, ymax: -Infinity };
    for (const p of this.paths) {
      if (!p) continue;
      for (let k = 0; k < p.xs.length; k++) {
        const x = p.xs[k], y = p.ys[k];
        if (!(Number.isFinite(x) && Number.isFinite(y))) continue;
        if (x < b.xmin) b.xmin = x;
        if (x > b.xmax) b.xmax = x;
        if (y < b.ymin) b.ymin = y;
        if (y > b.ymax) b.ymax = y;
      }
    }
    const { width, height } = this.cv;
    const T = fitTransform(padBounds(b, 0.06), width, height, 10);
    const ctx = this.cv.begin();
    ctx.fillStyle = '#f8f9fa';
    ctx.fillRect(0, 0, width, height);
    drawGrid(ctx, T, width, height);
    ctx.lineWidth = 1;
    ctx.globalAlpha = 1;
    // screen = (a + scale x, b - scale y): the transform inlined, no array per point
    const [a, c] = T.toScreen(0, 0);
    const s = T.scale;
    for (const [color, members] of groupByColor(colors.colors)) {
      ctx.strokeStyle = color;
      ctx.fillStyle = color;
      ctx.beginPath();
      for (const m of members) {
        const p = this.paths[m];
        if (!p) continue;
        const { xs, ys } = p;
        let pen = false;
        for (let k = 0; k < xs.length; k++) {
          const x = xs[k], y = ys[k];
          if (!(Number.isFinite(x) && Number.isFinite(y))) { pen = false; continue; }
          if (pen) ctx.lineTo(a + s * x, c - s * y); else ctx.moveTo(a + s * x, c - s * y);
          pen = true;
        }
      }
      ctx.stroke();
      // the start of each path, where a multi-start figure's eye begins
      for (const m of members) {
        const p = this.paths[m];
        if (p && p.xs.length) ctx.fillRect(a + s * p.xs[0] - 2, c - s * p.ys[0] - 2, 4, 4);
      }
    }
    ctx.globalAlpha = 1;
    this.colors = colors;
    if (colors.kind === 'categorical') fill(this.legend, swatchList(colors.entries, axis.param));
    else if (colors.kind === 'continuous') fill(this.legend, colorBar(colors.scale, axis.columns.length > 1 ? `${axis.param} (position in its list)` : axis.param));
    else fill(this.legend);
    this.el.dataset.paths = String(this.paths.filter(Boolean).length);
    if (this.complete) this.el.dataset.drawn = 'true';
    measure('rollout:study-overlay-draw', t0);
  }

  // Every member's path as drawn (same rows, same colours), equal units on both axes.
  exported() {
    const axis = this.axes[this.by];
    const [cx, cy] = this.channels;
    const series = [];
    (this.paths || []).forEach((p, k) => {
      if (!p) return;
      const row = this.rows[k];
      const name = axis ? `${axis.param} = ${axis.columns.map((c) => row[c]).join(', ')} (member ${row.member})` : `member ${row.member}`;
      series.push({ name, color: this.colors ? this.colors.colors[k] : '#1c7ed6', x: p.xs, y: p.ys });
    });
    const title = `Paths (${cx}, ${cy}) of ${series.length} members`;
    return { model: { kind: 'line', title, x: { label: `${cx} [${this.units}]` }, y: { label: `${cy} [${this.units}]` }, equalAspect: true, series }, prefix: this.prefix, title: `paths ${cx} ${cy}` };
  }

  destroy() {
    this.seq = -1;
    clearTimeout(this.partial);
    this.cv.destroy();
  }
}

// The heat map of a grid study (heatmap_layout.js): two grid axes, cells coloured by the median
// of the chosen summary figure over the members in each, the colour bar with the figure's unit,
// and the value of the cell under the pointer.
import { WorldCanvas } from '../views/canvas.js';
import { heatmapCells, cellRect, cellAt, labelStride } from './heatmap_layout.js';
import { colorScale, extent } from './color_scale.js';
import { colorBar } from './color_legend.js';
import { picker, figureTitle } from './figure_picker.js';
import { axisTitle } from './study_axes.js';
import { exportButtons } from '../plot_export.js';
import { heatmapModel } from '../plot_model.js';
import { formatNumber } from '../channels.js';
import { measure } from '../perf.js';
import { h, fill } from '../dom.js';

const MARGIN = { left: 96, right: 12, top: 12, bottom: 44 };

export class HeatmapView {
  constructor(container, { axes, figures, prefix = 'study', varied = [] }) {
    this.axes = axes;
    this.prefix = prefix;
    this.varied = varied;
    this.figures = figures;
    this.x = 0;
    this.y = 1;
    this.figure = figures[0] && figures[0].name;
    this.controls = h('div', { class: 'view-controls' });
    this.legend = h('div', { class: 'view-legend' });
    this.readout = h('p', { class: 'small muted hm-readout', 'aria-live': 'polite', text: 'Point at a cell for its value.' });
    this.el = h('section', { class: 'card study-view', 'data-view': 'heatmap', 'aria-label': 'Heat map' }, h('h3', {}, h('span', { text: 'Heat map' }), exportButtons(() => this.exported(), 'the heat map')), this.controls);
    container.append(this.el);
    this.cv = new WorldCanvas(this.el, { label: 'Heat map of a summary figure over two varied parameters', aspect: 1.6 });
    this.cv.canvas.dataset.testid = 'heatmap-canvas';
    this.cv.onResize = () => this.draw();
    this.el.append(this.legend, this.readout);
    this.cv.canvas.addEventListener('mousemove', (ev) => this.hover(ev));
    this.buildControls();
  }

  buildControls() {
    // a figure spanning decades (an arrival error of 1e-12 .. 1e-9 m) reads better by log10
    const log = h('input', { type: 'checkbox', 'data-testid': 'heatmap-log' });
    log.addEventListener('change', () => { this.log = log.checked; this.draw(); });
    this.logInput = log;
    this.logBox = h('label', { class: 'view-picker inline' }, log, ' log colour');
    const axisOpts = this.axes.map((a, k) => ({ value: String(k), text: a.param }));
    fill(this.controls,
      picker('Colour by', this.figures.map((f) => ({ value: f.name, text: figureTitle(f) })), this.figure, (v) => { this.figure = v; this.draw(); }, 'heatmap-figure'),
      picker('x axis', axisOpts, String(this.x), (v) => { this.x = Number(v); this.draw(); }, 'heatmap-x'),
      picker('y axis', axisOpts, String(this.y), (v) => { this.y = Number(v); this.draw(); }, 'heatmap-y'),
      this.logBox);
  }

  setRows(rows) {
    this.rows = rows;
    this.draw();
  }

  draw() {
    if (!this.rows || !this.figure) return;
    const t0 = performance.now();
    const hm = (this.hm = heatmapCells(this.rows, this.axes[this.x], this.axes[this.y], this.figure));
    const ext = extent(hm.values) || [0, 1];
    // log only when every cell is > 0; otherwise the checkbox is off and disabled
    const canLog = ext[0] > 0;
    this.logInput.disabled = !canLog;
    const scale = (this.scale = colorScale(ext[0], ext[1], { log: canLog && !!this.log }));
    const { width, height } = this.cv;
    const box = (this.box = { left: MARGIN.left, top: MARGIN.top, width: Math.max(10, width - MARGIN.left - MARGIN.right), height: Math.max(10, height - MARGIN.top - MARGIN.bottom) });
    const ctx = this.cv.begin();
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, width, height);
    for (let j = 0; j < hm.ny; j++) {
      for (let i = 0; i < hm.nx; i++) {
        const r = cellRect(hm.nx, hm.ny, box, i, j);
        ctx.fillStyle = scale.color(hm.values[j * hm.nx + i]);
        // whole-pixel edges (each cell grown to cover its fractional border) leave no
        // antialiased seams between cells
        const x0 = Math.floor(r.x), y0 = Math.floor(r.y);
        ctx.fillRect(x0, y0, Math.ceil(r.x + r.w) - x0, Math.ceil(r.y + r.h) - y0);
      }
    }
    this.labels(ctx, hm, box);
    const fig = this.figures.find((f) => f.name === this.figure);
    fill(this.legend, colorBar(scale, figureTitle(fig)));
    this.el.dataset.cells = `${hm.nx}x${hm.ny}`;
    // where the cells are, in CSS pixels, so a test can read a cell's colour off the raster
    this.cv.canvas.dataset.box = JSON.stringify(box);
    this.el.dataset.drawn = 'true';
    measure('rollout:study-heatmap', t0);
  }

  labels(ctx, hm, box) {
    ctx.save();
    ctx.fillStyle = '#333';
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    const sx = labelStride(hm.nx, box.width, 56);
    for (let i = 0; i < hm.nx; i += sx) {
      const r = cellRect(hm.nx, hm.ny, box, i, 0);
      ctx.fillText(hm.xs[i].label, r.x + r.w / 2, box.top + box.height + 4);
    }
    ctx.fillText(this.axes[this.x].param, box.left + box.width / 2, box.top + box.height + 22);
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    const sy = labelStride(hm.ny, box.height, 16);
    for (let j = 0; j < hm.ny; j += sy) {
      const r = cellRect(hm.nx, hm.ny, box, 0, j);
      ctx.fillText(hm.ys[j].label, box.left - 6, r.y + r.h / 2);
    }
    ctx.translate(12, box.top + box.height / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = 'center';
    ctx.fillText(this.axes[this.y].param, 0, 0);
    ctx.restore();
  }

  // The heat map as drawn (figure, axes, colour scale), for the download.
  exported() {
    const fig = figureTitle(this.figures.find((f) => f.name === this.figure));
    const [xa, ya] = [this.axes[this.x], this.axes[this.y]];
    const title = `Median ${fig} over ${xa.param} and ${ya.param}`;
    return {
      model: heatmapModel({ title, xLabel: axisTitle(xa, this.varied), yLabel: axisTitle(ya, this.varied), hm: this.hm, scale: this.scale, legendTitle: `median ${fig}${this.scale.log ? ' (log colour)' : ''}` }),
      prefix: this.prefix,
      title,
    };
  }

  hover(ev) {
    if (!this.hm) return;
    const rect = this.cv.canvas.getBoundingClientRect();
    const c = cellAt(this.hm.nx, this.hm.ny, this.box, ev.clientX - rect.left, ev.clientY - rect.top);
    if (!c) return;
    const k = c.j * this.hm.nx + c.i;
    this.readout.textContent = `${this.axes[this.x].param} = ${this.hm.xs[c.i].label}, ${this.axes[this.y].param} = ${this.hm.ys[c.j].label}: ${this.figure} = ${formatNumber(this.hm.values[k])} (median of ${this.hm.counts[k]} member${this.hm.counts[k] === 1 ? '' : 's'})`;
  }

  destroy() {
    this.cv.destroy();
  }
}

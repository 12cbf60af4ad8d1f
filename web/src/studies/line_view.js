// One varied parameter: a summary figure against it (line_series.js), the median over the noise
// seeds with their min and max, like the papers' single-parameter figures.
import { UplotBox } from './uplot_box.js';
import { lineSeries } from './line_series.js';
import { picker, figureTitle } from './figure_picker.js';
import { axisTitle } from './study_axes.js';
import { formatNumber } from '../channels.js';
import { measure } from '../perf.js';
import { h, fill } from '../dom.js';

export class LineView {
  constructor(container, { axis, figures, seeds, prefix = 'study', varied = [] }) {
    this.axis = axis;
    this.prefix = prefix;
    this.xTitle = axisTitle(axis, varied);
    this.figures = figures;
    this.seeds = seeds;
    this.figure = figures[0] && figures[0].name;
    this.chart = h('div', { class: 'chart' });
    this.el = h('section', { class: 'card study-view', 'data-view': 'line', 'aria-label': 'Line' }, h('h3', { text: `Summary figure against ${axis.param}` }),
      h('div', { class: 'view-controls' }, picker('Figure', figures.map((f) => ({ value: f.name, text: figureTitle(f) })), this.figure, (v) => { this.figure = v; this.draw(); }, 'line-figure')),
      this.chart);
    container.append(this.el);
  }

  setRows(rows) {
    this.rows = rows;
    this.draw();
  }

  draw() {
    if (!this.rows || !this.figure) return;
    const t0 = performance.now();
    const s = lineSeries(this.rows, this.axis, this.figure);
    const vector = this.axis.columns.length > 1;
    const fig = figureTitle(this.figures.find((f) => f.name === this.figure));
    const spread = this.seeds > 1;
    const series = [
      { label: this.axis.param, value: (u, v) => (v === null || v === undefined ? '—' : vector ? s.levels[v]?.label ?? '' : formatNumber(v)) },
      { label: spread ? `median ${fig}` : fig, stroke: '#1c7ed6', width: 2, points: { show: true, size: 6 } },
    ];
    const data = [s.x, s.median];
    if (spread) {
      series.push({ label: 'min', stroke: '#74c0fc', dash: [4, 3], width: 1 }, { label: 'max', stroke: '#74c0fc', dash: [4, 3], width: 1 });
      data.push(s.min, s.max);
    }
    const opts = {
      scales: { x: { time: false } },
      series,
      axes: [
        { label: this.xTitle, ...(vector ? { values: (u, ticks) => ticks.map((t) => (Number.isInteger(t) ? s.levels[t]?.label ?? '' : '')) } : {}) },
        { label: fig, size: 70 },
      ],
    };
    if (this.plot) this.plot.destroy();
    fill(this.chart);
    this.plot = new UplotBox(this.chart, opts, data, 260, { prefix: this.prefix, title: `${fig} against ${this.axis.param}`, styles: ['linepoints', 'line', 'line'] });
    this.el.dataset.points = String(s.x.length);
    this.el.dataset.drawn = 'true';
    measure('rollout:study-line', t0);
  }

  destroy() {
    if (this.plot) this.plot.destroy();
  }
}

// Random samples and noise seeds: the distribution of a summary figure over the members, as a
// histogram and an empirical CDF (stats.js).
import uPlot from 'uplot';
import { UplotBox } from './uplot_box.js';
import { finiteSorted, histogram, ecdf } from './stats.js';
import { picker, figureTitle } from './figure_picker.js';
import { formatNumber } from '../channels.js';
import { measure } from '../perf.js';
import { h, fill } from '../dom.js';

export class DistributionView {
  constructor(container, { figures, prefix = 'study' }) {
    this.figures = figures;
    this.prefix = prefix;
    this.figure = figures[0] && figures[0].name;
    this.charts = h('div', { class: 'dist-charts' });
    this.note = h('p', { class: 'small muted' });
    this.el = h('section', { class: 'card study-view', 'data-view': 'distribution', 'aria-label': 'Distribution' }, h('h3', { text: 'Distribution over the members' }),
      h('div', { class: 'view-controls' }, picker('Figure', figures.map((f) => ({ value: f.name, text: figureTitle(f) })), this.figure, (v) => { this.figure = v; this.draw(); }, 'dist-figure')),
      this.charts, this.note);
    container.append(this.el);
  }

  setRows(rows) {
    this.rows = rows;
    this.draw();
  }

  draw() {
    if (!this.rows || !this.figure) return;
    const t0 = performance.now();
    const v = finiteSorted(this.rows, this.figure);
    const hist = histogram(v);
    const cdf = ecdf(v);
    const fig = figureTitle(this.figures.find((f) => f.name === this.figure));
    for (const p of this.plots || []) p.destroy();
    const left = h('div', { class: 'chart', 'data-testid': 'histogram' });
    const right = h('div', { class: 'chart', 'data-testid': 'cdf' });
    fill(this.charts, left, right);
    const ticks = { values: (u, vals) => vals.map((v) => formatNumber(v, 3)) };
    const centers = hist.counts.map((_, j) => (hist.edges[j] + hist.edges[j + 1]) / 2);
    this.plots = [
      new UplotBox(left, {
        title: 'Histogram',
        scales: { x: { time: false, range: () => [hist.edges[0], hist.edges[hist.edges.length - 1]] } },
        series: [{ label: fig }, { label: 'members', fill: 'rgba(28, 126, 214, 0.45)', stroke: '#1c7ed6', paths: uPlot.paths.bars({ size: [1, Infinity], gap: 1 }), points: { show: false } }],
        axes: [{ label: fig, ...ticks }, { label: 'members' }],
      }, [centers, hist.counts], 260, { prefix: this.prefix, title: `Histogram of ${fig}`, styles: ['bars'] }),
      new UplotBox(right, {
        title: 'Empirical CDF',
        scales: { x: { time: false }, y: { range: [0, 1] } },
        series: [{ label: fig }, { label: 'F', stroke: '#e8590c', width: 2, paths: uPlot.paths.stepped({ align: 1 }), points: { show: false } }],
        axes: [{ label: fig, ...ticks }, { label: 'fraction of members ≤ x' }],
      }, [cdf.x.length ? [cdf.x[0], ...cdf.x] : [], cdf.x.length ? [0, ...cdf.p] : []], 260, { prefix: this.prefix, title: `Empirical CDF of ${fig}`, styles: ['step'] }),
    ];
    const missing = this.rows.length - v.length;
    this.note.textContent = `${v.length} member${v.length === 1 ? '' : 's'} with a value${missing ? `; ${missing} without (failed or not finished)` : ''}.`;
    this.el.dataset.values = String(v.length);
    this.el.dataset.bins = String(hist.counts.length);
    this.el.dataset.drawn = 'true';
    measure('rollout:study-distribution', t0);
  }

  destroy() {
    for (const p of this.plots || []) p.destroy();
  }
}

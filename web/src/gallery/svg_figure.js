// One plot of a card: the model drawn inline as SVG (plot_svg.js) at the width the card gives it,
// redrawn when that changes, with the download buttons. The downloads are written at a fixed
// paper size, not the screen's.
import { plotSvg } from '../plot_svg.js';
import { exportButtons } from '../plot_export.js';
import { h } from '../dom.js';

let figures = 0;

export class SvgFigure {
  // prefix: the file names' start (the figure id).
  constructor(container, model, prefix) {
    this.model = model;
    this.id = `gf${++figures}`;
    this.box = h('div', { class: 'svg-plot' });
    this.el = h('figure', { class: 'gallery-plot', 'data-plot-kind': model.kind },
      h('figcaption', {}, h('span', { text: model.title || '' }), exportButtons(() => ({ model: this.model, prefix, title: model.title }), model.title)),
      this.box);
    container.append(this.el);
    this.width = 0;
    this.drawn = new Promise((resolve) => (this.resolveDrawn = resolve));
    // drawn from the observer's first report (right after layout), not from a read of
    // clientWidth: a card's plots then cost one layout, not one forced layout each
    this.ro = new ResizeObserver((seen) => this.draw(seen[seen.length - 1].contentRect.width));
    this.ro.observe(this.box);
  }

  draw(boxWidth) {
    const width = Math.round(boxWidth);
    if (!width || Math.abs(width - this.width) < 4) return;
    this.width = width;
    // the plotting area keeps a readable height on a phone; a line plot's legend adds to it
    const size = this.model.kind === 'heatmap'
      ? { width, height: Math.round(Math.min(420, Math.max(260, width * 0.7))) }
      : { width, plotHeight: Math.round(Math.min(280, Math.max(170, width * 0.45))) };
    // the card's caption names the plot; the downloaded file carries the title itself
    this.box.innerHTML = plotSvg({ ...this.model, title: '' }, { ...size, id: this.id });
    this.el.dataset.drawn = 'true';
    this.resolveDrawn();
  }

  destroy() {
    this.ro.disconnect();
  }
}

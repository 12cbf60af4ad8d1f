// A uPlot chart that fills its container's width (redrawn at the new width on resize), for the
// study views' line, histogram and CDF; with download buttons when `exportAs` describes the file.
import uPlot from 'uplot';
import { exportButtons } from '../plot_export.js';
import { modelFromUplot } from '../plot_model.js';

export class UplotBox {
  // exportAs: {prefix, title, xLabel?, yLabel?, styles?} (plot_model.js modelFromUplot).
  constructor(container, opts, data, height = 260, exportAs = null) {
    this.el = document.createElement('div');
    this.el.className = 'uplot-box';
    container.append(this.el);
    if (exportAs) {
      const row = document.createElement('div');
      row.className = 'plot-export-row';
      row.append(exportButtons(() => ({ model: modelFromUplot(this.u, exportAs), prefix: exportAs.prefix, title: exportAs.title }), exportAs.title));
      this.el.append(row);
    }
    const width = () => Math.max(240, Math.floor(this.el.getBoundingClientRect().width || container.clientWidth || 600));
    this.u = new uPlot({ ...opts, width: width(), height }, data, this.el);
    this.ro = new ResizeObserver(() => {
      const w = width();
      if (w !== this.u.width) this.u.setSize({ width: w, height });
    });
    this.ro.observe(this.el);
  }

  destroy() {
    this.ro.disconnect();
    this.u.destroy();
    this.el.remove();
  }
}

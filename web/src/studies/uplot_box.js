// A uPlot chart that fills its container's width (redrawn at the new width on resize), for the
// study views' line, histogram and CDF.
import uPlot from 'uplot';

export class UplotBox {
  constructor(container, opts, data, height = 260) {
    this.el = document.createElement('div');
    this.el.className = 'uplot-box';
    container.append(this.el);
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

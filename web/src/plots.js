// Time plots of any channels (uPlot), one per channel group, like the papers' figures: event
// markers (reversal, coordinate change, disturbance, terminal hold, t_f), a replay cursor, and
// several runs overlaid for comparison. Data are min/max-decimated to about two points per pixel
// column; the stored samples are never thinned.
import uPlot from 'uplot';
import { decimateMinMax } from './decimate.js';
import { eventStyle } from './channels.js';

export const PALETTE = ['#1c7ed6', '#e8590c', '#2f9e44', '#ae3ec9', '#f59f00', '#0c8599', '#d6336c', '#5c940d', '#495057', '#3b5bdb'];
const DASHES = [[], [6, 3], [2, 3], [10, 3, 2, 3]];

function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

// Draws the event lines on top of the series. The replay cursor is not drawn here: it is a DOM
// line over the plot (placeCursor), so moving the slider repaints no plot canvas.
function markersPlugin(getState) {
  return {
    hooks: {
      draw: [
        (u) => {
          const { events, cursorT } = getState();
          placeCursor(u, cursorT);
          const ctx = u.ctx;
          const { top, height } = u.bbox;
          ctx.save();
          ctx.lineWidth = Math.max(1, devicePixelRatio);
          const drawn = [];
          const gap = 3 * devicePixelRatio;
          for (const ev of events) {
            let x = u.valToPos(ev.t, 'x', true);
            if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) continue;
            // Events at the same moment (the unicycle's terminal hold and t_f) would hide each
            // other: each further one at that spot steps a few pixels right.
            while (drawn.some(([type, dx]) => type !== ev.type && Math.abs(dx - x) < gap)) x += gap;
            const st = eventStyle(ev.type);
            drawn.push([ev.type, Math.round(x)]);
            ctx.strokeStyle = st.color;
            ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
            ctx.beginPath();
            ctx.moveTo(x, top);
            ctx.lineTo(x, top + height);
            ctx.stroke();
          }
          // where the markers are, in canvas pixels, so a test can look for them in the raster
          u.root.dataset.markers = JSON.stringify(drawn);
          ctx.restore();
        },
      ],
    },
  };
}

// The replay cursor of one plot: a 1 px line inside uPlot's overlay element (which spans the
// plotting area), moved with a transform; hidden when t is null or outside the x range.
function placeCursor(u, t) {
  let line = u.over.querySelector('.replay-cursor');
  if (!line) {
    line = document.createElement('div');
    line.className = 'replay-cursor';
    u.over.append(line);
  }
  const x = t === null || t === undefined ? NaN : u.valToPos(t, 'x');
  // bbox is in canvas pixels; reading it (not clientWidth) forces no layout
  const inside = Number.isFinite(x) && x >= 0 && x <= u.bbox.width / (globalThis.devicePixelRatio || 1);
  line.hidden = !inside;
  if (inside) line.style.transform = `translateX(${x}px)`;
}

// uPlot's padded auto range, except for a constant series (a heading that stays 0): uPlot would
// show it against [0, 100]; a band of +-10 % (or +-1) around the value reads as "constant".
function yRange(u, min, max) {
  if (min === null || max === null || !Number.isFinite(min) || !Number.isFinite(max)) return [-1, 1];
  if (min === max) {
    const pad = Math.abs(min) * 0.1 || 1;
    return [min - pad, max + pad];
  }
  return uPlot.rangeNum(min, max, 0.1, true);
}

// A grid of plots. sources: [{store, label}] (one for a run, several to compare).
export class PlotGrid {
  constructor(container, { height = 190 } = {}) {
    this.container = container;
    this.height = height;
    this.plots = new Map();   // group id -> {u, group, box}
    this.groups = [];
    this.sources = [];
    this.events = [];
    this.cursorT = null;
    this.visible = new Set();
    this.toolbar = el('div', 'plot-toggles');
    this.toolbar.setAttribute('role', 'group');
    this.toolbar.setAttribute('aria-label', 'Plots shown');
    this.grid = el('div', 'plot-grid');
    // what the dashed marker lines mean: one entry per event type present, with its count
    this.eventLegend = el('ul', 'event-legend');
    this.eventLegend.setAttribute('aria-label', 'Event markers');
    this.eventLegend.dataset.testid = 'event-legend';
    container.replaceChildren(this.toolbar, this.eventLegend, this.grid);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(this.grid);
  }

  setGroups(groups) {
    this.groups = groups;
    this.visible = new Set(groups.filter((g) => g.visible).map((g) => g.id));
    this.toolbar.replaceChildren();
    for (const g of groups) {
      const id = `plot-toggle-${g.id.replace(/[^a-z0-9_-]/gi, '_')}`;
      const lab = el('label', 'chip');
      const cb = document.createElement('input');
      cb.type = 'checkbox';
      cb.id = id;
      cb.checked = this.visible.has(g.id);
      cb.addEventListener('change', () => {
        if (cb.checked) this.visible.add(g.id);
        else this.visible.delete(g.id);
        this.rebuild();
      });
      lab.append(cb, document.createTextNode(` ${g.title}`));
      this.toolbar.append(lab);
    }
    this.rebuild();
  }

  setSources(sources) {
    this.sources = sources;
    this.rebuild();
  }

  setEvents(events) {
    this.events = events || [];
    const counts = new Map();
    for (const ev of this.events) counts.set(ev.type, (counts.get(ev.type) || 0) + 1);
    this.eventLegend.replaceChildren(...[...counts].map(([type, n]) => {
      const st = eventStyle(type);
      const li = el('li');
      li.dataset.eventType = type;
      const sw = el('span', 'swatch');
      sw.style.borderColor = st.color;
      li.append(sw, document.createTextNode(`${st.label}${n > 1 ? ` ×${n}` : ''}`));
      return li;
    }));
    for (const p of this.plots.values()) p.u.redraw(false);
  }

  setCursor(t) {
    if (t === this.cursorT) return;
    this.cursorT = t;
    for (const p of this.plots.values()) placeCursor(p.u, t);
  }

  width() {
    const w = this.grid.clientWidth;
    const cols = w > 900 ? 2 : 1;
    return Math.max(240, Math.floor((w - (cols - 1) * 12) / cols));
  }

  destroyPlots() {
    for (const p of this.plots.values()) p.u.destroy();
    this.plots.clear();
    this.grid.replaceChildren();
  }

  rebuild() {
    this.destroyPlots();
    if (!this.sources.length) return;
    const width = this.width();
    for (const g of this.groups) {
      if (!this.visible.has(g.id)) continue;
      const names = g.names.filter((n) => this.sources.some((s) => s.store.has(n)));
      if (!names.length) continue;
      const box = el('figure', 'plot');
      box.dataset.group = g.id;
      box.append(el('figcaption', null, g.title + (g.unit ? ` [${g.unit}]` : '')));
      this.grid.append(box);
      const series = [{ label: 't [s]' }];
      let k = 0;
      for (const [si, src] of this.sources.entries()) {
        for (const n of names) {
          if (!src.store.has(n)) continue;
          const multi = this.sources.length > 1;
          series.push({
            label: multi ? `${n} · ${src.label}` : n,
            stroke: multi ? PALETTE[si % PALETTE.length] : PALETTE[k % PALETTE.length],
            dash: multi ? DASHES[names.indexOf(n) % DASHES.length] : undefined,
            width: 1.5,
            spanGaps: multi,
            points: { show: false },
          });
          k++;
        }
      }
      const opts = {
        width,
        height: this.height,
        series,
        scales: { x: { time: false }, y: { range: yRange } },
        axes: [{ label: 't [s]', labelSize: 16, size: 34 }, { size: 56 }],
        legend: { live: true },
        cursor: { drag: { x: true, y: false } },
        plugins: [markersPlugin(() => ({ events: this.events, cursorT: this.cursorT }))],
      };
      const data = this.data(names, width);
      box.dataset.points = String(data[0].length);  // drawn per series, after decimation
      const u = new uPlot(opts, data, box);
      this.plots.set(g.id, { u, names, box });
    }
  }

  // uPlot data for one group: decimated per source, then joined on t for overlays.
  data(names, width) {
    const maxPts = Math.max(200, Math.round(width * 2));
    const tables = this.sources.map((src) => {
      const cols = [src.store.t, ...names.filter((n) => src.store.has(n)).map((n) => src.store.column(n))];
      return decimateMinMax(cols, maxPts);
    });
    if (tables.length === 1) return tables[0];
    return uPlot.join(tables);
  }

  // New samples arrived (live): refresh every plot's data.
  refresh() {
    const width = this.width();
    for (const p of this.plots.values()) {
      const data = this.data(p.names, width);
      p.box.dataset.points = String(data[0].length);
      p.u.setData(data);
    }
  }

  resize() {
    const width = this.width();
    for (const p of this.plots.values()) {
      if (Math.abs(p.u.width - width) > 2) p.u.setSize({ width, height: this.height });
    }
  }

  destroy() {
    this.resizeObserver.disconnect();
    this.destroyPlots();
  }
}

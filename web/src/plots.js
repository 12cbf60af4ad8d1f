// Time plots of any channels (uPlot), one per channel group, like the papers' figures: event
// markers (reversal, coordinate change, disturbance, terminal hold, t_f), a replay cursor, and
// several runs overlaid for comparison. Data are min/max-decimated over fixed time buckets to at
// most two points per pixel column, incrementally: a live refresh reads only the rows that arrived
// since the last one (decimate.js, TimeBucketDecimator). The stored samples are never thinned.
import uPlot from 'uplot';
import { TimeBucketDecimator } from './decimate.js';
import { eventStyle } from './channels.js';
import { measure } from './perf.js';
import { PALETTE } from './palette.js';
import { exportButtons } from './plot_export.js';
import { modelFromUplot } from './plot_model.js';
import { takePlot, keepPlot } from './plot_pool.js';

export { PALETTE };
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

// The finest bucket width for a source. A stored run: its time span in maxBuckets - 1.5 buckets,
// so the last row's bucket number, floor(span / w) = maxBuckets - 2 even after rounding, leaves
// one bucket spare and no merge is needed. A growing (live) run: its sample spacing dt, so the
// first rows are drawn one per bucket and the buckets double as the run goes on, keeping between
// maxBuckets / 2 and maxBuckets of them over what has arrived (never a coarse start sized for the
// whole run). null while there is no width yet: the rows are drawn as they are.
function bucketWidth(store, dt, maxBuckets) {
  if (store.length < 1) return null;
  if (dt !== undefined && dt !== null) {
    if (dt > 0 && Number.isFinite(dt)) return dt;
    const n = store.length;
    const spacing = n > 1 ? (store.t[n - 1] - store.t[0]) / (n - 1) : 0;
    return spacing > 0 ? spacing : null;
  }
  const span = store.tEnd - store.t[0];
  return span > 0 ? span / (maxBuckets - 1.5) : null;
}

// A grid of plots. sources: [{store, label, dt?}] (one for a run, several to compare); dt, the
// sample spacing of a live run (0 when unknown), marks a source whose rows are still arriving.
export class PlotGrid {
  constructor(container, { height = 190 } = {}) {
    this.container = container;
    this.height = height;
    this.plots = new Map();   // group id -> {u, group, box}
    // per source, one decimator of every plotted channel: the plots share the buckets (they
    // depend on t alone), so t and each channel are read once, not once per plot
    this.decimation = [];
    this.groups = [];
    this.sources = [];
    this.events = [];
    this.cursorT = null;
    this.visible = new Set();
    // what downloaded files start with (the run id, the compared ids)
    this.filePrefix = 'plot';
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

  // The charts leave with their page but are kept for the next one (plot_pool.js).
  destroyPlots() {
    for (const p of this.plots.values()) {
      p.box.remove();
      // a kept chart must not hold its page (and its samples) alive
      p.owner = null;
      keepPlot(p.key, p);
    }
    this.plots.clear();
    this.grid.replaceChildren();
  }

  rebuild() {
    this.destroyPlots();
    if (!this.sources.length) return;
    const width = this.width();
    this.maxBuckets = Math.max(100, Math.round(width));
    this.plotted = [...new Set(this.groups.filter((g) => this.visible.has(g.id)).flatMap((g) => g.names))];
    this.decimation = this.sources.map(() => null);
    for (const g of this.groups) {
      if (!this.visible.has(g.id)) continue;
      const names = g.names.filter((n) => this.sources.some((s) => s.store.has(n)));
      if (!names.length) continue;
      const title = g.title + (g.unit ? ` [${g.unit}]` : '');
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
      // everything the chart and its caption are built from: a kept chart with the same key is
      // this plot as a new one would be, but for its data
      const key = JSON.stringify([g.id, title, names, series, width, this.height]);
      let p = takePlot(key);
      if (p) {
        this.grid.append(p.box);
        p.owner = this;
        const data = this.data(p);
        this.describe(p, data);
        // a series the person hid on the last page is shown again, as on a new chart
        p.u.series.forEach((s, i) => { if (i > 0 && !s.show) p.u.setSeries(i, { show: true }); });
        p.u.setData(data);
      } else {
        p = this.newPlot(key, g, title, names, series, width);
      }
      this.plots.set(g.id, p);
    }
  }

  // A new chart for group g. What it reads of the grid (events, cursor, file names) goes through
  // p.owner, the grid it is on now: a chart outlives its page (plot_pool.js).
  newPlot(key, g, title, names, series, width) {
    const box = el('figure', 'plot');
    box.dataset.group = g.id;
    const p = { key, names, box, owner: this };
    const caption = el('figcaption');
    caption.append(el('span', null, title), exportButtons(() => ({
      model: modelFromUplot(p.u, { title, yLabel: `${names.join(', ')}${g.unit ? ` [${g.unit}]` : ''}` }), prefix: p.owner ? p.owner.filePrefix : 'plot', title: g.title,
    }), g.title));
    box.append(caption);
    this.grid.append(box);
    const opts = {
      width,
      height: this.height,
      series,
      scales: { x: { time: false }, y: { range: yRange } },
      axes: [{ label: 't [s]', labelSize: 16, size: 34 }, { size: 56 }],
      legend: { live: true },
      cursor: { drag: { x: true, y: false } },
      plugins: [markersPlugin(() => (p.owner ? { events: p.owner.events, cursorT: p.owner.cursorT } : { events: [], cursorT: null }))],
    };
    // the x range shown, for the zoom-keeping test (uPlot zooms on a drag, resets on a double click)
    opts.hooks = { setScale: [(u, k) => { if (k === 'x') Object.assign(box.dataset, { xMin: String(u.scales.x.min), xMax: String(u.scales.x.max) }); }] };
    const data = this.data(p);
    this.describe(p, data);
    p.u = new uPlot(opts, data, box);
    return p;
  }

  // uPlot data for one plot: its columns of each source's shared decimator (which reads only the
  // rows added since its last call, once for all plots), joined on t for overlays.
  data(p) {
    const tables = this.sources.map((src, si) => {
      const names = p.names.filter((n) => src.store.has(n));
      let d = this.decimation[si];
      if (!d) {
        const w = bucketWidth(src.store, src.dt, this.maxBuckets);
        if (w === null) return [src.store.t, ...names.map((n) => src.store.column(n))].map((c) => Array.from(c, (v) => (Number.isFinite(v) ? v : null)));
        const channels = this.plotted.filter((n) => src.store.has(n));
        d = this.decimation[si] = { channels, at: new Map(channels.map((n, k) => [n, k])), dec: new TimeBucketDecimator(channels.length, { width: w, maxBuckets: this.maxBuckets }) };
      }
      const cols = [src.store.t, ...d.channels.map((n) => src.store.column(n))];
      d.dec.update(cols);
      return d.dec.output(cols, names.map((n) => d.at.get(n)));
    });
    if (tables.length === 1) return tables[0];
    return uPlot.join(tables);
  }

  // What a test reads off a plot: points drawn per series and the last time plotted.
  describe(p, data) {
    const x = data[0];
    p.range = x.length ? [x[0], x[x.length - 1]] : null;
    p.box.dataset.points = String(x.length);
    p.box.dataset.tLast = x.length ? String(x[x.length - 1]) : '';
  }

  // New samples arrived (live): refresh every plot's data. A plot the person zoomed into (its x
  // range inside the data's) keeps that range; the y axis still fits the rows in it.
  refresh() {
    for (const p of this.plots.values()) {
      const { min, max } = p.u.scales.x;
      const zoomed = p.range && min !== null && max !== null && (min > p.range[0] || max < p.range[1]);
      const t0 = performance.now();
      const data = this.data(p);
      measure('rollout:plot-decimate', t0);
      this.describe(p, data);
      if (zoomed) {
        p.u.setData(data, false);
        p.u.setScale('x', { min, max });
      } else {
        p.u.setData(data);
      }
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

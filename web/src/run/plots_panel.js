// The run's time plots (plots.js) and when they are redrawn: a live run marks them stale on new
// rows and they are refreshed at most every REFRESH_MS (uPlot's raster of every plot is the cost;
// the decimation is incremental), so a stale plot always gets its refresh once the interval has
// passed, also after the rows stop coming (a paused run).
import { groupChannels } from '../channels.js';
import { PlotGrid } from '../plots.js';
import { h } from '../dom.js';

const REFRESH_MS = 250;

export class PlotsPanel {
  constructor() {
    this.el = h('div', { class: 'plots card', 'data-testid': 'plots' });
    this.grid = new PlotGrid(this.el);
    this.stale = false;
    this.lastRefresh = 0;
  }

  // live: {dt} for a run whose rows are still arriving (dt its sample spacing, 0 if unknown).
  setData(system, store, label, live = null) {
    this.grid.filePrefix = label;
    this.grid.setGroups(groupChannels(system, store.channels));
    this.grid.setSources([{ store, label, dt: live ? live.dt || 0 : undefined }]);
    this.stale = false;
  }

  setEvents(events) { this.grid.setEvents(events); }

  setCursor(t) { this.grid.setCursor(t); }

  markStale() { this.stale = true; }

  // Refreshes when stale and due (or when forced); true if it did.
  refreshIfDue(force = false) {
    const now = performance.now();
    if (!force && !(this.stale && now - this.lastRefresh > REFRESH_MS)) return false;
    this.lastRefresh = now;
    this.stale = false;
    this.grid.refresh();
    return true;
  }

  destroy() { this.grid.destroy(); }
}

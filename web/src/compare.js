// Two or more runs overlaid: the same plots with one colour per run (channels the runs share)
// and their paths drawn together in the system's animation, with one common time slider.
import { api } from './api.js';
import { commonChannels, groupChannels, systemOf } from './channels.js';
import { PlotGrid, PALETTE } from './plots.js';
import { Timeline } from './replay.js';
import { createSystemView } from './views/index.js';
import { h, fill, statusBadge } from './dom.js';

export class ComparePage {
  constructor(root, { ids = [], navigate } = {}) {
    this.root = root;
    this.navigate = navigate;
    this.ids = ids;
    fill(this.root, h('div', { class: 'page-head' }, h('h2', { text: 'Compare runs' })));
    this.picker = h('form', { class: 'card compare-picker', 'aria-label': 'Runs to compare' },
      h('label', { for: 'compare-ids', text: 'Run ids (comma separated)' }),
      h('input', { id: 'compare-ids', type: 'text', value: ids.join(', '), size: '50' }),
      h('button', { type: 'submit', class: 'btn primary', text: 'Compare' }));
    this.picker.addEventListener('submit', (ev) => {
      ev.preventDefault();
      const list = this.picker.querySelector('input').value.split(/[\s,]+/).filter(Boolean);
      this.navigate(`#/compare?ids=${list.map(encodeURIComponent).join(',')}`);
    });
    this.root.append(this.picker);
    this.body = h('div', { class: 'compare-body' });
    this.root.append(this.body);
    if (ids.length) this.load().catch((e) => fill(this.body, h('p', { class: 'error-text', role: 'alert', text: e.message })));
    else this.body.append(h('p', { class: 'muted', text: 'Pick runs in the History table (tick two or more), or type their ids.' }));
  }

  async load() {
    const runs = await Promise.all(this.ids.map((id) => api.run(id)));
    const stores = await Promise.all(this.ids.map((id) => api.storedSamples(id)));
    const events = await Promise.all(this.ids.map((id) => api.events(id).catch(() => [])));
    this.runs = runs;
    const sources = runs.map((r, k) => ({ store: stores[k], label: r.label || r.id, color: PALETTE[k % PALETTE.length], run: r }));
    const legend = h('ul', { class: 'compare-legend card', 'data-testid': 'compare-legend' }, sources.map((s) =>
      h('li', {}, h('span', { class: 'swatch', style: `background:${s.color}` }), h('a', { href: `#/runs/${encodeURIComponent(s.run.id)}`, text: s.run.id }), ` ${s.run.scenario} `, statusBadge(s.run.status), s.run.label ? h('span', { class: 'label-tag', text: s.run.label }) : null)));
    const systems = [...new Set(runs.map((r) => systemOf(r)))];
    const anim = h('div', { class: 'anim card' });
    const tl = h('div', { class: 'timeline-box card' });
    const plotsBox = h('div', { class: 'plots card', 'data-testid': 'plots' });
    fill(this.body, legend, systems.length === 1 ? anim : h('p', { class: 'muted', text: 'The runs are of different systems: only their common channels are plotted.' }), tl, plotsBox);
    const shared = commonChannels(stores.map((s) => s.channels));
    this.plots = new PlotGrid(plotsBox);
    this.plots.filePrefix = `compare-${runs.map((r) => r.id).join('-')}`;
    this.plots.setGroups(groupChannels(systems[0], shared));
    this.plots.setSources(sources);
    this.plots.setEvents(events.flat());
    const first = sources[0].store;
    if (systems.length === 1) {
      this.view = createSystemView(systems[0], anim);
      if (this.view) {
        this.view.setData(runs[0], first);
        this.view.setOverlays(sources.slice(1).map((s) => ({ store: s.store, color: s.color, label: s.label })));
      }
    }
    const tEnd = Math.max(...stores.map((s) => s.tEnd));
    this.timeline = new Timeline(tl, (t) => {
      this.plots.setCursor(t);
      if (this.view) this.view.render(first.indexAtTime(t));
    });
    this.timeline.setRange(0, tEnd);
    this.timeline.seek(tEnd);
    this.root.dataset.compared = String(sources.length);
  }

  destroy() {
    if (this.timeline) this.timeline.destroy();
    if (this.plots) this.plots.destroy();
    if (this.view) this.view.destroy();
  }
}

// One study: its definition and status, a live progress bar (WS stream), the min / median / max
// of each summary figure, the result views its kind calls for (study_axes.js, resultViews) and
// the members table. While the study runs, finished members stream in and the views and the
// table refresh at most once a second.
import { studiesApi } from './studies_api.js';
import { StudyStream, initialStudyState } from './study_stream.js';
import { studyAxes, figureColumns, resultViews } from './study_axes.js';
import { progressBar } from './progress_bar.js';
import { MembersTable } from './members_table.js';
import { HeatmapView } from './heatmap_view.js';
import { LineView } from './line_view.js';
import { DistributionView } from './distribution_view.js';
import { OverlayView } from './overlay_view.js';
import { pathChannels, systemOf, formatNumber } from '../channels.js';
import { isFinished } from '../api.js';
import { h, fill, statusBadge, toast, formatTime } from '../dom.js';

const REFRESH_MS = 1000;

function summaryTable(summary) {
  const rows = Object.entries(summary || {});
  if (!rows.length) return h('p', { class: 'muted small', text: 'No member has finished yet.' });
  return h('div', { class: 'scroll-x' }, h('table', { class: 'runs summary-table', 'data-testid': 'study-summary' },
    h('thead', {}, h('tr', {}, ['Figure', 'min', 'median', 'max', 'unit', ''].map((t) => h('th', { scope: 'col', text: t })))),
    h('tbody', {}, rows.map(([name, s]) => h('tr', { 'data-figure': name },
      h('td', {}, h('code', { text: name })), h('td', { class: 'num', text: formatNumber(s.min) }), h('td', { class: 'num', text: formatNumber(s.median) }),
      h('td', { class: 'num', text: formatNumber(s.max) }), h('td', { text: s.unit || '' }), h('td', { class: 'muted small wrap', text: s.description || '' }))))));
}

export class StudyPage {
  constructor(root, id, { navigate } = {}) {
    this.root = root;
    this.id = id;
    this.navigate = navigate;
    this.views = [];
    fill(root, h('p', { class: 'muted', text: 'Loading…' }));
    this.load().catch((e) => fill(root, h('div', { class: 'card error-text', role: 'alert', text: `Study ${id}: ${e.message}` })));
  }

  async load() {
    const study = await studiesApi.get(this.id);
    this.study = study;
    this.head = h('div', { class: 'page-head' });
    this.progressBox = h('div', { class: 'card' });
    this.summaryBox = h('section', { class: 'card', 'aria-label': 'Summary figures' });
    this.viewsBox = h('div', { class: 'study-views' });
    this.tableBox = h('div');
    fill(this.root, this.head, this.progressBox, this.viewsBox, this.summaryBox, this.tableBox);
    this.state = initialStudyState(study);
    this.renderHead();
    this.table = new MembersTable(this.tableBox, this.id, { navigate: this.navigate });
    await this.loadRows();
    if (!isFinished(study.status)) this.stream = new StudyStream(this.id, this.state, (kind) => this.onStream(kind));
    else this.root.dataset.ended = 'true';
  }

  renderHead() {
    const s = this.state.study;
    const status = this.state.status || s.status;
    const done = isFinished(status);
    // The buttons are made once and kept: the head is redrawn with every progress message (12.5
    // a second), and a button replaced between a press and its release loses the click.
    if (!this.buttons) {
      this.buttons = {
        cancel: h('button', { type: 'button', class: 'btn', 'data-action': 'cancel-study', text: 'Cancel', onclick: () => this.cancel() }),
        del: h('button', { type: 'button', class: 'btn danger', 'data-action': 'delete-study', text: 'Delete', onclick: () => this.remove() }),
        title: h('h2'),
        badge: h('span'),
      };
      fill(this.head, this.buttons.title, this.buttons.badge, h('span', { class: 'spacer' }), this.buttons.cancel, this.buttons.del);
    }
    this.buttons.title.textContent = s.label || s.id;
    if (this.buttons.status !== status) {
      this.buttons.status = status;
      const badge = statusBadge(status);
      this.buttons.badge.replaceWith(badge);
      this.buttons.badge = badge;
    }
    this.buttons.cancel.hidden = done;
    const seeds = Number(s.seeds) > 1 ? ` × ${s.seeds} seeds` : '';
    fill(this.progressBox,
      h('p', { class: 'muted' }, h('code', { text: s.id }), ' · ', h('a', { href: `#/new?scenario=${encodeURIComponent(s.scenario)}`, text: s.scenario }),
        ` · ${s.members} members (${Object.keys(s.vary || {})[0] || '—'}${seeds}) · keep ${s.keep || '—'} · created ${formatTime(s.created_at)}${s.finished_at ? ` · finished ${formatTime(s.finished_at)}` : ''}`),
      progressBar(this.state.progress, this.state.counts));
    this.progressBox.dataset.status = status;
    fill(this.summaryBox, h('h3', { text: 'Summary figures over the members' }), summaryTable(s.summary));
  }

  async loadRows() {
    const { columns, rows } = await studiesApi.allMembers(this.id);
    this.columns = columns;
    this.rows = rows;
    // the figures are known once the server lists them (at the latest with the first member)
    const key = figureColumns(columns, this.study.varied).map((c) => c.name).join(',');
    if (key !== this.figureKey) {
      this.figureKey = key;
      this.buildViews();
    }
    for (const v of this.views) v.setRows(this.rows);
    this.root.dataset.members = String(rows.length);
  }

  buildViews() {
    for (const v of this.views) v.destroy();
    this.views = [];
    fill(this.viewsBox);
    const s = this.study;
    const figures = figureColumns(this.columns, s.varied).map((c) => ({ ...c, unit: c.unit ?? s.summary?.[c.name]?.unit, description: c.description ?? s.summary?.[c.name]?.description }));
    const channels = pathChannels(systemOf(s.scenario));
    const kinds = resultViews(s, !!channels);
    const axes = studyAxes(s);
    const perColumn = (s.varied || []).map((v) => ({ param: v.name, columns: [v.name] }));
    if (!figures.length) kinds.splice(0, kinds.length, ...kinds.filter((k) => k === 'overlay'));
    for (const kind of kinds) {
      // prefix: the downloaded plots' file names start with the study id; varied: their units
      const common = { prefix: s.id, varied: s.varied || [] };
      if (kind === 'heatmap') this.views.push(new HeatmapView(this.viewsBox, { axes, figures, ...common }));
      if (kind === 'line') this.views.push(new LineView(this.viewsBox, { axis: axes[0], figures, seeds: Number(s.seeds) || 1, ...common }));
      if (kind === 'distribution') this.views.push(new DistributionView(this.viewsBox, { figures, ...common }));
      if (kind === 'overlay') this.views.push(new OverlayView(this.viewsBox, { axes: s.vary && s.vary.grid ? axes : perColumn, channels, ...common }));
    }
    this.root.dataset.views = kinds.join(',');
  }

  onStream(kind) {
    if (kind === 'progress' || kind === 'meta' || kind === 'end') this.renderHead();
    if (kind === 'end') {
      clearTimeout(this.refresh);
      this.finish();
      return;
    }
    if (kind === 'member' && !this.refresh) {
      this.refresh = setTimeout(() => {
        this.refresh = null;
        this.rows = mergeRows(this.rows, this.state.members);
        if (!this.figureKey) this.loadRows().catch(() => {});
        else for (const v of this.views) if (!(v instanceof OverlayView)) v.setRows(this.rows);
        this.table.load();
      }, REFRESH_MS);
    }
  }

  // The study ended: its final summary, every member's row, the table as the server has it.
  async finish() {
    try {
      this.study = await studiesApi.get(this.id);
      this.state.study = this.study;
      this.state.status = this.study.status;
      this.state.counts = this.study.counts || this.state.counts;
      this.state.progress = this.study.progress ?? this.state.progress;
      this.renderHead();
      await this.loadRows();
      this.table.load();
      this.root.dataset.ended = 'true';
    } catch (e) {
      toast(e.message, 'error');
    }
  }

  async cancel() {
    try {
      await studiesApi.cancel(this.id);
      toast(`Cancelling ${this.id}`);
    } catch (e) {
      toast(e.message, 'error');
    }
  }

  async remove() {
    if (!confirm(`Delete study ${this.id} and every member's data?`)) return;
    try {
      await studiesApi.remove(this.id);
      toast(`Deleted ${this.id}`);
      this.navigate('#/studies');
    } catch (e) {
      toast(e.message, 'error');
    }
  }

  destroy() {
    clearTimeout(this.refresh);
    if (this.stream) this.stream.stop();
    for (const v of this.views) v.destroy();
  }
}

// Rows read earlier with the members the stream has since reported (by member index).
function mergeRows(rows, streamed) {
  const by = new Map((rows || []).map((r) => [r.member, r]));
  for (const [m, r] of streamed) by.set(m, { ...by.get(m), ...r });
  return [...by.values()].sort((a, b) => a.member - b.member);
}

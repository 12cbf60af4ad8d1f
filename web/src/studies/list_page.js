// The Studies page: every study, newest first, with its status and progress; cursor paging like
// the run history; a link to define a new one. Refreshed when /api/stream announces a study.
import { studiesApi } from './studies_api.js';
import { LifecycleStream } from '../stream.js';
import { progressBar } from './progress_bar.js';
import { h, fill, statusBadge, formatTime } from '../dom.js';

export class StudiesPage {
  constructor(root, { navigate } = {}) {
    this.root = root;
    this.navigate = navigate;
    this.cursors = [null];
    this.tableBox = h('div', { class: 'table-wrap card' }, h('p', { class: 'muted', text: 'Loading…' }));
    this.prevBtn = h('button', { type: 'button', class: 'btn', text: '← Newer', onclick: () => this.page(-1) });
    this.nextBtn = h('button', { type: 'button', class: 'btn', text: 'Older →', onclick: () => this.page(1) });
    fill(root,
      h('div', { class: 'page-head' }, h('h2', { text: 'Studies' }),
        h('a', { class: 'btn primary', href: '#/studies/new', 'data-action': 'new-study', text: 'New study' })),
      h('p', { class: 'muted', text: 'A study runs one scenario over a grid, zipped lists or random samples of its parameters (and noise seeds); its members are ordinary runs.' }),
      this.tableBox,
      h('div', { class: 'pager' }, this.prevBtn, this.nextBtn));
    this.load();
    this.live = new LifecycleStream((msg) => {
      if (!msg || !String(msg.type || '').startsWith('study')) return;
      clearTimeout(this.timer);
      this.timer = setTimeout(() => this.load(), 300);
    });
  }

  page(dir) {
    if (dir < 0 && this.cursors.length > 1) this.cursors.pop();
    else if (dir > 0 && this.next) this.cursors.push(this.next);
    else return;
    this.load();
  }

  async load() {
    const seq = (this.seq = (this.seq || 0) + 1);
    try {
      const { studies, next_cursor } = await studiesApi.list({ limit: 20, cursor: this.cursors[this.cursors.length - 1] });
      if (seq !== this.seq) return;
      this.next = next_cursor;
      this.render(studies);
    } catch (e) {
      if (seq === this.seq) fill(this.tableBox, h('p', { class: 'error-text', role: 'alert', text: e.message }));
    }
  }

  render(studies) {
    this.prevBtn.disabled = this.cursors.length <= 1;
    this.nextBtn.disabled = !this.next;
    if (!studies.length) {
      fill(this.tableBox, h('p', { class: 'muted', text: 'No studies yet.' }));
      return;
    }
    const rows = studies.map((s) => h('tr', { 'data-study': s.id, 'data-status': s.status, class: 'clickable', onclick: (ev) => {
      if (ev.target.closest('a')) return;
      this.navigate(`#/studies/${encodeURIComponent(s.id)}`);
    } },
    h('td', {}, h('a', { href: `#/studies/${encodeURIComponent(s.id)}`, text: s.label || s.id })),
    h('td', { text: s.scenario }),
    h('td', {}, statusBadge(s.status)),
    h('td', { class: 'num', text: String(s.members ?? '') }),
    h('td', {}, progressBar(s.progress, s.counts, { small: true })),
    h('td', { text: formatTime(s.created_at) })));
    fill(this.tableBox, h('table', { class: 'runs', 'data-testid': 'studies-table' },
      h('thead', {}, h('tr', {}, ['Study', 'Scenario', 'Status', 'Members', 'Progress', 'Created'].map((t) => h('th', { scope: 'col', text: t })))),
      h('tbody', {}, rows)));
  }

  destroy() {
    clearTimeout(this.timer);
    this.live.stop();
  }
}

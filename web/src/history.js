// Past runs: filters (scenario, system, status, label, creation date), cursor paging (newest first), open,
// delete, CSV download, pick several to compare; the list refreshes when /api/stream announces
// a change.
import { replaceOwnHash } from './hash.js';
import { api, dayRange } from './api.js';
import { LifecycleStream } from './stream.js';
import { formatNumber } from './channels.js';
import { h, fill, statusBadge, toast, formatTime } from './dom.js';

const STATUSES = ['queued', 'running', 'succeeded', 'failed', 'cancelled', 'interrupted'];
const PAGE_SIZES = [10, 20, 50, 100];

export class HistoryPage {
  constructor(root, { scenarios = [], navigate, query = {} } = {}) {
    this.root = root;
    this.scenarios = scenarios;
    this.navigate = navigate;
    this.filters = { scenario: query.scenario || '', system: query.system || '', status: query.status || '', label: query.label || '', from: query.from || '', to: query.to || '', limit: Number(query.limit) || 20 };
    this.cursors = [null];  // cursor of each page visited; the last is the current page
    this.selected = new Set();
    this.build();
    this.load();
    this.live = new LifecycleStream((msg) => this.onLifecycle(msg));
  }

  build() {
    const systems = [...new Set(this.scenarios.map((s) => s.system))];
    const sel = (name, label, options) => h('label', {}, label,
      h('select', { name, 'data-filter': name }, h('option', { value: '', text: 'any' }), options.map((o) => h('option', { value: o.value ?? o, text: o.text ?? o, selected: (o.value ?? o) === this.filters[name] }))));
    this.form = h('form', { class: 'filters card', 'aria-label': 'Filter runs' },
      sel('scenario', 'Scenario', this.scenarios.map((s) => ({ value: s.id, text: s.id }))),
      sel('system', 'System', systems),
      sel('status', 'Status', STATUSES),
      h('label', {}, 'Label', h('input', { name: 'label', type: 'text', 'data-filter': 'label', value: this.filters.label, placeholder: 'exact label' })),
      h('label', {}, 'Created from', h('input', { name: 'from', type: 'date', 'data-filter': 'from', value: this.filters.from })),
      h('label', {}, 'to', h('input', { name: 'to', type: 'date', 'data-filter': 'to', value: this.filters.to })),
      h('label', {}, 'Per page', h('select', { name: 'limit', 'data-filter': 'limit' }, [...new Set([...PAGE_SIZES, this.filters.limit])].sort((a, b) => a - b).map((n) => h('option', { value: String(n), text: String(n), selected: n === this.filters.limit })))),
      h('button', { type: 'submit', class: 'btn primary', text: 'Apply' }),
      h('button', { type: 'reset', class: 'btn', text: 'Clear' }));
    this.form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      this.readFilters();
      this.cursors = [null];
      this.load();
    });
    this.form.addEventListener('change', (ev) => {
      if (ev.target.tagName === 'SELECT' || ev.target.type === 'date') this.form.requestSubmit();
    });
    this.form.addEventListener('reset', () => setTimeout(() => this.form.requestSubmit(), 0));
    this.tableBox = h('div', { class: 'table-wrap card' });
    this.prevBtn = h('button', { type: 'button', class: 'btn', text: '← Newer', 'data-action': 'newer' });
    this.nextBtn = h('button', { type: 'button', class: 'btn', text: 'Older →', 'data-action': 'older' });
    this.pageInfo = h('span', { class: 'muted', 'data-testid': 'page-info' });
    this.compareBtn = h('button', { type: 'button', class: 'btn primary', text: 'Compare selected', disabled: true, 'data-action': 'compare' });
    this.prevBtn.addEventListener('click', () => {
      if (this.cursors.length > 1) { this.cursors.pop(); this.load(); }
    });
    this.nextBtn.addEventListener('click', () => {
      if (this.next) { this.cursors.push(this.next); this.load(); }
    });
    this.compareBtn.addEventListener('click', () => this.navigate(`#/compare?ids=${[...this.selected].map(encodeURIComponent).join(',')}`));
    fill(this.root, 
      h('div', { class: 'page-head' }, h('h2', { text: 'History' })),
      this.form,
      this.tableBox,
      h('div', { class: 'pager' }, this.prevBtn, this.pageInfo, this.nextBtn, h('span', { class: 'spacer' }), this.compareBtn));
  }

  readFilters() {
    const fd = new FormData(this.form);
    for (const k of ['scenario', 'system', 'status', 'label', 'from', 'to']) this.filters[k] = String(fd.get(k) || '').trim();
    this.filters.limit = Number(fd.get('limit')) || 20;
    const q = new URLSearchParams(Object.entries(this.filters).filter(([k, v]) => v !== '' && !(k === 'limit' && v === 20)));
    replaceOwnHash('history', `#/history${q.toString() ? `?${q}` : ''}`);
  }

  async load() {
    const cursor = this.cursors[this.cursors.length - 1];
    const seq = (this.seq = (this.seq || 0) + 1);
    try {
      const { from, to, ...rest } = this.filters;
      const { runs, next_cursor } = await api.listRuns({ ...rest, ...dayRange(from, to), cursor });
      if (seq !== this.seq) return;
      this.runs = runs;
      this.next = next_cursor;
      this.renderTable();
    } catch (e) {
      if (seq !== this.seq) return;
      const errs = e.fieldErrors || [];
      fill(this.tableBox, h('p', { class: 'error-text', role: 'alert', text: errs.length ? errs.map((x) => `${x.pointer}: ${x.message}`).join('; ') : e.message }));
    }
  }

  renderTable() {
    const page = this.cursors.length;
    this.prevBtn.disabled = page <= 1;
    this.nextBtn.disabled = !this.next;
    this.pageInfo.textContent = `page ${page} · ${this.runs.length} run${this.runs.length === 1 ? '' : 's'}`;
    if (!this.runs.length) {
      fill(this.tableBox, h('p', { class: 'muted', text: 'No runs match.' }));
      return;
    }
    const rows = this.runs.map((r) => {
      const cb = h('input', { type: 'checkbox', 'aria-label': `Select ${r.id} for comparison`, checked: this.selected.has(r.id) });
      cb.addEventListener('change', () => {
        if (cb.checked) this.selected.add(r.id); else this.selected.delete(r.id);
        this.compareBtn.disabled = this.selected.size < 2;
        this.compareBtn.textContent = `Compare selected (${this.selected.size})`;
      });
      const del = h('button', { type: 'button', class: 'btn small danger', text: 'Delete', 'aria-label': `Delete run ${r.id}` });
      del.addEventListener('click', async () => {
        if (!confirm(`Delete run ${r.id} and its samples?`)) return;
        try {
          await api.deleteRun(r.id);
          this.selected.delete(r.id);
          toast(`Deleted ${r.id}`);
          this.load();
        } catch (e) {
          toast(e.message, 'error');
        }
      });
      const key = firstSummary(r.summary);
      return h('tr', { 'data-run': r.id, 'data-status': r.status },
        h('td', {}, cb),
        h('td', {}, h('a', { href: `#/runs/${encodeURIComponent(r.id)}`, text: r.id })),
        h('td', { text: r.scenario }),
        h('td', {}, statusBadge(r.status)),
        h('td', { text: r.mode || '' }),
        h('td', { text: r.label || '' }),
        h('td', { text: formatTime(r.created_at) }),
        h('td', { class: 'num', text: key ? `${key[0].replace(/_/g, ' ')} ${formatNumber(key[1])}` : '' }),
        h('td', { class: 'actions' },
          h('a', { class: 'btn small', href: `#/runs/${encodeURIComponent(r.id)}`, text: 'Open' }),
          h('a', { class: 'btn small', href: api.csvUrl(r.id), download: `${r.id}.csv`, text: 'CSV' }),
          del));
    });
    fill(this.tableBox, h('table', { class: 'runs', 'data-testid': 'runs-table' },
      h('thead', {}, h('tr', {}, ['', 'Run', 'Scenario', 'Status', 'Mode', 'Label', 'Created', 'Summary', ''].map((t) => h('th', { scope: 'col', text: t })))),
      h('tbody', {}, rows)));
  }

  onLifecycle(msg) {
    if (!msg || (msg.type !== 'run' && msg.type !== 'deleted')) return;
    // Only the first page can gain rows; refresh it, debounced.
    clearTimeout(this.refreshTimer);
    this.refreshTimer = setTimeout(() => {
      if (this.cursors.length === 1 || msg.type === 'deleted' || (this.runs || []).some((r) => r.id === (msg.run && msg.run.id))) this.load();
    }, 300);
  }

  destroy() {
    clearTimeout(this.refreshTimer);
    this.live.stop();
  }
}

function firstSummary(summary) {
  if (!summary || typeof summary !== 'object') return null;
  const e = Object.entries(summary).find(([, v]) => typeof v === 'number');
  return e || null;
}

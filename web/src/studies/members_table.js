// A study's members, one row each (member index, run, status, varied values, summary figures),
// sorted by any column on the server (click a header; again to reverse), cursor paging; a row
// opens that member's run page.
import { studiesApi } from './studies_api.js';
import { formatNumber } from '../channels.js';
import { h, fill, statusBadge } from '../dom.js';

const PAGE = 50;

export class MembersTable {
  constructor(container, studyId, { navigate } = {}) {
    this.studyId = studyId;
    this.navigate = navigate;
    this.sort = 'member';
    this.order = 'asc';
    this.cursors = [null];
    this.box = h('div', { class: 'table-wrap', 'data-testid': 'members' });
    this.prev = h('button', { type: 'button', class: 'btn small', text: '← Previous', onclick: () => this.turn(-1) });
    this.nextBtn = h('button', { type: 'button', class: 'btn small', text: 'Next →', 'data-action': 'members-next', onclick: () => this.turn(1) });
    this.info = h('span', { class: 'muted small' });
    container.append(h('section', { class: 'card members-card', 'aria-label': 'Members' }, h('h3', { text: 'Members' }), this.box,
      h('div', { class: 'pager' }, this.prev, this.info, this.nextBtn)));
    this.load();
  }

  turn(dir) {
    if (dir < 0 && this.cursors.length > 1) this.cursors.pop();
    else if (dir > 0 && this.next) this.cursors.push(this.next);
    else return;
    this.load();
  }

  sortBy(name) {
    this.order = this.sort === name && this.order === 'asc' ? 'desc' : 'asc';
    this.sort = name;
    this.cursors = [null];
    this.load();
  }

  async load() {
    const seq = (this.seq = (this.seq || 0) + 1);
    try {
      const page = await studiesApi.members(this.studyId, { sort: this.sort, order: this.order, limit: PAGE, cursor: this.cursors[this.cursors.length - 1] });
      if (seq !== this.seq) return;
      this.next = page.next_cursor || null;
      this.render(page.columns || [], page.rows || []);
    } catch (e) {
      if (seq === this.seq) fill(this.box, h('p', { class: 'error-text', role: 'alert', text: e.message }));
    }
  }

  render(columns, rows) {
    this.prev.disabled = this.cursors.length <= 1;
    this.nextBtn.disabled = !this.next;
    this.info.textContent = `page ${this.cursors.length} · ${rows.length} member${rows.length === 1 ? '' : 's'}`;
    const head = columns.map((c) => {
      const active = c.name === this.sort;
      const unit = c.unit && c.unit !== '1' ? ` [${c.unit}]` : '';
      return h('th', { scope: 'col', 'aria-sort': active ? (this.order === 'asc' ? 'ascending' : 'descending') : 'none', title: c.description || null },
        h('button', { type: 'button', class: 'sort', 'data-sort': c.name, onclick: () => this.sortBy(c.name) },
          `${c.name}${unit}`, active ? (this.order === 'asc' ? ' ▲' : ' ▼') : ''));
    });
    const body = rows.map((r) => h('tr', { class: 'clickable', 'data-member': String(r.member), 'data-run': r.run_id, tabindex: '0',
      onclick: () => this.open(r), onkeydown: (ev) => { if (ev.key === 'Enter') this.open(r); } },
    columns.map((c) => {
      const v = r[c.name];
      if (c.name === 'status') return h('td', {}, statusBadge(v));
      if (c.name === 'run_id') return h('td', {}, h('a', { href: `#/runs/${encodeURIComponent(v)}`, text: v }));
      return h('td', { class: typeof v === 'number' ? 'num' : null, text: typeof v === 'number' && c.name !== 'member' ? formatNumber(v) : String(v ?? '—') });
    })));
    fill(this.box, h('table', { class: 'runs members', 'data-testid': 'members-table', 'data-sort': this.sort, 'data-order': this.order },
      h('thead', {}, h('tr', {}, head)), h('tbody', {}, body)));
  }

  open(r) {
    if (r.run_id) this.navigate(`#/runs/${encodeURIComponent(r.run_id)}`);
  }
}

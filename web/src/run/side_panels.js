// The run page's side column: the summary (figures of merit and how the run ended), the list of
// events (each a link to its moment) and the values of every channel at the cursor.
import { eventStyle, formatNumber } from '../channels.js';
import { h, fill } from '../dom.js';

export class SummaryPanel {
  constructor() {
    this.el = h('section', { class: 'card summary', 'aria-label': 'Summary', 'data-testid': 'summary' }, h('h3', { text: 'Summary' }), h('p', { class: 'muted', text: 'Appears when the run ends.' }));
  }

  render(summary, error, end) {
    const rows = Object.entries(summary || {}).map(([k, v]) => h('tr', {}, h('th', { scope: 'row', text: k.replace(/_/g, ' ') }), h('td', { text: formatNumber(v, 6) })));
    fill(this.el,
      h('h3', { text: 'Summary' }),
      error ? h('p', { class: 'error-text', text: `${error.code || 'error'}: ${error.message || ''}` }) : null,
      end && end.reason ? h('p', { class: 'muted', text: `ended: ${end.reason}${end.message ? ` — ${end.message}` : ''} at t = ${formatNumber(end.t)} s` }) : null,
      rows.length ? h('table', { class: 'kv' }, h('tbody', {}, rows)) : h('p', { class: 'muted', text: 'No figures of merit.' }),
    );
    this.el.dataset.ready = 'true';
  }
}

export class EventsPanel {
  // onPick(t): the person chose an event's moment.
  constructor(onPick) {
    this.onPick = onPick;
    this.el = h('section', { class: 'card events', 'aria-label': 'Events', 'data-testid': 'events' }, h('h3', { text: 'Events' }), h('p', { class: 'muted', text: 'None yet.' }));
  }

  render(list) {
    if (!list.length) return;
    fill(this.el,
      h('h3', { text: `Events (${list.length})` }),
      h('ol', { class: 'event-list' }, list.slice(0, 200).map((e) => {
        const st = eventStyle(e.type);
        const values = Object.entries(e.values || {}).map(([k, v]) => `${k} = ${formatNumber(v)}`).join(', ');
        const b = h('button', { type: 'button', class: 'linklike', title: 'Show this moment' },
          h('span', { class: 'swatch', style: `background:${st.color}` }), `t = ${formatNumber(e.t)} s · ${e.type}`, e.detail ? ` (${e.detail})` : '', values ? ` · ${values}` : '');
        b.addEventListener('click', () => this.onPick(e.t));
        return h('li', { 'data-event': e.type }, b);
      })),
    );
  }
}

// Rewriting the table on every live frame would cost more than the frame: while the cursor
// follows a live run it is rewritten at most every REFRESH_MS, and the row held back by that is
// written by catchUp() once the interval has passed, so the table ends on the newest row.
const REFRESH_MS = 200;

export class ValuesTable {
  constructor() {
    this.el = h('section', { class: 'card values', 'aria-label': 'Values at the cursor' }, h('h3', { text: 'Values at the cursor' }));
    this.last = -Infinity;
    this.pending = null;   // {store, i} held back by the interval
  }

  // throttle: the cursor is following a live run.
  show(store, i, throttle = false) {
    if (throttle && performance.now() - this.last <= REFRESH_MS) {
      this.pending = { store, i };
      return;
    }
    this.write(store, i);
  }

  get stale() {
    return this.pending !== null;
  }

  catchUp() {
    if (this.pending && performance.now() - this.last > REFRESH_MS) this.write(this.pending.store, this.pending.i);
  }

  // The table is built once per store; a slider move only rewrites its value cells.
  write(s, i) {
    this.last = performance.now();
    this.pending = null;
    if (this.cellsFor !== s) {
      this.cells = s.channels.map(() => h('td'));
      const rows = s.channels.map((c, k) => h('tr', { 'data-channel': c.name }, h('th', { scope: 'row', text: c.name }), this.cells[k], h('td', { class: 'muted', text: c.unit || '' })));
      fill(this.el, h('h3', { text: 'Values at the cursor' }), h('table', { class: 'kv values-table' }, h('tbody', {}, rows)));
      this.cellsFor = s;
    }
    this.cells.forEach((cell, k) => { cell.textContent = formatNumber(s.data[k][i], 6); });
  }
}

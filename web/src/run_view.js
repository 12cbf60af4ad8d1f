// One run's page: live over the WebSocket while it runs (animation, plots, pause/resume, speed,
// cancel, disturbances), then — or straight away for a stored run — replay with the time slider.
import { api, isFinished, ApiError } from './api.js';
import { RunStream } from './stream.js';
import { SeriesStore } from './series.js';
import { groupChannels, systemOf, eventStyle, formatNumber } from './channels.js';
import { PlotGrid } from './plots.js';
import { Timeline } from './replay.js';
import { createSystemView } from './views/index.js';
import { h, fill, statusBadge, toast, formatTime } from './dom.js';
import { measure, measureWithPlots } from './perf.js';

const PACE_SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10, 20];
const PLOT_REFRESH_MS = 250;

export class RunPage {
  constructor(root, runId, { scenarios = [], navigate } = {}) {
    this.root = root;
    this.id = runId;
    this.scenarios = scenarios;
    this.navigate = navigate;
    this.store = null;
    this.events = [];
    this.dirty = false;
    this.lastPlotRefresh = 0;
    this.destroyed = false;
    this.openedAt = performance.now();
    this.build();
    this.load().catch((e) => this.fail(e));
  }

  build() {
    this.head = h('div', { class: 'run-head' });
    this.liveBox = h('div', { class: 'live-controls card', hidden: true, role: 'group', 'aria-label': 'Live run controls' });
    this.anim = h('div', { class: 'anim card', 'data-testid': 'animation' });
    this.side = h('aside', { class: 'run-side' });
    this.timelineBox = h('div', { class: 'timeline-box card' });
    this.plotBox = h('div', { class: 'plots card', 'data-testid': 'plots' });
    fill(this.root, 
      this.head,
      this.liveBox,
      h('div', { class: 'run-body' }, this.anim, this.side),
      this.timelineBox,
      this.plotBox,
    );
    this.timeline = new Timeline(this.timelineBox, (t, quiet) => this.seek(t, quiet));
    this.plots = new PlotGrid(this.plotBox);
    this.summaryBox = h('section', { class: 'card summary', 'aria-label': 'Summary', 'data-testid': 'summary' }, h('h3', { text: 'Summary' }), h('p', { class: 'muted', text: 'Appears when the run ends.' }));
    this.valuesBox = h('section', { class: 'card values', 'aria-label': 'Values at the cursor' }, h('h3', { text: 'Values at the cursor' }));
    this.eventsBox = h('section', { class: 'card events', 'aria-label': 'Events', 'data-testid': 'events' }, h('h3', { text: 'Events' }), h('p', { class: 'muted', text: 'None yet.' }));
    this.side.append(this.summaryBox, this.eventsBox, this.valuesBox);
  }

  async load() {
    const run = await api.run(this.id);
    if (this.destroyed) return;
    this.run = run;
    this.system = systemOf(run);
    this.renderHead();
    if (isFinished(run.status)) await this.loadStored();
    else this.connect();
  }

  async loadStored() {
    const [store, events] = await Promise.all([api.samples(this.id), api.events(this.id).catch(() => [])]);
    if (this.destroyed) return;
    this.setupData(store);
    this.events = events;
    this.plots.setEvents(events);
    this.renderEvents();
    this.renderSummary(this.run.summary, this.run.error, this.run.end);
    this.timeline.setLive(false);
    this.timeline.setRange(store.length ? store.t[0] : 0, store.tEnd);
    this.timeline.seek(store.tEnd);
    this.plots.setCursor(null);
    measure('rollout:open-stored', this.openedAt);
  }

  setupData(store) {
    this.store = store;
    if (!this.view) this.view = createSystemView(this.system, this.anim);
    if (!this.view) fill(this.anim, h('p', { class: 'muted', text: `No animation for system "${this.system}".` }));
    if (this.view) this.view.setData(this.run, store);
    this.plots.setGroups(groupChannels(this.system, store.channels));
    this.plots.setSources([{ store, label: this.id }]);
    this.showCount();
  }

  showCount() {
    const n = this.store ? this.store.length : 0;
    this.root.dataset.samples = String(n);
    const c = this.head.querySelector('.sample-count');
    if (c) c.textContent = `${n} samples`;
  }

  connect() {
    cancelAnimationFrame(this.raf);  // a reconnect must not start a second redraw loop
    this.timeline.setLive(true);
    this.timeline.setFollow(true);
    this.stream = new RunStream(this.id, (kind, st) => this.onStream(kind, st));
    let last = 0;
    const tick = (now) => {
      if (this.destroyed) return;
      // ~30 redraws a second are plenty to watch, and halve the raster work of 60
      if (this.dirty && now - last > 30) {
        last = now;
        this.flush();
      }
      this.raf = requestAnimationFrame(tick);
    };
    this.raf = requestAnimationFrame(tick);
  }

  onStream(kind, st) {
    switch (kind) {
      case 'meta':
        this.run = { ...this.run, ...st.run };
        this.setupData(st.store);
        this.renderLiveControls(st);
        this.renderHead();
        break;
      case 'frames':
        this.dirty = true;
        break;
      case 'event':
        this.events = st.events;
        this.plots.setEvents(st.events);
        this.renderEvents();
        break;
      case 'status':
        this.run = { ...this.run, status: st.status || this.run.status, progress: st.progress };
        this.updateLiveState(st);
        this.updateProgress();
        break;
      case 'end':
        this.run = { ...this.run, status: st.status, summary: st.summary, end: st.endInfo };
        this.dirty = true;
        this.flush(true);
        this.liveBox.hidden = true;
        this.renderHead();
        this.renderSummary(st.summary, st.run && st.run.error, st.endInfo);
        this.timeline.setLive(false);
        this.plots.setCursor(null);
        this.stream.close();
        // A stored run is the reference; re-read it so the replay has every sample and event
        // (the stream delivers them exactly once, but a dropped subscriber misses some).
        api.run(this.id).then((run) => { this.run = run; this.renderHead(); this.renderSummary(run.summary, run.error, run.end); }).catch(() => {});
        break;
      case 'dropped':
        toast('The live stream fell behind and was dropped; reloading the stored run.', 'warn');
        this.reloadLater();
        break;
      case 'closed':
        if (!st.ended && !this.destroyed) this.reloadLater();
        break;
      case 'error':
        // a command the server refused (e.g. a disturbance of an unknown state)
        toast(st.error, 'error');
        break;
      case 'unauthorized':
        toast('Live controls need the server\'s access token.', 'error');
        break;
      default:
    }
  }

  reloadLater() {
    setTimeout(async () => {
      if (this.destroyed) return;
      try {
        const run = await api.run(this.id);
        this.run = run;
        this.renderHead();
        if (isFinished(run.status)) {
          this.liveBox.hidden = true;
          await this.loadStored();
        } else {
          this.connect();
        }
      } catch (e) {
        this.fail(e);
      }
    }, 500);
  }

  flush(force = false) {
    this.dirty = false;
    const s = this.store;
    if (!s) return;
    const t0 = performance.now();
    this.showCount();
    this.timeline.setRange(s.length ? s.t[0] : 0, s.tEnd);
    const now = performance.now();
    if (force || now - this.lastPlotRefresh > PLOT_REFRESH_MS) {
      this.lastPlotRefresh = now;
      this.plots.refresh();
      measureWithPlots('rollout:live-frame+plots', t0);
    } else {
      measureWithPlots('rollout:live-frame', t0);
    }
  }

  seek(t, quiet) {
    const s = this.store;
    if (!s || !s.length) return;
    const t0 = performance.now();
    const i = s.indexAtTime(t);
    if (this.view) this.view.render(i);
    const now = performance.now();
    if (!this.timeline.follow || !this.lastValues || now - this.lastValues > 200) {
      this.lastValues = now;
      this.renderValues(i);
    }
    this.plots.setCursor(this.timeline.follow ? null : t);
    this.root.dataset.cursor = String(i);
    void quiet;
    if (!this.timeline.follow) measureWithPlots('rollout:seek', t0);
  }

  // Status messages arrive many times a second: touch only the badge and the progress bar.
  updateProgress() {
    const r = this.run;
    const bar = this.head.querySelector('progress');
    if (bar) bar.value = Math.max(0, Math.min(1, Number(r.progress) || 0));
    const badge = this.head.querySelector('.badge');
    if (badge && badge.textContent !== r.status) {
      badge.textContent = r.status;
      badge.className = `badge status-${r.status}`;
    }
    this.head.dataset.status = r.status;
  }

  renderHead() {
    const r = this.run;
    const sc = this.scenarios.find((s) => s.id === r.scenario);
    const progress = Math.max(0, Math.min(1, Number(r.progress) || (isFinished(r.status) ? 1 : 0)));
    fill(this.head, 
      h('div', { class: 'run-title' },
        h('h2', {}, sc ? sc.title : r.scenario),
        h('div', { class: 'run-meta' },
          statusBadge(r.status),
          h('code', { text: r.id, title: 'run id' }),
          h('span', { text: `${r.scenario}` }),
          h('span', { text: `${r.mode || 'batch'}${r.mode === 'live' ? ` ×${r.speed ?? 1}` : ''}` }),
          r.seed !== undefined && r.seed !== null ? h('span', { text: `seed ${r.seed}` }) : null,
          r.label ? h('span', { class: 'label-tag', text: r.label }) : null,
          h('span', { class: 'muted', text: formatTime(r.created_at) }))),
      h('div', { class: 'run-actions' },
        h('progress', { max: '1', value: String(progress), 'aria-label': 'Progress', 'data-testid': 'progress' }),
        h('span', { class: 'sample-count', 'data-testid': 'sample-count', text: `${this.store ? this.store.length : 0} samples` }),
        h('a', { class: 'btn', href: api.csvUrl(r.id), download: `${r.id}.csv`, text: 'Download CSV' }),
        h('a', { class: 'btn', href: `#/compare?ids=${encodeURIComponent(r.id)}`, text: 'Compare…' }),
        h('a', { class: 'btn', href: `#/new?from=${encodeURIComponent(r.id)}`, text: 'Run again…' })),
    );
    this.head.dataset.status = r.status;
  }

  renderLiveControls(st) {
    // A second meta (the stream reopened with the token) keeps the controls, and the focus.
    if (this.pauseBtn && this.liveBox.contains(this.pauseBtn)) {
      this.liveBox.hidden = false;
      return;
    }
    const settable = st.settable || [];
    const speedSel = h('select', { id: 'live-speed', 'aria-label': 'Simulation speed' },
      PACE_SPEEDS.map((s) => h('option', { value: String(s), selected: Number(this.run.speed ?? 1) === s, text: `${s}× real time` })));
    speedSel.addEventListener('change', () => this.stream.pace(Number(speedSel.value)));
    const pauseBtn = h('button', { type: 'button', class: 'btn', 'data-action': 'pause', text: 'Pause' });
    pauseBtn.addEventListener('click', () => {
      if (this.paused) this.stream.resume(); else this.stream.pause();
    });
    const cancelBtn = h('button', { type: 'button', class: 'btn danger', 'data-action': 'cancel', text: 'Cancel run' });
    cancelBtn.addEventListener('click', () => {
      if (!this.stream.cancel()) api.cancelRun(this.id).catch((e) => toast(e.message, 'error'));
    });
    const stateSel = h('select', { id: 'disturb-state', 'aria-label': 'State to set' }, settable.map((n) => h('option', { value: n, text: n })));
    const valueIn = h('input', { id: 'disturb-value', type: 'text', inputmode: 'decimal', size: '8', 'aria-label': 'New value', placeholder: 'value' });
    const disturbForm = h('form', { class: 'disturb', 'aria-label': 'Disturbance' },
      h('span', { text: 'Set' }), stateSel, h('span', { text: 'to' }), valueIn,
      h('button', { type: 'submit', class: 'btn', text: 'now' }),
      h('span', { class: 'field-error', 'data-field': 'disturb' }));
    disturbForm.addEventListener('submit', (ev) => {
      ev.preventDefault();
      const v = Number(valueIn.value.trim());
      const err = disturbForm.querySelector('.field-error');
      if (valueIn.value.trim() === '' || !Number.isFinite(v)) {
        err.textContent = 'must be a number';
        valueIn.setAttribute('aria-invalid', 'true');
        return;
      }
      err.textContent = '';
      valueIn.removeAttribute('aria-invalid');
      this.stream.disturb({ [stateSel.value]: v });
      toast(`Set ${stateSel.value} to ${v}`);
    });
    this.pauseBtn = pauseBtn;
    fill(this.liveBox, 
      h('div', { class: 'live-row' }, pauseBtn, h('label', { for: 'live-speed', text: 'Speed' }), speedSel, cancelBtn,
        h('span', { class: 'live-state', 'data-testid': 'live-state', text: 'running' })),
      settable.length && this.run.mode === 'live' ? disturbForm : null,
    );
    this.liveBox.hidden = false;
    if (this.run.mode !== 'live') {
      pauseBtn.hidden = true;
      speedSel.disabled = true;
    }
  }

  updateLiveState(st) {
    this.paused = st.paused;
    if (this.pauseBtn) {
      this.pauseBtn.textContent = st.paused ? 'Resume' : 'Pause';
      this.pauseBtn.dataset.action = st.paused ? 'resume' : 'pause';
    }
    const ls = this.liveBox.querySelector('[data-testid=live-state]');
    if (ls) ls.textContent = `${st.paused ? 'paused' : st.status || 'running'}${st.speed ? ` · ${st.speed}×` : ''}`;
    const sel = this.liveBox.querySelector('#live-speed');
    if (sel && st.speed && document.activeElement !== sel) sel.value = String(st.speed);
  }

  renderSummary(summary, error, end) {
    const rows = Object.entries(summary || {}).map(([k, v]) => h('tr', {}, h('th', { scope: 'row', text: k.replace(/_/g, ' ') }), h('td', { text: formatNumber(v, 6) })));
    fill(this.summaryBox, 
      h('h3', { text: 'Summary' }),
      error ? h('p', { class: 'error-text', text: `${error.code || 'error'}: ${error.message || ''}` }) : null,
      end && end.reason ? h('p', { class: 'muted', text: `ended: ${end.reason}${end.message ? ` — ${end.message}` : ''} at t = ${formatNumber(end.t)} s` }) : null,
      rows.length ? h('table', { class: 'kv' }, h('tbody', {}, rows)) : h('p', { class: 'muted', text: 'No figures of merit.' }),
    );
    this.summaryBox.dataset.ready = 'true';
  }

  renderEvents() {
    const list = this.events;
    if (!list.length) return;
    fill(this.eventsBox, 
      h('h3', { text: `Events (${list.length})` }),
      h('ol', { class: 'event-list' }, list.slice(0, 200).map((e) => {
        const st = eventStyle(e.type);
        const values = Object.entries(e.values || {}).map(([k, v]) => `${k} = ${formatNumber(v)}`).join(', ');
        const b = h('button', { type: 'button', class: 'linklike', title: 'Show this moment' },
          h('span', { class: 'swatch', style: `background:${st.color}` }), `t = ${formatNumber(e.t)} s · ${e.type}`, e.detail ? ` (${e.detail})` : '', values ? ` · ${values}` : '');
        b.addEventListener('click', () => { this.timeline.setFollow(false); this.timeline.seek(e.t); });
        return h('li', { 'data-event': e.type }, b);
      })),
    );
  }

  // The table is built once per store; a slider move only rewrites its value cells.
  renderValues(i) {
    const s = this.store;
    if (!s) return;
    if (this.valueCellsFor !== s) {
      this.valueCells = s.channels.map(() => h('td'));
      const rows = s.channels.map((c, k) => h('tr', { 'data-channel': c.name }, h('th', { scope: 'row', text: c.name }), this.valueCells[k], h('td', { class: 'muted', text: c.unit || '' })));
      fill(this.valuesBox, h('h3', { text: 'Values at the cursor' }), h('table', { class: 'kv values-table' }, h('tbody', {}, rows)));
      this.valueCellsFor = s;
    }
    this.valueCells.forEach((cell, k) => { cell.textContent = formatNumber(s.data[k][i], 6); });
  }

  fail(e) {
    const msg = e instanceof ApiError && e.status === 404 ? `Run ${this.id} was not found.` : `Could not load the run: ${e.message}`;
    fill(this.root, h('div', { class: 'card error-text', role: 'alert', text: msg }));
  }

  destroy() {
    this.destroyed = true;
    cancelAnimationFrame(this.raf);
    if (this.stream) this.stream.close();
    this.timeline.destroy();
    this.plots.destroy();
    if (this.view) this.view.destroy();
  }
}

export { SeriesStore };

// One run's page: live over the WebSocket while it runs (animation, plots, pause/resume, speed,
// cancel, disturbances), then — or straight away for a stored run — replay with the time slider.
// The page holds the run's data and its stream and routes them to the parts that show them
// (run/): header, live controls, system animation, summary, events, values table, plots.
import { api, isFinished, ApiError } from './api.js';
import { RunStream } from './stream.js';
import { SeriesStore } from './series.js';
import { systemOf } from './channels.js';
import { Timeline } from './replay.js';
import { h, fill, toast } from './dom.js';
import { measure, measureWithPlots } from './perf.js';
import { RunHead } from './run/head.js';
import { LiveControls } from './run/live_controls.js';
import { SystemPanel } from './run/system_panel.js';
import { SummaryPanel, EventsPanel, ValuesTable } from './run/side_panels.js';
import { PlotsPanel } from './run/plots_panel.js';
import { storedRunData } from './run_open.js';

export class RunPage {
  // early: the requests the router started for this run (run_open.js requestRunOpen), or null.
  constructor(root, runId, { scenarios = [], navigate, early = null } = {}) {
    this.root = root;
    this.id = runId;
    this.navigate = navigate;
    this.early = early;
    this.store = null;
    this.events = [];
    this.dirty = false;
    this.destroyed = false;
    this.openedAt = performance.now();
    this.build(scenarios);
    this.load().catch((e) => this.fail(e));
  }

  build(scenarios) {
    this.head = new RunHead(scenarios);
    this.controls = new LiveControls({
      pace: (speed) => this.stream.pace(speed),
      pause: () => this.stream.pause(),
      resume: () => this.stream.resume(),
      cancel: () => { if (!this.stream.cancel()) api.cancelRun(this.id).catch((e) => toast(e.message, 'error')); },
      disturb: (set) => this.stream.disturb(set),
    });
    this.system = new SystemPanel();
    this.summary = new SummaryPanel();
    this.eventsPanel = new EventsPanel((t) => { this.timeline.setFollow(false); this.timeline.seek(t); });
    this.values = new ValuesTable();
    this.plots = new PlotsPanel();
    const timelineBox = h('div', { class: 'timeline-box card' });
    fill(this.root,
      this.head.el,
      this.controls.el,
      h('div', { class: 'run-body' }, this.system.el, h('aside', { class: 'run-side' }, this.summary.el, this.eventsPanel.el, this.values.el)),
      timelineBox,
      this.plots.el,
    );
    this.timeline = new Timeline(timelineBox, (t) => this.seek(t));
  }

  async load() {
    const { early } = this;
    let run;
    try {
      run = await (early ? early.run : api.run(this.id));
    } catch (e) {
      if (early) early.abort();
      throw e;
    }
    if (this.destroyed) return;
    this.run = run;
    this.renderHead();
    if (isFinished(run.status)) {
      await this.loadStored(early);
    } else {
      // a running run is shown from its live stream; what the early requests would bring is a
      // prefix of it
      if (early) early.abort();
      this.connect();
    }
  }

  // early: the router's requests (used where they are complete: run_open.js), or null.
  async loadStored(early = null) {
    const tFetch = performance.now();
    const [store, events] = await storedRunData(this.id, this.run, early);
    if (this.destroyed) return;
    measure('rollout:open-fetch+decode', tFetch);
    const tSetup = performance.now();
    this.setupData(store);
    measure('rollout:open-setup', tSetup);
    this.setEvents(events);
    this.summary.render(this.run.summary, this.run.error, this.run.end);
    this.timeline.setLive(false);
    this.timeline.setRange(store.length ? store.t[0] : 0, store.tEnd);
    this.timeline.seek(store.tEnd);
    this.plots.setCursor(null);
    measure('rollout:open-stored', this.openedAt);
  }

  // live: {dt} while the run's rows are still arriving (dt: the sample spacing).
  setupData(store, live = null) {
    this.store = store;
    const system = systemOf(this.run);
    this.system.setData(system, this.run, store);
    this.plots.setData(system, store, this.id, live);
    this.showCount();
  }

  setEvents(events) {
    this.events = events;
    this.plots.setEvents(events);
    this.eventsPanel.render(events);
  }

  renderHead() {
    this.head.render(this.run, this.store ? this.store.length : 0);
  }

  showCount() {
    const n = this.store ? this.store.length : 0;
    this.root.dataset.samples = String(n);
    this.root.dataset.tLast = n ? String(this.store.tEnd) : '';
    this.head.setCount(n);
  }

  connect() {
    cancelAnimationFrame(this.raf);  // a reconnect must not start a second redraw loop
    this.timeline.setLive(true);
    this.timeline.setFollow(true);
    this.stream = new RunStream(this.id, (kind, st) => this.onStream(kind, st));
    let last = 0;
    const tick = (now) => {
      if (this.destroyed) return;
      // ~30 redraws a second are plenty to watch, and halve the raster work of 60. A plot or
      // values refresh held back by its interval runs once the interval allows, so what stopped
      // arriving (a paused run) is still drawn to its last row.
      if ((this.dirty || this.plots.stale || this.values.stale) && now - last > 30) {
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
        this.setupData(st.store, { dt: st.outputDt });
        this.controls.show(this.run, st.settable);
        this.renderHead();
        break;
      case 'frames':
        this.dirty = true;
        break;
      case 'event':
        this.setEvents(st.events);
        break;
      case 'status':
        this.run = { ...this.run, status: st.status || this.run.status, progress: st.progress };
        this.controls.setState(st);
        this.head.setProgress(this.run);
        break;
      case 'end':
        this.run = { ...this.run, status: st.status, summary: st.summary, end: st.endInfo };
        this.dirty = true;
        this.flush(true);
        this.controls.hide();
        this.renderHead();
        this.summary.render(st.summary, st.run && st.run.error, st.endInfo);
        this.timeline.setLive(false);
        this.plots.setCursor(null);
        this.stream.close();
        // A stored run is the reference; re-read it so the replay has every sample and event
        // (the stream delivers them exactly once, but a dropped subscriber misses some).
        api.run(this.id).then((run) => { this.run = run; this.renderHead(); this.summary.render(run.summary, run.error, run.end); }).catch(() => {});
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
          this.controls.hide();
          await this.loadStored();
        } else {
          this.connect();
        }
      } catch (e) {
        this.fail(e);
      }
    }, 500);
  }

  // One live frame: the new rows' count and time range, then whatever the intervals allow of the
  // values table and the plots.
  flush(force = false) {
    const s = this.store;
    if (!s) return;
    const t0 = performance.now();
    if (this.dirty) {
      this.dirty = false;
      this.plots.markStale();
      this.showCount();
      this.timeline.setRange(s.length ? s.t[0] : 0, s.tEnd);
    }
    this.values.catchUp();
    if (this.plots.refreshIfDue(force)) measureWithPlots('rollout:live-frame+plots', t0);
    else measureWithPlots('rollout:live-frame', t0);
  }

  seek(t) {
    const s = this.store;
    if (!s || !s.length) return;
    const t0 = performance.now();
    const i = s.indexAtTime(t);
    this.system.render(i);
    this.values.show(s, i, this.timeline.follow);
    this.plots.setCursor(this.timeline.follow ? null : t);
    this.root.dataset.cursor = String(i);
    if (!this.timeline.follow) measureWithPlots('rollout:seek', t0);
  }

  fail(e) {
    const msg = e instanceof ApiError && e.status === 404 ? `Run ${this.id} was not found.` : `Could not load the run: ${e.message}`;
    fill(this.root, h('div', { class: 'card error-text', role: 'alert', text: msg }));
  }

  destroy() {
    this.destroyed = true;
    if (this.early) this.early.abort();
    cancelAnimationFrame(this.raf);
    if (this.stream) this.stream.close();
    this.timeline.destroy();
    this.plots.destroy();
    this.system.destroy();
  }
}

export { SeriesStore };

// WebSocket clients (API.md, WebSocket): one run's stream, and the lifecycle stream that keeps
// the history list live. reduceStream is the pure part: it folds server messages into a run's
// view state, so the same code serves live runs, late joiners and the unit tests.
import { SeriesStore } from './series.js';
import { withTokenQuery, requestToken, getToken } from './token.js';
import { measure } from './perf.js';

export function initialStreamState() {
  return { run: null, channels: null, store: null, events: [], settable: [], outputDt: null, status: null, paused: false, speed: null, progress: 0, ended: false, summary: null, endInfo: null, dropped: false, seen: 0 };
}

// Applies one server->client message; returns the same (mutated) state and what changed.
export function reduceStream(state, msg) {
  state.seen += 1;
  switch (msg && msg.type) {
    case 'meta': {
      state.run = msg.run || state.run;
      const channels = msg.channels || (msg.layout && msg.layout.channels) || [];
      // A second meta (reconnect) restarts the history the server is about to resend.
      state.channels = channels;
      state.store = new SeriesStore(channels);
      state.events = [];
      state.settable = msg.settable_states || (msg.layout && msg.layout.settable_states) || [];
      state.outputDt = msg.output_dt ?? (msg.layout && msg.layout.output_dt) ?? null;
      state.tEnd = msg.t_end ?? (msg.layout && msg.layout.t_end) ?? null;
      if (state.run) state.status = state.run.status;
      return 'meta';
    }
    case 'frames':
      if (state.store && Array.isArray(msg.rows)) state.store.append(msg.rows);
      return 'frames';
    case 'event':
      if (msg.event) state.events.push(msg.event);
      return 'event';
    case 'status':
      if (msg.status !== undefined) state.status = typeof msg.status === 'string' ? msg.status : state.status;
      if (msg.progress !== undefined) state.progress = msg.progress;
      if (msg.paused !== undefined) state.paused = !!msg.paused;
      if (msg.speed !== undefined) state.speed = msg.speed;
      return 'status';
    case 'end':
      state.ended = true;
      state.status = msg.status || state.status;
      state.summary = msg.summary || null;
      state.endInfo = msg.end || null;
      state.paused = false;
      if (state.run) state.run = { ...state.run, status: state.status, summary: state.summary };
      return 'end';
    case 'dropped':
      state.dropped = true;
      return 'dropped';
    case 'error':
      state.error = msg.message || msg.detail || 'stream error';
      return 'error';
    default:
      return null;
  }
}

export function wsUrl(path, loc = globalThis.location) {
  const proto = loc.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${loc.host}${path}`;
}

// One run's stream. onChange(kind, state) after each message; the socket closes itself after
// `end`. Client->server commands: pace, pause, resume, disturb, cancel. The server answers every
// command with an `ack` or an `error`, in order; an "unauthorized" error means the socket was
// opened without the bearer token, so the stream asks for it, reopens with ?token= (the server
// replays the history after a new `meta`) and sends the refused commands again.
export class RunStream {
  constructor(runId, onChange) {
    this.path = `/api/runs/${encodeURIComponent(runId)}/stream`;
    this.state = initialStreamState();
    this.onChange = onChange;
    this.closed = false;
    this.inFlight = [];   // commands sent and not yet answered, oldest first
    this.retry = [];      // commands to send again once the socket has the token
    this.open();
  }

  open() {
    const ws = new WebSocket(wsUrl(withTokenQuery(this.path)));
    this.ws = ws;
    this.inFlight = [];
    ws.onopen = () => {
      const again = this.retry;
      this.retry = [];
      for (const m of again) this.send(m);
    };
    ws.onmessage = (ev) => {
      const t0 = performance.now();
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch {
        return;
      }
      this.handle(msg);
      measure(`rollout:ws-${msg && msg.type}`, t0);
    };
    ws.onclose = () => {
      if (ws !== this.ws) return;  // a socket replaced by reauthorize()
      if (!this.closed) this.onChange('closed', this.state);
      this.closed = true;
    };
    ws.onerror = () => {};
  }

  handle(msg) {
    if (msg && (msg.type === 'ack' || msg.type === 'error')) {
      const cmd = this.inFlight.shift();
      if (msg.type === 'error' && msg.code === 'unauthorized' && cmd) {
        this.retry.push(cmd);
        this.reauthorize();
        return;
      }
    }
    const kind = reduceStream(this.state, msg);
    if (kind) this.onChange(kind, this.state);
  }

  async reauthorize() {
    if (this.reauthorizing) return;
    this.reauthorizing = true;
    const had = getToken();
    const token = await requestToken({ rejected: !!had });
    this.reauthorizing = false;
    if (this.closed) return;
    if (!token) {
      this.retry = [];
      this.onChange('unauthorized', this.state);
      return;
    }
    const old = this.ws;
    this.open();
    try {
      old.close();
    } catch {
      /* already closed */
    }
  }

  send(msg) {
    if (this.ws.readyState === WebSocket.OPEN) {
      this.ws.send(JSON.stringify(msg));
      this.inFlight.push(msg);
      return true;
    }
    return false;
  }

  pace(speed) { return this.send({ type: 'pace', speed }); }
  pause() { return this.send({ type: 'pause' }); }
  resume() { return this.send({ type: 'resume' }); }
  disturb(set) { return this.send({ type: 'disturb', set }); }
  cancel() { return this.send({ type: 'cancel' }); }

  close() {
    this.closed = true;
    try {
      this.ws.close();
    } catch {
      /* already closed */
    }
  }
}

// GET /api/stream: run lifecycle announcements. Reconnects with a growing delay.
export class LifecycleStream {
  constructor(onMessage) {
    this.onMessage = onMessage;
    this.delay = 1000;
    this.stopped = false;
    this.connect();
  }

  connect() {
    if (this.stopped) return;
    try {
      this.ws = new WebSocket(wsUrl('/api/stream'));
    } catch {
      this.retry();
      return;
    }
    this.ws.onopen = () => (this.delay = 1000);
    this.ws.onmessage = (ev) => {
      try {
        this.onMessage(JSON.parse(ev.data));
      } catch {
        /* not JSON: ignore */
      }
    };
    this.ws.onclose = () => this.retry();
    this.ws.onerror = () => {};
  }

  retry() {
    if (this.stopped) return;
    setTimeout(() => this.connect(), this.delay);
    this.delay = Math.min(this.delay * 2, 15000);
  }

  stop() {
    this.stopped = true;
    if (this.ws) this.ws.close();
  }
}

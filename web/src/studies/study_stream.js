// WS /api/studies/{id}/stream: meta (the study), progress (counts, progress), member (one
// finished, with its varied values and summary), end. reduceStudy folds the messages into the
// study page's state (pure, unit-tested); StudyStream is the socket, reopened with a growing
// delay if it drops before `end` (the server starts again with meta).
import { wsUrl } from '../stream.js';
import { withTokenQuery } from '../token.js';

export function initialStudyState(study = null) {
  return { study, counts: (study && study.counts) || {}, progress: (study && study.progress) || 0, status: study && study.status, members: new Map(), ended: false };
}

// A member message -> a members-table row {member, run_id, status, <varied>, <figures>}. varied
// and summary may be objects by name or [{name, value}] lists.
export function memberRow(msg) {
  const row = { member: msg.member, run_id: msg.run_id, status: msg.status };
  for (const part of [msg.varied, msg.summary]) {
    if (Array.isArray(part)) for (const e of part) row[e.name] = e.value;
    else if (part && typeof part === 'object') Object.assign(row, part);
  }
  return row;
}

const DONE = new Set(['succeeded', 'failed', 'cancelled']);

// Applies one message; returns what changed ('meta', 'progress', 'member', 'end') or null.
export function reduceStudy(state, msg) {
  switch (msg && msg.type) {
    case 'meta':
      if (msg.study) {
        state.study = msg.study;
        state.counts = msg.study.counts || state.counts;
        state.progress = msg.study.progress ?? state.progress;
        state.status = msg.study.status || state.status;
      }
      return 'meta';
    case 'progress':
      if (msg.counts) state.counts = msg.counts;
      if (typeof msg.progress === 'number') state.progress = msg.progress;
      if (msg.status) state.status = msg.status;
      else if (state.status === 'queued' && (msg.counts?.running || msg.progress > 0)) state.status = 'running';
      return 'progress';
    case 'member':
      state.members.set(msg.member, memberRow(msg));
      return 'member';
    case 'end':
      state.ended = true;
      if (msg.study) state.study = msg.study;
      state.status = msg.status || (msg.study && msg.study.status) || state.status;
      if (msg.counts || (msg.study && msg.study.counts)) state.counts = msg.counts || msg.study.counts;
      if (DONE.has(state.status) && state.status !== 'cancelled') state.progress = 1;
      return 'end';
    default:
      return null;
  }
}

export class StudyStream {
  constructor(studyId, state, onChange) {
    this.path = `/api/studies/${encodeURIComponent(studyId)}/stream`;
    this.state = state;
    this.onChange = onChange;
    this.delay = 500;
    this.stopped = false;
    this.connect();
  }

  connect() {
    if (this.stopped) return;
    const ws = new WebSocket(wsUrl(withTokenQuery(this.path)));
    this.ws = ws;
    ws.onopen = () => (this.delay = 500);
    ws.onmessage = (ev) => {
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch {
        return;
      }
      const kind = reduceStudy(this.state, msg);
      if (kind) this.onChange(kind, this.state, msg);
    };
    ws.onclose = () => {
      if (this.stopped || this.state.ended) return;
      setTimeout(() => this.connect(), this.delay);
      this.delay = Math.min(this.delay * 2, 10000);
    };
    ws.onerror = () => {};
  }

  stop() {
    this.stopped = true;
    if (this.ws) this.ws.close();
  }
}

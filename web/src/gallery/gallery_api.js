// The REST calls of the Gallery page: the catalogue (GET /api/figures), an entry's latest stored
// result (found by its label "figure:<id>", newest first), its submission (the entry's request
// body unchanged plus the label; a full queue, 429, is waited out and retried) and the samples
// its channel plots read. Thin wrappers over api.js's request.
import { request, buildQuery, parseSamples, ApiError, isFinished } from '../api.js';
import { studiesApi } from '../studies/studies_api.js';

export const labelOf = (entry) => `figure:${entry.id}`;
export const kindOf = (entry) => (entry.study ? 'study' : 'run');

// How long to wait before trying a full queue again when the answer names no Retry-After.
const RETRY_MS = 1000;
const RETRY_MAX_MS = 10000;

export async function figures() {
  const doc = await request('GET', '/api/figures');
  return (doc && doc.figures) || [];
}

// The newest stored run or study labelled for the entry, or null.
export async function latestRecord(entry) {
  const kind = kindOf(entry);
  const doc = await request('GET', `/api/${kind === 'run' ? 'runs' : 'studies'}${buildQuery({ label: labelOf(entry), limit: 1 })}`);
  const list = (doc && (kind === 'run' ? doc.runs : doc.studies)) || [];
  return list[0] || null;
}

export function getRecord(kind, id) {
  return kind === 'run' ? request('GET', `/api/runs/${encodeURIComponent(id)}`) : studiesApi.get(id);
}

export const memberRows = (studyId) => studiesApi.allMembers(studyId);

// Runs and studies end in the same four statuses.
export const isDone = (kind, record) => isFinished(record.status);

// A Retry-After header (seconds) in ms; absent or unreadable: null.
function retryAfterMs(e) {
  const s = e.retryAfter;
  return s && Number.isFinite(Number(s)) ? Number(s) * 1000 : null;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Submits the entry; while the server's queue is full (429) waits and tries again, longer each
// time up to RETRY_MAX_MS. onWait(ms) reports each wait; stop() true gives up (page left).
export async function submitEntry(entry, { onWait = () => {}, stop = () => false } = {}) {
  const kind = kindOf(entry);
  const body = { ...(entry.run || entry.study), label: labelOf(entry) };
  let wait = RETRY_MS;
  for (;;) {
    try {
      return await request('POST', kind === 'run' ? '/api/runs' : '/api/studies', body);
    } catch (e) {
      if (!(e instanceof ApiError) || e.status !== 429 || stop()) throw e;
      const ms = retryAfterMs(e) ?? wait;
      onWait(ms);
      await sleep(ms);
      wait = Math.min(wait * 2, RETRY_MAX_MS);
    }
  }
}

// One run's channels, every `every`-th row, as a SeriesStore.
export async function samples(runId, channels, every) {
  return parseSamples(await request('GET', `/api/runs/${encodeURIComponent(runId)}/samples${buildQuery({ format: 'json', channels: channels.join(','), every })}`));
}

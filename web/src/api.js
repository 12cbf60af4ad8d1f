// The REST client (API.md): thin fetch wrappers plus the pure helpers that shape queries and read
// problem+json errors (RFC 9457). No DOM; `fetch` is the platform's.
import { SeriesStore } from './series.js';
import { authHeaders, getToken, requestToken } from './token.js';
import { ARROW_MEDIA_TYPE, loadArrow, readArrowSamples } from './samples_load.js';

// The form the viewer reads a stored run's samples in for its plots and replay (samples_load.js):
// the Arrow IPC stream, whose columns are adopted as they arrive where JSON is megabytes of text to
// parse (BENCHMARKS.md, Viewer). What reads a few values or a thinned selection (studies, gallery)
// asks for JSON.
export const STORED_SAMPLES_FORMAT = 'arrow';

export class ApiError extends Error {
  constructor(status, problem, fallback) {
    super((problem && (problem.detail || problem.title)) || fallback || `HTTP ${status}`);
    this.status = status;
    this.problem = problem || null;
    this.retryAfter = null;
  }

  // [{pointer, message}] of a problem document (may be empty).
  get fieldErrors() {
    return problemFieldErrors(this.problem);
  }
}

export function problemFieldErrors(problem) {
  if (!problem || !Array.isArray(problem.errors)) return [];
  return problem.errors
    .filter((e) => e && typeof e === 'object')
    .map((e) => ({ pointer: String(e.pointer ?? e.field ?? ''), message: String(e.message ?? e.detail ?? 'invalid') }));
}

// RFC 6901: "/params/q0/2" -> ["params", "q0", "2"].
export function pointerTokens(pointer) {
  if (!pointer || pointer === '/') return [];
  return pointer.replace(/^\//, '').split('/').map((t) => t.replace(/~1/g, '/').replace(/~0/g, '~'));
}

// The form field a pointer names: "/params/rho_n" -> "params.rho_n", "/params/q0/2" ->
// "params.q0" (element 2 of a vector field), "/speed" -> "speed", "" -> null (whole request).
export function fieldForPointer(pointer) {
  const t = pointerTokens(pointer);
  if (!t.length) return null;
  if (t[0] === 'params') return t.length > 1 ? `params.${t[1]}` : 'params';
  return t[0];
}

// {scenario: "a", status: "", limit: 20} -> "?scenario=a&limit=20" (empty values dropped).
export function buildQuery(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params || {})) {
    if (v === undefined || v === null || v === '') continue;
    q.set(k, String(v));
  }
  const s = q.toString();
  return s ? `?${s}` : '';
}

// Local calendar days as date inputs give them ("2024-05-01") -> the server's created_from
// (inclusive) and created_to (exclusive) in unix ms, so "to" covers the whole of its day.
export function dayRange(from, to) {
  const day = (s) => {
    const m = /^(\d{4})-(\d{2})-(\d{2})$/.exec(s || '');
    return m ? new Date(Number(m[1]), Number(m[2]) - 1, Number(m[3])) : null;
  };
  const out = {};
  const a = day(from);
  const b = day(to);
  if (a) out.created_from = a.getTime();
  if (b) {
    b.setDate(b.getDate() + 1);
    out.created_to = b.getTime();
  }
  return out;
}

// Samples in JSON, as the server may shape them: {channels, rows} (rows [t, ...]), or
// {channels, columns} / {channels, data} (one array per channel), or {t: [...], x: [...]}.
// channels may be names or {name, unit, description}. Returns a SeriesStore.
export function parseSamples(doc) {
  if (!doc || typeof doc !== 'object') throw new Error('samples: not an object');
  const channels = doc.channels || (doc.meta && doc.meta.channels);
  if (Array.isArray(channels)) {
    if (Array.isArray(doc.rows)) return SeriesStore.fromRows(channels, doc.rows);
    const cols = doc.columns || doc.data;
    if (Array.isArray(cols)) return SeriesStore.fromColumns(channels, cols);
    if (cols && typeof cols === 'object') {
      const names = channels.map((c) => (typeof c === 'string' ? c : c.name));
      return SeriesStore.fromColumns(channels, names.map((n) => cols[n] || []));
    }
  }
  if (Array.isArray(doc.t)) {
    const names = ['t', ...Object.keys(doc).filter((k) => k !== 't' && Array.isArray(doc[k]))];
    return SeriesStore.fromColumns(names, names.map((n) => doc[n]));
  }
  throw new Error('samples: unknown layout');
}

// Events may come as an array or {events: [...]}.
export function parseEvents(doc) {
  const list = Array.isArray(doc) ? doc : (doc && Array.isArray(doc.events) ? doc.events : []);
  return list.map((e) => ({ t: Number(e.t), type: String(e.type), detail: e.detail || '', values: e.values || {} }));
}

export function parseRunList(doc) {
  if (Array.isArray(doc)) return { runs: doc, next_cursor: null };
  return { runs: (doc && (doc.runs || doc.items)) || [], next_cursor: (doc && (doc.next_cursor ?? doc.next)) || null };
}

export function isFinished(status) {
  return ['succeeded', 'failed', 'cancelled', 'interrupted'].includes(status);
}

// A 401 (the server runs with --token) asks for the token and repeats the request with it; a
// refused token asks again, until the person declines (then the 401 is the caller's error).
// signal: an AbortSignal that stops the request (and the reading of its body).
export async function request(method, path, body, { accept = 'application/json', read = readBody, signal } = {}) {
  for (let attempt = 0; ; attempt++) {
    const sent = getToken();
    const res = await send(method, path, body, sent, accept, signal);
    if (res.status === 401 && attempt < 5) {
      const token = await requestToken({ rejected: !!sent });
      if (token) continue;
    }
    return read(res);
  }
}

function send(method, path, body, token, accept, signal) {
  const init = { method, headers: { Accept: `${accept}, application/problem+json`, ...authHeaders(method, token) } };
  if (signal) init.signal = signal;
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  return fetch(path, init);
}

async function readBody(res) {
  const text = await res.text();
  let doc = null;
  if (text) {
    try {
      doc = JSON.parse(text);
    } catch {
      doc = null;
    }
  }
  if (!res.ok) {
    const err = new ApiError(res.status, doc, text.slice(0, 200));
    // a full queue (429) says when to try again
    err.retryAfter = res.headers.get('Retry-After');
    throw err;
  }
  return doc;
}

// A samples response in the form it says it has (Content-Type): Arrow bytes or JSON; an error
// (problem+json) is thrown as an ApiError whichever form was asked for. expectedRows: how long to
// make the Arrow columns (samples_load.js), if known.
async function readSamples(res, expectedRows) {
  const type = res.headers.get('Content-Type') || '';
  if (res.ok && type.startsWith(ARROW_MEDIA_TYPE)) return readArrowSamples(res, { expectedRows });
  return parseSamples(await readBody(res));
}

function samplesPath(id, format) {
  return `/api/runs/${encodeURIComponent(id)}/samples?format=${format}`;
}

export const api = {
  health: () => request('GET', '/api/health'),
  scenarios: async () => {
    const doc = await request('GET', '/api/scenarios');
    return Array.isArray(doc) ? doc : (doc && doc.scenarios) || [];
  },
  scenario: (id) => request('GET', `/api/scenarios/${encodeURIComponent(id)}`),
  submitRun: (req) => request('POST', '/api/runs', req),
  listRuns: async (filters) => parseRunList(await request('GET', `/api/runs${buildQuery(filters)}`)),
  run: (id) => request('GET', `/api/runs/${encodeURIComponent(id)}`),
  samples: async (id) => parseSamples(await request('GET', samplesPath(id, 'json'))),
  // A stored run's samples for plotting (STORED_SAMPLES_FORMAT), as a SeriesStore.
  // The viewer benchmark compares the forms in one sitting by setting __rolloutSamplesFormat.
  // expectedRows: the run's row count if known (a number, or a function read when the first rows
  // arrive), only to size the columns.
  storedSamples: (id, format = globalThis.__rolloutSamplesFormat || STORED_SAMPLES_FORMAT, { signal, expectedRows } = {}) => {
    // apache-arrow's modules load while the server writes the samples, not after
    if (format === 'arrow') loadArrow().catch(() => {});
    return request('GET', samplesPath(id, format), undefined, { accept: format === 'arrow' ? ARROW_MEDIA_TYPE : 'application/json', read: (res) => readSamples(res, expectedRows), signal });
  },
  events: async (id, { signal } = {}) => parseEvents(await request('GET', `/api/runs/${encodeURIComponent(id)}/events`, undefined, { signal })),
  cancelRun: (id) => request('POST', `/api/runs/${encodeURIComponent(id)}/cancel`),
  deleteRun: (id) => request('DELETE', `/api/runs/${encodeURIComponent(id)}`),
  csvUrl: (id) => `/api/runs/${encodeURIComponent(id)}/samples?format=csv`,
};

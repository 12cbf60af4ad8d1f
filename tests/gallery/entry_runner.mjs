// Submits one gallery entry to a running rollout-server exactly as a client does (the request
// body unchanged, plus "label": "figure:<id>"), waits until it has finished and returns the rows
// its checks see (web/src/gallery/claims.js). Polls: a batch run or study needs no stream.
import { rowsOfRun, rowsOfStudy } from '../../web/src/gallery/claims.js';

const RUN_DONE = new Set(['succeeded', 'failed', 'cancelled', 'interrupted']);
const STUDY_DONE = new Set(['succeeded', 'failed', 'cancelled']);
const POLL_MS = 150;

async function api(base, path, body) {
  const init = body === undefined ? {} : { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) };
  const res = await fetch(base + path, init);
  const text = await res.text();
  let json = null;
  try {
    json = text ? JSON.parse(text) : null;
  } catch {
    json = { raw: text };
  }
  return { status: res.status, body: json };
}

async function pollUntil(fetchOne, done, deadline, what) {
  for (;;) {
    const r = await fetchOne();
    if (r.status !== 200) throw new Error(`${what}: HTTP ${r.status} ${JSON.stringify(r.body)}`);
    if (done(r.body)) return r.body;
    if (Date.now() > deadline) throw new Error(`${what} did not finish in time (status ${r.body.status})`);
    await new Promise((resolve) => setTimeout(resolve, POLL_MS));
  }
}

// Every member row of a study, following the cursor.
async function memberRows(base, id) {
  const rows = [];
  let cursor = null;
  do {
    const q = `format=json&limit=1000${cursor ? `&cursor=${encodeURIComponent(cursor)}` : ''}`;
    const r = await api(base, `/api/studies/${id}/members?${q}`);
    if (r.status !== 200) throw new Error(`members of study ${id}: HTTP ${r.status} ${JSON.stringify(r.body)}`);
    rows.push(...r.body.rows);
    cursor = r.body.next_cursor;
  } while (cursor);
  return rows;
}

// Submits the entry; returns a function that waits for it: {kind, id, record, rows}.
export async function submitEntry(base, entry, label = `figure:${entry.id}`) {
  if (entry.run) {
    const r = await api(base, '/api/runs', { ...entry.run, label });
    if (r.status !== 202) throw new Error(`POST /api/runs: HTTP ${r.status} ${JSON.stringify(r.body)}`);
    const id = r.body.id;
    return async (deadline) => {
      const run = await pollUntil(() => api(base, `/api/runs/${id}`), (b) => RUN_DONE.has(b.status), deadline, `run ${id}`);
      return { kind: 'run', id, record: run, rows: rowsOfRun(run) };
    };
  }
  const r = await api(base, '/api/studies', { ...entry.study, label });
  if (r.status !== 202) throw new Error(`POST /api/studies: HTTP ${r.status} ${JSON.stringify(r.body)}`);
  const id = r.body.id;
  return async (deadline) => {
    const study = await pollUntil(() => api(base, `/api/studies/${id}`), (b) => STUDY_DONE.has(b.status), deadline, `study ${id}`);
    return { kind: 'study', id, record: study, rows: rowsOfStudy(study, await memberRows(base, id)) };
  };
}

// What the shape check needs of each scenario: parameter, summary-figure and channel names.
export async function scenarioNames(base, ids) {
  const out = {};
  for (const id of ids) {
    const r = await api(base, `/api/scenarios/${encodeURIComponent(id)}`);
    if (r.status !== 200) continue;
    const s = r.body;
    out[id] = {
      params: (s.params || []).map((p) => p.name),
      summary: (s.summary || []).map((f) => f.name),
      channels: ((s.layout && s.layout.channels) || []).map((c) => c.name),
    };
  }
  return out;
}

export { api };

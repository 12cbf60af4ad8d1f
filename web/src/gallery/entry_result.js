// An entry's latest stored result and its claim: the record, the rows the checks see (claims.js)
// and their evaluation; and the models of the entry's plots drawn from it, reading the samples
// the channel plots need (decimated: a card is a few hundred pixels wide).
import { rowsOfRun, rowsOfStudy, evaluateChecks, conditionHolds } from './claims.js';
import { kindOf, latestRecord, memberRows, isDone, samples, getRecord } from './gallery_api.js';
import { plotKind, channelsNeeded, channelPlotModel, summaryPlotModel, heatmapPlotModel, memberName } from './plot_specs.js';
import { mapPool } from '../studies/fetch_pool.js';

// Rows read per line: about two per pixel of a card's plot (a few hundred wide) for a run's line,
// fewer for a member's, one of many lines in it.
const RUN_POINTS = 800;
const MEMBER_POINTS = 250;
// Members whose samples a channel plot reads at most (a multi-start figure has a few dozen).
const MEMBERS_PLOTTED = 60;
const FETCHES_IN_FLIGHT = 4;

// null (never run), {kind, record, running: true}, or {kind, record, rows, columns, evaluation}.
// record: a record already at hand (the one just submitted, polled to its end).
export async function loadResult(entry, record = null) {
  const kind = kindOf(entry);
  const rec = record || (await latestRecord(entry));
  if (!rec) return null;
  if (!isDone(kind, rec)) return { kind, record: rec, running: true };
  let rows;
  let columns = [];
  if (kind === 'run') {
    rows = rowsOfRun(rec);
  } else {
    const m = await memberRows(rec.id);
    rows = rowsOfStudy(rec, m.rows);
    columns = m.columns || [];
  }
  return { kind, record: rec, rows, columns, evaluation: evaluateChecks(entry.checks, rows, { kind }) };
}

// Polls a record until it is done; onProgress(record) on each read. stop() true gives up (null).
export async function waitDone(kind, id, { onProgress = () => {}, stop = () => false, interval = 500 } = {}) {
  for (;;) {
    if (stop()) return null;
    const rec = await getRecord(kind, id);
    onProgress(rec);
    if (isDone(kind, rec)) return rec;
    await new Promise((r) => setTimeout(r, interval));
  }
}

const every = (rows, points) => Math.max(1, Math.ceil((Number(rows) || 1) / points));

function columnsOfStore(store, names) {
  const out = new Map();
  for (const n of names) if (store.has(n)) out.set(n, store.column(n));
  return out;
}

function unitsOfStore(store) {
  return Object.fromEntries(store.channels.map((c) => [c.name, c.unit || '']));
}

// The sources of the entry's channel plots: [{name, columns}] and the channels' units.
async function channelSources(entry, result) {
  const names = channelsNeeded(entry.plots || []);
  if (result.kind === 'run') {
    const store = await samples(result.record.id, names, every(result.record.samples, RUN_POINTS));
    return { sources: [{ name: result.record.id, columns: columnsOfStore(store, names) }], units: unitsOfStore(store) };
  }
  const members = result.rows.filter((r) => r.run_id && r.status === 'succeeded').slice(0, MEMBERS_PLOTTED);
  if (!members.length) return { sources: [], units: {} };
  const first = await getRecord('run', members[0].run_id);
  const step = every(first.samples, MEMBER_POINTS);
  let units = {};
  const stores = await mapPool(members, FETCHES_IN_FLIGHT, (r) => samples(r.run_id, names, step));
  const sources = [];
  stores.forEach((s, k) => {
    if (!s || s.error) return;
    units = unitsOfStore(s);
    sources.push({ name: memberName(members[k], result.record.varied), columns: columnsOfStore(s, names) });
  });
  return { sources, units };
}

// One model per plot spec of the entry (plot_svg.js), from a finished result.
export async function plotModels(entry, result) {
  const specs = entry.plots || [];
  const channels = specs.some((p) => plotKind(p) === 'channels') ? await channelSources(entry, result) : null;
  const ctx = { columns: result.columns, varied: result.record.varied || [], holds: conditionHolds };
  return specs.map((spec) => {
    switch (plotKind(spec)) {
      case 'heatmap': return heatmapPlotModel(spec, result.rows, ctx);
      case 'summary': return summaryPlotModel(spec, result.rows, ctx);
      default: return channelPlotModel(spec, channels.sources, channels.units);
    }
  });
}

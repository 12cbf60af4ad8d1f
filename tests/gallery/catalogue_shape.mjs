// The shape of the gallery catalogue (api/figures.json; /work/gallery-format.md): every entry's
// fields, and every name its plots and checks read, against what the server says each scenario
// has (GET /api/scenarios/{id}: params, summary figures, layout channels). Pure: returns the
// problems as "entry id: what is wrong" strings, empty when the catalogue is well formed.
import { checkProblems, namesOf } from '../../web/src/gallery/claims.js';

const ENTRY_KEYS = new Set(['id', 'paper', 'figures', 'title', 'caption', 'run', 'study', 'plots', 'claim', 'checks', 'note']);
const PAPERS = new Set(['ball_plate', 'tbg']);
const REDUCE = new Set(['mean', 'median', 'min', 'max']);
// Columns of a members row that are neither parameters nor summary figures.
const MEMBER_COLUMNS = ['member', 'run_id', 'status', 'seed'];

function nonEmptyString(v) {
  return typeof v === 'string' && v.trim().length > 0;
}

// The base of an indexed name: "x0[1]" reads element 1 of the vector parameter x0.
function baseName(name) {
  const m = /^(.+)\[(\d+)\]$/.exec(name);
  return m ? m[1] : name;
}

// The parameters a study varies (grid and zip axes, random distributions).
export function variedParams(study) {
  const vary = (study && study.vary) || {};
  const axes = [...(vary.grid || []), ...(vary.zip || [])].map((a) => a.param);
  return [...axes, ...Object.keys((vary.random && vary.random.dists) || {})];
}

// scenario: {params: [name], summary: [name], channels: [name]} of the entry's scenario, or
// null to check the fields alone (no server at hand).
function entryProblems(e, scenario) {
  const out = [];
  for (const k of Object.keys(e)) if (!ENTRY_KEYS.has(k)) out.push(`unknown field ${k}`);
  if (!PAPERS.has(e.paper)) out.push(`paper must be one of ${[...PAPERS].join(', ')}`);
  for (const k of ['figures', 'title', 'caption', 'claim']) if (!nonEmptyString(e[k])) out.push(`${k} must be a non-empty string`);
  if (e.note !== undefined && !nonEmptyString(e.note)) out.push('note, when present, must be a non-empty string');
  const hasRun = e.run !== undefined;
  const hasStudy = e.study !== undefined;
  if (hasRun === hasStudy) {
    out.push('exactly one of run and study');
    return out;
  }
  const body = hasRun ? e.run : e.study;
  if (!body || typeof body !== 'object' || !nonEmptyString(body.scenario)) return [...out, 'the request needs a scenario'];
  if ('label' in body) out.push('the request carries no label (clients add "figure:<id>")');
  if (hasRun && body.mode !== undefined && body.mode !== 'batch') out.push('a run entry runs in batch mode');
  if (scenario === undefined) return [...out, `unknown scenario ${body.scenario}`];
  if (scenario === null) {
    for (const [i, c] of (Array.isArray(e.checks) ? e.checks : []).entries()) for (const prob of checkProblems(c)) out.push(`checks[${i}]: ${prob}`);
    if (!Array.isArray(e.checks) || !e.checks.length) out.push('checks: at least one');
    if (!Array.isArray(e.plots) || e.plots.length < 1 || e.plots.length > 3) out.push('plots: 1 to 3');
    return out;
  }

  const params = new Set(scenario.params);
  const figures = new Set(scenario.summary);
  const channels = new Set(scenario.channels);
  for (const k of Object.keys(body.params || {})) if (!params.has(k)) out.push(`request params: unknown parameter ${k}`);
  const varied = hasStudy ? variedParams(body) : [];
  for (const p of varied) if (!params.has(p)) out.push(`vary: unknown parameter ${p}`);
  const variedSet = new Set(varied);
  const known = (name) => typeof name === 'string' && (name === 'status' || figures.has(name) || params.has(baseName(name))
    || (hasStudy && MEMBER_COLUMNS.includes(name)));

  if (!Array.isArray(e.plots) || e.plots.length < 1 || e.plots.length > 3) out.push('plots: 1 to 3');
  for (const [i, p] of (Array.isArray(e.plots) ? e.plots : []).entries()) {
    const where = `plots[${i}]`;
    if (!p || typeof p !== 'object') {
      out.push(`${where} must be an object`);
      continue;
    }
    if (!nonEmptyString(p.title)) out.push(`${where}: a title`);
    if ('heatmap' in p) {
      if (!hasStudy) out.push(`${where}: a heatmap needs a study`);
      for (const axis of ['x', 'y']) if (!variedSet.has(p[axis])) out.push(`${where}: ${axis} = ${p[axis]} is not a varied parameter`);
      if (!REDUCE.has(p.reduce)) out.push(`${where}: reduce must be mean, median, min or max`);
      if (typeof p.heatmap === 'string') {
        if (!figures.has(p.heatmap)) out.push(`${where}: unknown summary figure ${p.heatmap}`);
      } else {
        for (const prob of checkProblems(p.heatmap, { condition: true })) out.push(`${where} condition: ${prob}`);
        for (const n of namesOf(p.heatmap || {})) if (!known(n)) out.push(`${where} condition: unknown name ${n}`);
      }
    } else if ('summary' in p) {
      if (!hasStudy) out.push(`${where}: a summary plot needs a study`);
      if (!figures.has(p.summary)) out.push(`${where}: unknown summary figure ${p.summary}`);
      if (!variedSet.has(p.over)) out.push(`${where}: over = ${p.over} is not a varied parameter`);
      if (p.group !== undefined && !variedSet.has(p.group)) out.push(`${where}: group = ${p.group} is not a varied parameter`);
    } else {
      if (!channels.has(p.x)) out.push(`${where}: unknown channel x = ${p.x}`);
      if (!Array.isArray(p.y) || !p.y.length) out.push(`${where}: y must list channels`);
      for (const c of p.y || []) if (!channels.has(c)) out.push(`${where}: unknown channel ${c}`);
      if (hasStudy && !['decimated', 'full'].includes(body.keep || 'decimated')) {
        out.push(`${where}: a line plot of a study needs keep decimated or full (has ${body.keep})`);
      }
    }
  }

  if (!Array.isArray(e.checks) || !e.checks.length) out.push('checks: at least one');
  for (const [i, c] of (Array.isArray(e.checks) ? e.checks : []).entries()) {
    for (const prob of checkProblems(c)) out.push(`checks[${i}]: ${prob}`);
    if (c && typeof c === 'object') {
      if (hasRun && (c.members !== undefined || c.where !== undefined)) out.push(`checks[${i}]: members and where are for studies`);
      for (const n of namesOf(c)) if (!known(n)) out.push(`checks[${i}]: unknown name ${n}`);
    }
  }
  return out;
}

// catalogue: the parsed api/figures.json; scenarios: {id: {params, summary, channels}}, or null
// to check everything but the names.
export function catalogueProblems(catalogue, scenarios) {
  if (!catalogue || !Array.isArray(catalogue.figures) || !catalogue.figures.length) return ['the catalogue is {"figures": [Entry, ...]} with at least one entry'];
  const out = [];
  const seen = new Set();
  for (const [i, e] of catalogue.figures.entries()) {
    const id = e && typeof e.id === 'string' ? e.id : `#${i}`;
    if (!e || typeof e.id !== 'string' || !/^[a-z0-9_.-]+$/.test(e.id)) out.push(`${id}: id must match [a-z0-9_.-]+`);
    if (seen.has(id)) out.push(`${id}: duplicate id`);
    seen.add(id);
    if (!e || typeof e !== 'object') continue;
    const body = e.run || e.study;
    const scenario = scenarios === null ? null : body && scenarios[body.scenario];
    for (const p of entryProblems(e, scenario)) out.push(`${id}: ${p}`);
  }
  return out;
}

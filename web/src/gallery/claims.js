// The gallery's claim checks (format: api/figures.json, "Check"): rows built from a run or a
// study's members table, and the checks that must hold on them. Pure: no DOM, no fetch; used by
// the Gallery page and by the CI test that runs every catalogue entry.

const OPS = ['lt', 'le', 'gt', 'ge', 'eq'];
const SYMBOL = { lt: '<', le: '<=', gt: '>', ge: '>=', eq: '=' };
const FAILING_LISTED = 5;

// One row for a run: its status, its resolved parameters, its summary figures.
export function rowsOfRun(run) {
  return [{ ...(run.params || {}), ...(run.summary || {}), status: run.status }];
}

// One row per member (GET /api/studies/{id}/members rows); the study's fixed params fill the
// names a row lacks (a member row carries only the varied parameters).
export function rowsOfStudy(study, memberRows) {
  const fixed = (study && study.params) || {};
  return memberRows.map((r) => {
    const row = { ...r };
    for (const [k, v] of Object.entries(fixed)) if (!(k in row)) row[k] = v;
    return row;
  });
}

// The value of NAME in a row; "x0[1]" also reads element 1 of a vector parameter x0 (a run's
// params keep vectors whole, a members table spreads them into x0[0], x0[1], ...).
export function valueOf(row, name) {
  if (name in row) return row[name];
  const m = /^(.+)\[(\d+)\]$/.exec(name);
  if (m && Array.isArray(row[m[1]])) return row[m[1]][Number(m[2])];
  return undefined;
}

function isNumber(v) {
  return typeof v === 'number' && !Number.isNaN(v);
}

// Numbers compare equal within 1e-9 relative: grid values built as a + k h by the server are not
// the decimal the catalogue writes (0.1 + 2 * 0.1 is not 0.3). Relative only, so "eq 0" means
// exactly 0 (y and theta of the straight approach, model note 5.5).
function numbersEqual(a, b) {
  return Math.abs(a - b) <= 1e-9 * Math.max(Math.abs(a), Math.abs(b));
}

function compare(op, v, bound) {
  if (op === 'eq') {
    if (typeof bound === 'string') return v === bound;
    return isNumber(v) && numbersEqual(v, bound);
  }
  if (!isNumber(v) || !isNumber(bound)) return false;
  if (op === 'lt') return v < bound;
  if (op === 'le') return v <= bound;
  if (op === 'gt') return v > bound;
  return v >= bound;
}

// The comparisons of a check: one of lt, le, gt, ge, eq, or a range (one lower bound gt|ge and
// one upper bound lt|le; format extension "ranges").
function opsOf(check) {
  return OPS.filter((op) => op in check);
}

function wellFormedOps(ops) {
  if (ops.length === 1) return true;
  return ops.length === 2 && ops.filter((op) => op === 'gt' || op === 'ge').length === 1
    && ops.filter((op) => op === 'lt' || op === 'le').length === 1;
}

function comparisonText(check, ops) {
  const name = quantityName(check);
  if (ops.length === 1) return `${name} ${SYMBOL[ops[0]]} ${fmt(check[ops[0]])}`;
  const lo = ops.find((op) => op === 'gt' || op === 'ge');
  const hi = ops.find((op) => op === 'lt' || op === 'le');
  return `${fmt(check[lo])} ${lo === 'gt' ? '<' : '<='} ${name} ${SYMBOL[hi]} ${fmt(check[hi])}`;
}

// The checked quantity of a row: of, minus `minus`, then |.|; undefined when a value is missing.
export function quantityOf(check, row) {
  let v = valueOf(row, check.of);
  if (v === undefined || v === null) return undefined;
  if (check.minus !== undefined) {
    const w = valueOf(row, check.minus);
    if (!isNumber(v) || !isNumber(w)) return undefined;
    v -= w;
  }
  if (check.abs) {
    if (!isNumber(v)) return undefined;
    v = Math.abs(v);
  }
  return v;
}

// Whether a Condition (a check's comparison alone) holds on one row; missing values fail.
export function conditionHolds(condition, row) {
  const ops = opsOf(condition);
  if (!wellFormedOps(ops)) return false;
  const v = quantityOf(condition, row);
  if (v === undefined) return false;
  return ops.every((op) => compare(op, v, condition[op]));
}

function whereHolds(where, row) {
  if (!where) return true;
  for (const [name, spec] of Object.entries(where)) {
    const v = valueOf(row, name);
    if (v === undefined || v === null) return false;
    if (spec !== null && typeof spec === 'object') {
      const ops = Object.keys(spec);
      if (!ops.length || !ops.every((op) => OPS.includes(op) && compare(op, v, spec[op]))) return false;
    } else if (!compare('eq', v, spec)) {
      return false;
    }
  }
  return true;
}

function fmt(v) {
  if (v === undefined || v === null) return 'missing';
  if (typeof v === 'string') return `"${v}"`;
  if (typeof v === 'number') {
    // The catalogue's own bounds print as written (0.999999999, 1e-9); measured values get 6
    // significant digits.
    const s = String(v);
    return s.length <= 12 ? s : v.toPrecision(6);
  }
  return JSON.stringify(v);
}

function quantityName(check) {
  let s = check.minus !== undefined ? `${check.of} - ${check.minus}` : check.of;
  if (check.abs) s = `|${s}|`;
  return s;
}

function rowName(row) {
  return row.member !== undefined ? `member ${row.member}` : 'the run';
}

function describeRows(check, rows) {
  return rows.slice(0, FAILING_LISTED)
    .map((r) => `${rowName(r)}: ${fmt(quantityOf(check, r))}`).join('; ')
    + (rows.length > FAILING_LISTED ? `; ... (${rows.length - FAILING_LISTED} more)` : '');
}

// The members rule of a check: 'every' | 'some' | 'none' | {at_least: f}.
function membersRule(check, kind) {
  if (kind === 'run' || check.members === undefined) return { rule: 'every' };
  if (typeof check.members === 'object' && check.members !== null) return { rule: 'at_least', f: check.members.at_least };
  return { rule: check.members };
}

function evaluateOne(check, rows, kind) {
  const ops = opsOf(check);
  if (!wellFormedOps(ops)) {
    return { text: check.text || String(check.of), passed: false, failing: [], detail: 'malformed check: needs one of lt, le, gt, ge, eq or a range' };
  }
  const cmp = comparisonText(check, ops);
  const text = check.text || cmp;
  const base = { text, passed: false, failing: [] };
  const matched = rows.filter((r) => whereHolds(check.where, r));
  if (!matched.length) {
    return { ...base, detail: rows.length ? `no member matched where ${JSON.stringify(check.where)}` : 'no rows' };
  }
  const holding = matched.filter((r) => conditionHolds(check, r));
  const notHolding = matched.filter((r) => !conditionHolds(check, r));
  const n = matched.length;
  const { rule, f } = membersRule(check, kind);
  const of = kind === 'run' ? '' : ` (${holding.length} of ${n} members)`;
  if (rule === 'every') {
    const passed = notHolding.length === 0;
    const detail = passed
      ? `${cmp} holds${of}${kind === 'run' ? `: ${fmt(quantityOf(check, matched[0]))}` : ''}`
      : `${cmp} fails${of}: ${describeRows(check, notHolding)}`;
    return { text, passed, detail, failing: notHolding.slice(0, FAILING_LISTED) };
  }
  if (rule === 'some') {
    const passed = holding.length > 0;
    const detail = passed
      ? `${cmp} holds for some member${of}: ${describeRows(check, holding.slice(0, 1))}`
      : `${cmp} holds for no member${of}: ${describeRows(check, matched)}`;
    return { text, passed, detail, failing: passed ? [] : matched.slice(0, FAILING_LISTED) };
  }
  if (rule === 'none') {
    const passed = holding.length === 0;
    const detail = passed
      ? `${cmp} holds for no member${of}`
      : `${cmp} holds for ${holding.length} of ${n} members, none allowed: ${describeRows(check, holding)}`;
    return { text, passed, detail, failing: holding.slice(0, FAILING_LISTED) };
  }
  if (rule === 'at_least' && isNumber(f)) {
    const frac = holding.length / n;
    const passed = frac >= f;
    const detail = `${cmp} holds for ${holding.length} of ${n} members (${(100 * frac).toFixed(0)} %, needed ${(100 * f).toFixed(0)} %)`
      + (passed ? '' : `: ${describeRows(check, notHolding)}`);
    return { text, passed, detail, failing: passed ? [] : notHolding.slice(0, FAILING_LISTED) };
  }
  return { ...base, detail: `malformed check: members ${JSON.stringify(check.members)}` };
}

// Every check on the rows; the entry passes when all hold. kind 'run' reads the one row and
// ignores members; 'study' applies each check's members rule to the rows its where selects.
export function evaluateChecks(checks, rows, { kind = 'study' } = {}) {
  const results = (checks || []).map((c) => evaluateOne(c, rows || [], kind));
  return { passed: results.length > 0 && results.every((r) => r.passed), checks: results };
}

// The problems of a check's shape (empty when well-formed); condition: a heatmap Condition,
// which has no text, members or where.
export function checkProblems(check, { condition = false } = {}) {
  const out = [];
  if (check === null || typeof check !== 'object') return ['not an object'];
  const allowed = new Set(['of', 'minus', 'abs', ...OPS, ...(condition ? [] : ['text', 'members', 'where'])]);
  for (const k of Object.keys(check)) if (!allowed.has(k)) out.push(`unknown key ${k}`);
  if (typeof check.of !== 'string' || !check.of) out.push('of must be a name');
  if (check.minus !== undefined && typeof check.minus !== 'string') out.push('minus must be a name');
  if (check.abs !== undefined && check.abs !== true) out.push('abs must be true');
  const ops = opsOf(check);
  if (!wellFormedOps(ops)) out.push(`one of ${OPS.join(', ')}, or a range (gt|ge with lt|le); has ${ops.join(', ') || 'none'}`);
  for (const op of ops) {
    if (op === 'eq' ? !['number', 'string'].includes(typeof check.eq) : !isNumber(check[op])) out.push(`${op} must be a number`);
  }
  if (ops.length === 2 && isNumber(check[ops[0]]) && isNumber(check[ops[1]])) {
    const lo = check.gt ?? check.ge;
    const hi = check.lt ?? check.le;
    if (!(lo < hi)) out.push('the range is empty');
  }
  if (!condition && (typeof check.text !== 'string' || !check.text)) out.push('text must be a sentence');
  const m = check.members;
  if (m !== undefined && !['every', 'some', 'none'].includes(m)
      && !(m && typeof m === 'object' && Object.keys(m).length === 1 && isNumber(m.at_least) && m.at_least >= 0 && m.at_least <= 1)) {
    out.push('members must be every, some, none or {at_least: f in [0, 1]}');
  }
  if (check.where !== undefined) {
    if (!check.where || typeof check.where !== 'object') out.push('where must be an object');
    else {
      for (const [k, spec] of Object.entries(check.where)) {
        const ok = ['number', 'string'].includes(typeof spec)
          || (spec && typeof spec === 'object' && Object.keys(spec).length > 0 && Object.keys(spec).every((op) => OPS.includes(op)));
        if (!ok) out.push(`where.${k} must be a value or {lt|le|gt|ge|eq: value}`);
      }
    }
  }
  return out;
}

// The names a check reads (of, minus, where's keys): for validating them against a scenario.
export function namesOf(check) {
  return [check.of, ...(check.minus !== undefined ? [check.minus] : []), ...Object.keys(check.where || {})];
}

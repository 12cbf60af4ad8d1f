import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  rowsOfRun, rowsOfStudy, evaluateChecks, conditionHolds, checkProblems, valueOf,
} from '../../web/src/gallery/claims.js';

// A unicycle run as GET /api/runs/{id} gives it (only the fields the rows use).
const run = {
  status: 'succeeded',
  params: { t_f: 2, x0: [-1, 0.5, 0], controller: 'tbg' },
  summary: { arrival_error: 3e-12, t_arrival: 2.0000000001 },
};

// Members of a study over t_f (rows of GET /api/studies/{id}/members).
const study = { params: { controller: 'tbg', t_f: 99 } };
const members = [
  { member: 0, run_id: 'r0', status: 'succeeded', t_f: 1, arrival_error: 1e-12, t_arrival: 1 },
  { member: 1, run_id: 'r1', status: 'succeeded', t_f: 2, arrival_error: 2e-12, t_arrival: 2.0000001 },
  { member: 2, run_id: 'r2', status: 'failed', t_f: 3, arrival_error: null, t_arrival: null },
];

test('a run is one row: params, summary, status; vectors read by index', () => {
  const rows = rowsOfRun(run);
  assert.equal(rows.length, 1);
  assert.equal(rows[0].status, 'succeeded');
  assert.equal(rows[0].t_f, 2);
  assert.equal(rows[0].arrival_error, 3e-12);
  assert.equal(valueOf(rows[0], 'x0[1]'), 0.5);
  assert.equal(valueOf(rows[0], 'x0[7]'), undefined);
});

test('study rows keep the member values and take fixed params only for names they lack', () => {
  const rows = rowsOfStudy(study, members);
  assert.equal(rows[1].t_f, 2);           // varied value wins over the study's fixed t_f
  assert.equal(rows[1].controller, 'tbg');
  assert.equal(members[1].controller, undefined); // the input rows are not modified
});

test('a run check passes and fails on the number', () => {
  const rows = rowsOfRun(run);
  const ok = evaluateChecks([{ text: 'arrives', of: 'arrival_error', lt: 1e-9 }], rows, { kind: 'run' });
  assert.equal(ok.passed, true);
  assert.equal(ok.checks[0].passed, true);
  assert.match(ok.checks[0].detail, /arrival_error < 1e-9 holds/);
  const bad = evaluateChecks([{ text: 'arrives tighter', of: 'arrival_error', lt: 1e-13 }], rows, { kind: 'run' });
  assert.equal(bad.passed, false);
  assert.deepEqual(bad.checks[0].failing, rows);
  assert.match(bad.checks[0].detail, /3e-12/);
});

test('all checks must hold; an empty list of checks does not pass', () => {
  const rows = rowsOfRun(run);
  const r = evaluateChecks([
    { text: 'ok', of: 'status', eq: 'succeeded' },
    { text: 'not ok', of: 't_f', gt: 2 },
  ], rows, { kind: 'run' });
  assert.equal(r.passed, false);
  assert.deepEqual(r.checks.map((c) => c.passed), [true, false]);
  assert.equal(evaluateChecks([], rows, { kind: 'run' }).passed, false);
});

test('minus and abs: |t_arrival - t_f|', () => {
  const rows = rowsOfRun(run);
  const c = { text: 'on time', of: 't_arrival', minus: 't_f', abs: true, lt: 1e-9 };
  assert.equal(evaluateChecks([c], rows, { kind: 'run' }).passed, true);
  const early = rowsOfRun({ ...run, summary: { ...run.summary, t_arrival: 1.5 } });
  // without abs, -0.5 < 1e-9 holds: abs is what makes the check two-sided
  assert.equal(evaluateChecks([{ ...c, abs: undefined }], early, { kind: 'run' }).passed, true);
  assert.equal(evaluateChecks([c], early, { kind: 'run' }).passed, false);
  assert.equal(conditionHolds({ of: 't_arrival', minus: 'nope', lt: 1 }, rows[0]), false);
});

test('every, some, none, at_least over members', () => {
  const rows = rowsOfStudy(study, members);
  const c = { text: 'arrives', of: 'arrival_error', lt: 1e-9 };
  const every = evaluateChecks([c], rows).checks[0];
  assert.equal(every.passed, false);                       // member 2 has no value
  assert.deepEqual(every.failing.map((r) => r.member), [2]);
  assert.match(every.detail, /member 2: missing/);
  assert.equal(evaluateChecks([{ ...c, members: 'some' }], rows).passed, true);
  assert.equal(evaluateChecks([{ ...c, members: 'none' }], rows).passed, false);
  assert.deepEqual(evaluateChecks([{ ...c, members: 'none' }], rows).checks[0].failing.map((r) => r.member), [0, 1]);
  assert.equal(evaluateChecks([{ ...c, lt: 1e-13, members: 'none' }], rows).passed, true);
  assert.equal(evaluateChecks([{ ...c, members: { at_least: 0.6 } }], rows).passed, true);   // 2 of 3
  assert.equal(evaluateChecks([{ ...c, members: { at_least: 0.7 } }], rows).passed, false);
  assert.equal(evaluateChecks([{ ...c, lt: 0, members: 'some' }], rows).passed, false);
});

test('where selects rows by value (within 1e-9 relative) or by comparison', () => {
  const rows = rowsOfStudy(study, members);
  const c = { text: 'fails at t_f = 3', of: 'status', eq: 'failed', where: { t_f: 3 } };
  assert.equal(evaluateChecks([c], rows).passed, true);
  assert.equal(evaluateChecks([{ ...c, where: { t_f: 3 + 1e-12 } }], rows).passed, true);
  assert.equal(evaluateChecks([{ ...c, where: { t_f: { lt: 3 } } }], rows).passed, false);
  const r = evaluateChecks([{ ...c, where: { t_f: { ge: 1, le: 2 } }, eq: 'succeeded' }], rows);
  assert.equal(r.passed, true);
  assert.match(r.checks[0].detail, /2 of 2 members/);
  assert.equal(evaluateChecks([{ text: 'arrives', where: { status: 'succeeded' }, of: 'arrival_error', lt: 1e-9 }], rows).passed, true);
});

test('a where that matches no row fails with "no member matched"', () => {
  const rows = rowsOfStudy(study, members);
  for (const where of [{ t_f: 7 }, { nope: 1 }]) {
    const r = evaluateChecks([{ text: 'x', of: 'status', eq: 'succeeded', where, members: 'none' }], rows);
    assert.equal(r.passed, false);
    assert.match(r.checks[0].detail, /no member matched/);
  }
  assert.equal(evaluateChecks([{ text: 'x', of: 'status', eq: 'succeeded' }], []).passed, false);
});

test('missing, null and NaN values fail every comparison', () => {
  for (const v of [undefined, null, NaN, 'text']) {
    for (const op of ['lt', 'le', 'gt', 'ge']) {
      assert.equal(conditionHolds({ of: 'a', [op]: 0 }, v === undefined ? {} : { a: v }), false, `${op} ${v}`);
    }
  }
  assert.equal(conditionHolds({ of: 'a', eq: 0 }, { a: null }), false);
  assert.equal(conditionHolds({ of: 'a', eq: 0 }, { a: 1e-300 }), false);   // eq 0 is exact
  assert.equal(conditionHolds({ of: 'a', eq: 0.3 }, { a: 0.1 + 0.2 }), true);
  assert.equal(conditionHolds({ of: 'a', gt: 0 }, { a: Infinity }), true);
  assert.equal(conditionHolds({ of: 'a', eq: 'x' }, { a: 'x' }), true);
  assert.equal(conditionHolds({ of: 'a', eq: 'x' }, { a: 'y' }), false);
});

test('checkProblems: well-formed checks and conditions, and the malformed ones', () => {
  assert.deepEqual(checkProblems({ text: 't', of: 'a', minus: 'b', abs: true, lt: 1, members: { at_least: 0.9 }, where: { c: { gt: 0 } } }), []);
  assert.deepEqual(checkProblems({ of: 'a', ge: 0.5 }, { condition: true }), []);
  assert.ok(checkProblems({ of: 'a', ge: 0.5, text: 't' }, { condition: true }).length);
  assert.deepEqual(checkProblems({ text: 't', of: 'a', lt: 1, gt: 0 }), []);     // a range
  assert.ok(checkProblems({ text: 't', of: 'a', lt: 1, le: 0 }).length);          // two upper bounds
  assert.ok(checkProblems({ text: 't', of: 'a', eq: 1, gt: 0 }).length);
  assert.ok(checkProblems({ text: 't', of: 'a', gt: 1, lt: 0 }).length);          // empty range
  assert.ok(checkProblems({ text: 't', of: 'a' }).length);
  assert.ok(checkProblems({ text: 't', of: 'a', lt: '1' }).length);
  assert.ok(checkProblems({ text: 't', of: 'a', lt: 1, members: 'most' }).length);
  assert.ok(checkProblems({ text: 't', of: 'a', lt: 1, members: { at_least: 2 } }).length);
  assert.ok(checkProblems({ text: 't', of: 'a', lt: 1, where: { b: { near: 1 } } }).length);
  assert.ok(checkProblems({ of: 'a', lt: 1 }).length);
  // a check without a comparison is reported by the evaluator, not thrown
  assert.equal(evaluateChecks([{ text: 't', of: 'a' }], [{ a: 1 }], { kind: 'run' }).passed, false);
});

test('a range holds strictly inside its bounds and says so in the detail', () => {
  const c = { text: 'peak near 24.81', of: 'peak_v', gt: 24.78, lt: 24.83 };
  assert.equal(conditionHolds(c, { peak_v: 24.8088 }), true);
  assert.equal(conditionHolds(c, { peak_v: 24.83 }), false);
  assert.equal(conditionHolds(c, { peak_v: 24.7 }), false);
  assert.equal(conditionHolds({ of: 'a', ge: 1, le: 1 }, { a: 1 }), true);
  const r = evaluateChecks([c], [{ peak_v: 26.22 }], { kind: 'run' });
  assert.equal(r.passed, false);
  assert.match(r.checks[0].detail, /24\.78 < peak_v < 24\.83 fails/);
  assert.equal(conditionHolds({ of: 'a', gt: 0, lt: 2, eq: 1 }, { a: 1 }), false);  // malformed
});

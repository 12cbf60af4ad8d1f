// Every gallery entry (api/figures.json) run against the real rollout-server from a clean
// database in batch mode, and its claim asserted with the viewer's evaluator
// (web/src/gallery/claims.js). One test per entry, named by its id and the paper's figure
// numbers, so a failing claim names the figure. Also: the catalogue's shape against the
// scenarios the server describes, GET /api/figures serving the file unchanged, and every entry's
// broken variant (mutants.mjs) failing its claim: the checks discriminate.
//   ROLLOUT_SERVER=path/to/rollout-server node --test tests/gallery/   (or tests/gallery/run.sh)
//   ROLLOUT_GALLERY_ONLY=regex limits the entries run (for working on one figure).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { startServer, repoRoot } from '../e2e/harness.mjs';
import { evaluateChecks } from '../../web/src/gallery/claims.js';
import { catalogueProblems } from './catalogue_shape.mjs';
import { submitEntry, scenarioNames, api } from './entry_runner.mjs';
import { MUTANTS, mutate } from './mutants.mjs';

const catalogueFile = path.join(repoRoot, 'api', 'figures.json');
const catalogue = JSON.parse(fs.readFileSync(catalogueFile, 'utf8'));
const only = process.env.ROLLOUT_GALLERY_ONLY ? new RegExp(process.env.ROLLOUT_GALLERY_ONLY) : null;
const entries = catalogue.figures.filter((e) => !only || only.test(e.id));
// The whole catalogue must finish well inside CI's budget (90 s for this test on 2 cores).
const budgetMs = 1000 * Number(process.env.ROLLOUT_GALLERY_BUDGET_S || 80);

const binary = process.env.ROLLOUT_SERVER;

let server;
let started;
const pending = new Map();
const pendingMutants = new Map();

// A promise that never rejects: {ok, value} or {ok: false, error}, so an entry whose submission
// fails is reported by its own test and not as an unhandled rejection.
const settle = (p) => p.then((value) => ({ ok: true, value }), (error) => ({ ok: false, error }));

before(async () => {
  server = await startServer(binary, ['--figures', catalogueFile]);
  started = Date.now();
  for (const e of entries) pending.set(e.id, settle(submitEntry(server.base, e)));
  for (const e of entries) {
    if (MUTANTS[e.id]) pendingMutants.set(e.id, settle(submitEntry(server.base, mutate(e, MUTANTS[e.id]), `figure:${e.id} (broken variant)`)));
  }
});

after(async () => {
  if (started) console.log(`gallery: ${entries.length} entries in ${((Date.now() - started) / 1000).toFixed(1)} s`);
  if (server) await server.stop();
});

test('the catalogue is well formed (ids, run or study, names the scenarios have)', async () => {
  const ids = [...new Set(catalogue.figures.map((e) => (e.run || e.study || {}).scenario).filter(Boolean))];
  const scenarios = await scenarioNames(server.base, ids);
  assert.deepEqual(catalogueProblems(catalogue, scenarios), []);
  assert.deepEqual(catalogue.figures.filter((e) => !MUTANTS[e.id]).map((e) => e.id), [], 'every entry has a broken variant in mutants.mjs');
  // The shape check itself finds the mistakes it is there for.
  const broken = structuredClone(catalogue);
  broken.figures[1].id = broken.figures[0].id;
  broken.figures[2].study = { scenario: 'unicycle.straight', vary: { grid: [] } };
  broken.figures[2].run = broken.figures[2].run || { scenario: 'unicycle.straight' };
  broken.figures[3].plots = [{ title: 'x', x: 't', y: ['no_such_channel'] }];
  broken.figures[4].checks = [{ text: 'x', of: 'no_such_figure', lt: 1 }];
  const problems = catalogueProblems(broken, scenarios).join('\n');
  assert.match(problems, /duplicate id/);
  assert.match(problems, /exactly one of run and study/);
  assert.match(problems, /unknown channel no_such_channel/);
  assert.match(problems, /unknown name no_such_figure/);
});

test('GET /api/figures serves api/figures.json unchanged', async () => {
  const all = await api(server.base, '/api/figures');
  assert.equal(all.status, 200);
  assert.deepEqual(all.body, catalogue);
  const first = catalogue.figures[0];
  const one = await api(server.base, `/api/figures/${encodeURIComponent(first.id)}`);
  assert.equal(one.status, 200);
  assert.deepEqual(one.body, first);
});

function report(entry, result, verdict) {
  return [
    `figure ${entry.id} (${entry.paper} ${entry.figures}): ${verdict.passed ? 'the claim holds' : 'the claim does not hold'} [${result.kind} ${result.id}, ${result.record.status}]`,
    `  claim: ${entry.claim}`,
    ...verdict.checks.map((c) => `  ${c.passed ? 'ok  ' : 'FAIL'} ${c.text}: ${c.detail}`),
  ];
}

for (const entry of entries) {
  test(`figure ${entry.id} (${entry.figures})`, async (t) => {
    const submitted = await pending.get(entry.id);
    if (!submitted.ok) throw new Error(`figure ${entry.id} (${entry.figures}): ${submitted.error.message}`);
    const result = await submitted.value(started + budgetMs);
    const verdict = evaluateChecks(entry.checks, result.rows, { kind: result.kind });
    const lines = report(entry, result, verdict);
    for (const line of lines) t.diagnostic(line);
    assert.ok(verdict.passed, lines.join('\n'));
  });
}

for (const entry of entries.filter((e) => MUTANTS[e.id])) {
  const mutant = MUTANTS[entry.id];
  test(`figure ${entry.id}: the claim fails on a broken variant (${JSON.stringify(mutant.params)})`, async (t) => {
    const submitted = await pendingMutants.get(entry.id);
    if (!submitted.ok) throw new Error(`figure ${entry.id}, broken variant: ${submitted.error.message}`);
    const result = await submitted.value(started + budgetMs);
    const verdict = evaluateChecks(entry.checks, result.rows, { kind: result.kind });
    const failed = verdict.checks.filter((c) => !c.passed);
    for (const c of failed) t.diagnostic(`caught: ${c.text}: ${c.detail}`);
    assert.ok(!verdict.passed, `figure ${entry.id} (${entry.figures}): its checks also hold for the broken variant ${JSON.stringify(mutant.params)} (${mutant.why}), so they do not discriminate`);
  });
}

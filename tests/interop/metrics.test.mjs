// GET /metrics read by an independent parser of the Prometheus text format from npm
// (parse-prometheus-text-format): every family parses with its type and help, and the values
// agree with the runs this test made.
import assert from 'node:assert/strict';
import test from 'node:test';
import parsePrometheusTextFormat from 'parse-prometheus-text-format';
import { runToEnd, startServer } from './support.mjs';

let server;
test.before(async () => { server = await startServer(); });
test.after(async () => { await server?.stop(); });

async function scrape() {
  const res = await fetch(`${server.base}/metrics`);
  assert.equal(res.status, 200);
  assert.equal(res.headers.get('content-type'), 'text/plain; version=0.0.4; charset=utf-8');
  return new Map(parsePrometheusTextFormat(await res.text()).map((f) => [f.name, f]));
}

const value = (family, labels = {}) => {
  const m = family.metrics.find((s) => Object.entries(labels).every(([k, v]) => s.labels?.[k] === v));
  assert.ok(m, `${family.name} ${JSON.stringify(labels)}`);
  return Number(m.value);
};

test('the families parse with their types, and count the runs and their simulated time', async () => {
  const runs = [];
  for (const t_f of [1, 2, 3]) {
    runs.push(await runToEnd(server.base, { scenario: 'unicycle.circle_start', params: { t_f } }));
  }
  const families = await scrape();
  const types = {
    rollout_build_info: 'GAUGE', rollout_runs_active: 'GAUGE', rollout_runs_finished_total: 'COUNTER',
    rollout_simulated_seconds_total: 'COUNTER', rollout_claims_total: 'COUNTER', rollout_queue_depth: 'GAUGE',
    rollout_workers: 'GAUGE', rollout_workers_busy: 'GAUGE', rollout_store_write_seconds: 'HISTOGRAM',
    rollout_store_write_failures_total: 'COUNTER', rollout_database_damaged: 'GAUGE',
    rollout_unstored_final_records: 'GAUGE', rollout_stream_subscribers: 'GAUGE',
    rollout_stream_dropped_total: 'COUNTER',
  };
  for (const [name, type] of Object.entries(types)) {
    assert.ok(families.has(name), name);
    assert.equal(families.get(name).type, type, name);
    assert.ok(families.get(name).help.length > 10, name);
  }
  assert.equal(value(families.get('rollout_runs_finished_total'), { status: 'succeeded' }), 3);
  assert.equal(value(families.get('rollout_claims_total')), 3);
  const simulated = runs.reduce((s, r) => s + r.t, 0);  // 1.2 + 2.4 + 3.6 s (the runs' duration)
  assert.ok(Math.abs(value(families.get('rollout_simulated_seconds_total')) - simulated) < 1e-8);
  assert.ok(Math.abs(simulated - 7.2) < 1e-9, `${simulated}`);

  // The store write latencies (a histogram per operation): this parser merges the buckets of a
  // histogram's label sets into one, so their series are checked by the server test
  // (tests/server/metrics_test.cc); here, that the family parses as a histogram, above.
  const failures = families.get('rollout_store_write_failures_total');
  assert.deepEqual(failures.metrics.map((m) => m.labels.op).sort(),
    ['append_batch', 'delete', 'finish', 'insert', 'update']);
  for (const m of failures.metrics) assert.equal(Number(m.value), 0);
  assert.equal(value(families.get('rollout_workers'), { pool: 'batch' }), 2);
  assert.equal(value(families.get('rollout_runs_active'), { status: 'running' }), 0);
});

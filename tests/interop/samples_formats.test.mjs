// GET /api/runs/{id}/samples?format=mcap|arrow on the real server: the MCAP read by @mcap/core
// and the Arrow stream read by apache-arrow hold exactly the rows of format=json (same filters),
// with the run's metadata; a bad format is a 422 naming /format.
import assert from 'node:assert/strict';
import test from 'node:test';
import { McapIndexedReader } from '@mcap/core';
import { tableFromIPC } from 'apache-arrow';
import { rawGet, runToEnd, sameBits, startServer } from './support.mjs';

const readableOf = (bytes) => ({
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
});

let server;
let run;
test.before(async () => {
  server = await startServer();
  // 25 s of ball-plate at 1 ms: 25 001 rows x 23 channels (the viewer's heavy case).
  run = await runToEnd(server.base, { scenario: 'ball_plate.simultaneous', params: { output_dt: 0.001 }, label: 'interop' });
  assert.equal(run.status, 'succeeded');
});
test.after(async () => { await server?.stop(); });

async function samples(query) {
  const q = query.split('&').filter(Boolean).join('&');
  const res = await rawGet(`${server.base}/api/runs/${run.id}/samples?${q}`);
  assert.equal(res.status, 200, res.body.toString().slice(0, 300));
  return res;
}

async function jsonRows(query) {
  return JSON.parse((await samples(`format=json&${query}`)).body.toString('utf8'));
}

for (const query of ['', 'channels=xb,yb,psi&every=7&from=3.5&to=11']) {
  test(`format=arrow equals format=json bit for bit (${query || 'all rows'})`, async () => {
    const doc = await jsonRows(query);
    const res = await samples(`format=arrow&${query}`);
    assert.equal(res.headers['content-type'], 'application/vnd.apache.arrow.stream');
    assert.match(res.headers['content-disposition'], new RegExp(`${run.id}\\.arrows`));
    const table = tableFromIPC(new Uint8Array(res.body));
    assert.equal(table.numRows, doc.rows.length);
    assert.deepEqual(table.schema.fields.map((f) => f.name), doc.channels.map((c) => c.name));
    doc.channels.forEach((c, i) => {
      assert.equal(table.schema.fields[i].metadata.get('unit'), c.unit);
      const col = table.getChild(c.name).toArray();
      for (let r = 0; r < doc.rows.length; ++r) {
        const want = doc.rows[r][i] ?? NaN;
        if (!sameBits(col[r], want) && !(Number.isNaN(want) && Number.isNaN(col[r]))) {
          assert.fail(`${c.name} row ${r}: ${col[r]} != ${want}`);
        }
      }
    });
    const meta = Object.fromEntries(table.schema.metadata);
    assert.equal(meta.run, run.id);
    assert.equal(meta.scenario, 'ball_plate.simultaneous');
    assert.equal(meta.status, 'succeeded');
    assert.equal(JSON.parse(meta.params).output_dt, 0.001);
  });

  test(`format=mcap equals format=json row for row (${query || 'all rows'})`, async () => {
    const doc = await jsonRows(query);
    const res = await samples(`format=mcap&${query}`);
    assert.equal(res.headers['content-type'], 'application/x-mcap');
    const bytes = new Uint8Array(res.body);
    const reader = await McapIndexedReader.Initialize({ readable: readableOf(bytes) });
    assert.equal(reader.statistics.messageCount, BigInt(doc.rows.length));
    const channel = reader.channelsById.get(1);
    assert.equal(channel.topic, `/rollout/${run.id}/ball_plate.simultaneous`);
    const names = doc.channels.map((c) => c.name);
    let r = 0;
    for await (const m of reader.readMessages()) {
      const obj = JSON.parse(new TextDecoder().decode(m.data));
      assert.deepEqual(names.map((n) => obj[n]), doc.rows[r], `row ${r}`);
      assert.equal(m.logTime, BigInt(Math.round(doc.rows[r][0] * 1e9)));
      ++r;
    }
    assert.equal(r, doc.rows.length);
    const metadata = [];
    for await (const m of reader.readMetadata({ name: 'rollout' })) metadata.push(Object.fromEntries(m.metadata));
    assert.equal(metadata[0].run, run.id);
  });
}

test('format=mcap: a time-range read through the chunk index gives the rows of that range', async () => {
  const doc = await jsonRows('channels=xb');
  const bytes = new Uint8Array((await samples('format=mcap')).body);
  const reader = await McapIndexedReader.Initialize({ readable: readableOf(bytes) });
  assert.ok(reader.chunkIndexes.length > 5, `${reader.chunkIndexes.length} chunks`);
  const [from, to] = [12_000_000_000n, 12_250_000_000n];  // t in [12, 12.25] s
  const want = doc.rows.map((row) => BigInt(Math.round(row[0] * 1e9))).filter((ns) => ns >= from && ns <= to);
  const got = [];
  for await (const m of reader.readMessages({ startTime: from, endTime: to })) got.push(m.logTime);
  assert.equal(got.length, 251);
  assert.deepEqual(got, want);
});

test('an unknown format is a 422 problem naming /format', async () => {
  const res = await rawGet(`${server.base}/api/runs/${run.id}/samples?format=parquet`);
  assert.equal(res.status, 422);
  assert.match(res.headers['content-type'], /application\/problem\+json/);
  const problem = JSON.parse(res.body.toString('utf8'));
  assert.equal(problem.errors[0].pointer, '/format');
  assert.match(problem.errors[0].message, /json, csv, mcap or arrow/);
});

test('HEAD of format=arrow and format=mcap: the headers, no body', async () => {
  for (const [format, type] of [['arrow', 'application/vnd.apache.arrow.stream'], ['mcap', 'application/x-mcap']]) {
    const res = await fetch(`${server.base}/api/runs/${run.id}/samples?format=${format}`, { method: 'HEAD' });
    assert.equal(res.status, 200);
    assert.equal(res.headers.get('content-type'), type);
    assert.equal((await res.arrayBuffer()).byteLength, 0);
  }
});

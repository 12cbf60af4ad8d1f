// Arrow IPC streams of rollout read back with apache-arrow (the project's JavaScript
// implementation): the schema (float64 fields named as the channels, units in field metadata,
// run metadata in schema metadata), the record batches, and every value bit for bit, -0.0 and
// NaN payloads included.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import test from 'node:test';
import { RecordBatchStreamReader, tableFromIPC, Type } from 'apache-arrow';
import { parseCsv, runCli, writeFixture } from './support.mjs';

// The bytes of column `c` of row-major `truth` (width `width`).
function columnBytes(truth, width, c) {
  const rows = truth.length / width;
  const col = new Float64Array(rows);
  for (let r = 0; r < rows; ++r) col[r] = truth[r * width + c];
  return new Uint8Array(col.buffer);
}

// The bytes of a column across a table's batches, read from each batch's own buffer (no
// conversion on the way).
function tableColumnBytes(table, name) {
  const parts = table.batches.map((b) => {
    const v = b.getChild(name).data[0].values;
    return new Uint8Array(v.buffer, v.byteOffset, v.byteLength);
  });
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) { out.set(p, at); at += p.length; }
  return out;
}

test('the fixture Arrow stream: schema, batches, bit-identical values', () => {
  const fx = writeFixture();
  const table = tableFromIPC(fx.bytes('fixture.arrows'));
  const width = fx.info.channels.length;
  assert.equal(table.numRows, fx.info.rows);
  assert.equal(table.batches.length, Math.ceil(fx.info.rows / fx.info.arrow_batch_rows));
  assert.deepEqual(table.batches.map((b) => b.numRows), [1000, 1000, 1000]);
  assert.deepEqual(table.schema.fields.map((f) => f.name), fx.info.channels.map((c) => c.name));
  fx.info.channels.forEach((c, i) => {
    const f = table.schema.fields[i];
    assert.equal(f.type.typeId, Type.Float);
    assert.equal(f.type.precision, 2, 'DOUBLE');
    assert.equal(f.metadata.get('unit'), c.unit);
    assert.equal(f.metadata.get('description'), c.description);
    assert.equal(table.getChild(c.name).nullCount, 0);
  });
  assert.deepEqual(Object.fromEntries(table.schema.metadata), fx.info.metadata);
  fx.info.channels.forEach((c, i) => {
    assert.deepEqual(tableColumnBytes(table, c.name), columnBytes(fx.values, width, i), `column ${c.name}`);
  });
  // The awkward column really holds what the test is about.
  const odd = new BigUint64Array(tableColumnBytes(table, 'odd').buffer);
  assert.equal(odd[0], 0x8000000000000000n, '-0.0');
  assert.equal(odd[2], 0x7ff8000000000123n, 'NaN payload');
  assert.equal(odd[3], 0xfff800000000beefn, 'negative NaN payload');
});

test('the fixture Arrow stream read incrementally by RecordBatchStreamReader', () => {
  const fx = writeFixture();
  const reader = RecordBatchStreamReader.from(fx.bytes('fixture.arrows'));
  let rows = 0;
  let batches = 0;
  for (const batch of reader) {
    rows += batch.numRows;
    ++batches;
  }
  assert.equal(rows, fx.info.rows);
  assert.equal(batches, 3);
});

test('rollout run --arrow: the columns equal the --csv rows of the same run', () => {
  const dir = runCli('ball_plate.simultaneous', ['--csv', 'run.csv', '--arrow', 'run.arrows']);
  const csv = parseCsv(fs.readFileSync(path.join(dir, 'run.csv'), 'utf8'));
  const table = tableFromIPC(new Uint8Array(fs.readFileSync(path.join(dir, 'run.arrows'))));
  assert.ok(csv.rows.length > 2000);
  assert.equal(table.numRows, csv.rows.length);
  assert.deepEqual(table.schema.fields.map((f) => f.name), csv.names);
  const truth = Float64Array.from(csv.rows.flat());
  csv.names.forEach((name, i) => {
    assert.deepEqual(tableColumnBytes(table, name), columnBytes(truth, csv.names.length, i), `column ${name}`);
  });
  assert.equal(table.schema.metadata.get('scenario'), 'ball_plate.simultaneous');
});

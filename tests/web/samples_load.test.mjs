// Stored samples from an Arrow IPC stream: bytes written by the apache-arrow package itself (the
// same float64 schema the server writes: one field per channel, unit and description in the field
// metadata), read back into the viewer's column store bit for bit.
import { test } from 'node:test';
import assert from 'node:assert/strict';
// web/node_modules (the viewer's own copy; tests/web has no node_modules of its own)
import { Schema, Field, Float64, Int32, Struct, RecordBatch, Table, makeData, tableToIPC } from '../../web/node_modules/apache-arrow/Arrow.node.mjs';
import { parseArrowSamples, readArrowSamples } from '../../web/src/samples_load.js';


const channels = [
  { name: 't', unit: 's', description: 'time' },
  { name: 'x', unit: 'm', description: 'position' },
  { name: 'theta', unit: 'rad', description: 'heading' },
];

function schemaOf(chs) {
  return new Schema(chs.map((c) => new Field(c.name, new Float64(), false, new Map([['unit', c.unit], ['description', c.description]]))), new Map([['run_id', 'r-1']]));
}

// A record batch of the schema's typed columns (non-nullable, so no validity bitmap).
function batchOf(schema, cols) {
  const n = cols[0].length;
  const children = schema.fields.map((f, k) => makeData({ type: f.type, length: n, nullCount: 0, data: cols[k] }));
  return new RecordBatch(schema, makeData({ type: new Struct(schema.fields), length: n, nullCount: 0, children }));
}

function tableOf(chs, batches) {
  const schema = schemaOf(chs);
  return new Table(schema, batches.map((cols) => batchOf(schema, cols)));
}

const bits = (a) => Array.from(new BigUint64Array(a.buffer, a.byteOffset, a.length));

test('an Arrow stream of float64 columns becomes the column store, bit for bit, with units', async () => {
  const n = 2500;
  const t = Float64Array.from({ length: n }, (_, i) => i * 1e-3);
  const x = Float64Array.from(t, (v) => Math.sin(v) * 1e-300);
  const th = Float64Array.from(t, (v) => Math.atan2(v, 1 - v));
  x[3] = NaN;
  x[4] = -0;
  x[5] = Infinity;
  th[6] = Number.MIN_VALUE;
  const bytes = tableToIPC(tableOf(channels, [[t, x, th]]), 'stream');
  const store = await parseArrowSamples(bytes);
  assert.equal(store.length, n);
  assert.deepEqual(store.channels, channels);
  assert.deepEqual(bits(store.column('t')), bits(t));
  assert.deepEqual(bits(store.column('x')), bits(x));
  assert.deepEqual(bits(store.column('theta')), bits(th));
  assert.ok(Object.is(store.value('x', 4), -0));
  assert.equal(store.tEnd, t[n - 1]);
  // the adopted columns grow like any store's when a row is appended
  store.append([[9, 1, 2]]);
  assert.equal(store.length, n + 1);
  assert.equal(store.value('x', n), 1);
  assert.equal(store.value('x', 2), x[2]);
});

test('record batches are joined in order into one column per channel', async () => {
  const mk = (a, b) => [Float64Array.from({ length: b - a }, (_, i) => a + i), Float64Array.from({ length: b - a }, (_, i) => (a + i) ** 2), Float64Array.from({ length: b - a }, (_, i) => -(a + i))];
  const bytes = tableToIPC(tableOf(channels, [mk(0, 700), mk(700, 1000), mk(1000, 1001)]), 'stream');
  const store = await parseArrowSamples(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
  assert.equal(store.length, 1001);
  for (const i of [0, 699, 700, 999, 1000]) {
    assert.equal(store.value('t', i), i);
    assert.equal(store.value('x', i), i * i);
    assert.equal(store.value('theta', i), -i);
  }
});

test('a field that is not float64 is refused with its name', async () => {
  const schema = new Schema([new Field('t', new Float64(), false), new Field('mode', new Int32(), false)]);
  const table = new Table(schema, [batchOf(schema, [Float64Array.of(0, 1), Int32Array.of(1, 2)])]);
  await assert.rejects(parseArrowSamples(tableToIPC(table, 'stream')), /field mode is Int32, not float64/);
  await assert.rejects(parseArrowSamples(new Uint8Array([1, 2, 3])));
});

// A response whose body arrives in the given pieces, as a socket delivers it.
function chunkedResponse(pieces) {
  return new Response(new ReadableStream({
    start(controller) {
      for (const p of pieces) controller.enqueue(p);
      controller.close();
    },
  }));
}

test('a body read as it arrives, in pieces cut anywhere, gives the same columns; the rows hint only sizes them', async () => {
  const mk = (a, b) => { const t = Float64Array.from({ length: b - a }, (_, i) => (a + i) / 1000); return [t, Float64Array.from(t, Math.sin), Float64Array.from(t, Math.cos)]; };
  const bytes = tableToIPC(tableOf(channels, [mk(0, 1500), mk(1500, 2999), mk(2999, 3000)]), 'stream');
  const whole = await parseArrowSamples(bytes);
  assert.equal(whole.length, 3000);
  // cuts inside the continuation marker, the metadata length, a schema, a body, a value
  const cutSets = [[3], [5, 6, 7], [100, 101, 4096, 9000], Array.from({ length: 60 }, (_, k) => 7 + k * 1237)];
  for (const cuts of cutSets) {
    const ends = [...cuts.filter((c) => c < bytes.length), bytes.length];
    const pieces = ends.map((end, k) => bytes.slice(k ? ends[k - 1] : 0, end));
    for (const expectedRows of [undefined, 3000, 10, 5000, () => 3000, () => undefined]) {
      const store = await readArrowSamples(chunkedResponse(pieces), { expectedRows });
      assert.equal(store.length, 3000);
      assert.deepEqual(store.channels, channels);
      for (const name of ['t', 'x', 'theta']) assert.deepEqual(bits(store.column(name)), bits(whole.column(name)), `${name}, cuts ${cuts.length}, hint ${expectedRows}`);
    }
  }
  // an odd offset of a larger buffer is read as well as an aligned one
  const odd = new Uint8Array(bytes.length + 3);
  odd.set(bytes, 3);
  assert.deepEqual(bits((await readArrowSamples(chunkedResponse([odd.subarray(3)]))).column('x')), bits(whole.column('x')));
  // a body cut short inside a message is an error, not fewer rows
  await assert.rejects(readArrowSamples(chunkedResponse([bytes.slice(0, bytes.length - 100)])), /ends inside a message/);
  await assert.rejects(readArrowSamples(new Response(new Uint8Array(0))), /no schema/);
});

// MCAP files of rollout read back with @mcap/core, the format's own TypeScript reader: the
// summary (statistics, chunk indexes, schema, channel, metadata) is valid and CRC-checked, every
// message equals the stored row, and a time-range read through the chunk index returns exactly
// the rows of that range while reading only the chunks that overlap it.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import test from 'node:test';
import zlib from 'node:zlib';
import { McapIndexedReader, McapStreamReader } from '@mcap/core';
import { parseCsv, runCli, sameBits, writeFixture } from './support.mjs';

// An IReadable over bytes that logs every range read.
function loggingReadable(bytes) {
  const reads = [];
  return {
    reads,
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => {
      reads.push([offset, length]);
      return bytes.subarray(Number(offset), Number(offset + length));
    },
  };
}

const logTimeNs = (t) => (t > 0 ? BigInt(Math.round(t * 1e9)) : 0n);
const decoder = new TextDecoder();

// Checks every message against row-major `truth` of channel `names`; returns the count.
async function expectMessagesEqual(reader, names, truth, width) {
  let i = 0;
  for await (const m of reader.readMessages()) {
    const row = truth.subarray(i * width, (i + 1) * width);
    assert.equal(m.logTime, logTimeNs(row[0]), `row ${i}: log_time`);
    assert.equal(m.publishTime, m.logTime, `row ${i}: publish_time`);
    assert.equal(m.sequence, i);
    const obj = JSON.parse(decoder.decode(m.data));
    assert.deepEqual(Object.keys(obj), names, `row ${i}: the keys are the channels in order`);
    names.forEach((name, c) => {
      if (Number.isFinite(row[c])) {
        assert.ok(sameBits(obj[name], row[c]), `row ${i} ${name}: ${obj[name]} != ${row[c]}`);
      } else {
        assert.equal(obj[name], null, `row ${i} ${name}: a non-finite value is null`);
      }
    });
    ++i;
  }
  return i;
}

test('the fixture MCAP: summary, CRCs, every message, metadata, schema with units', async () => {
  const fx = writeFixture();
  const bytes = fx.bytes('fixture.mcap');
  const names = fx.info.channels.map((c) => c.name);
  const width = names.length;
  const readable = loggingReadable(bytes);
  const reader = await McapIndexedReader.Initialize({ readable });

  // Footer's summary CRC was checked by Initialize; the data section's CRC is the zlib CRC-32 of
  // every byte from the leading magic to the Data End record.
  assert.notEqual(reader.footer.summaryCrc, 0);
  assert.equal(reader.dataSectionCrc, zlib.crc32(bytes.subarray(0, Number(reader.dataEndOffset))));

  const s = reader.statistics;
  assert.equal(s.messageCount, BigInt(fx.info.rows));
  assert.equal(s.channelCount, 1);
  assert.equal(s.schemaCount, 1);
  assert.equal(s.metadataCount, 1);
  assert.equal(s.messageStartTime, 0n);
  assert.equal(s.messageEndTime, logTimeNs(fx.values[(fx.info.rows - 1) * width]));
  assert.deepEqual([...s.channelMessageCounts], [[1, BigInt(fx.info.rows)]]);
  // 16 KiB chunks of ~150-byte messages: many chunks, each indexed.
  assert.ok(reader.chunkIndexes.length > 10, `${reader.chunkIndexes.length} chunks`);
  assert.equal(s.chunkCount, reader.chunkIndexes.length);
  for (const opcode of [0x03, 0x04, 0x08, 0x0b, 0x0d]) {
    assert.ok(reader.summaryOffsetsByOpcode.has(opcode), `a Summary Offset for opcode ${opcode}`);
  }

  const channel = reader.channelsById.get(1);
  assert.equal(channel.topic, fx.info.topic);
  assert.equal(channel.messageEncoding, 'json');
  const schema = reader.schemasById.get(channel.schemaId);
  assert.equal(schema.encoding, 'jsonschema');
  const jsonSchema = JSON.parse(decoder.decode(schema.data));
  assert.deepEqual(Object.keys(jsonSchema.properties), names);
  fx.info.channels.forEach((c) => {
    assert.ok(jsonSchema.properties[c.name].description.includes(`[${c.unit}]`), `unit of ${c.name}`);
  });

  const metadata = [];
  for await (const m of reader.readMetadata({ name: 'rollout' })) metadata.push(m);
  assert.equal(metadata.length, 1);
  assert.deepEqual(Object.fromEntries(metadata[0].metadata), fx.info.metadata);

  assert.equal(await expectMessagesEqual(reader, names, fx.values, width), fx.info.rows);
});

test('the fixture MCAP: a time-range read through the chunk index returns exactly that range', async () => {
  const fx = writeFixture();
  const bytes = fx.bytes('fixture.mcap');
  const width = fx.info.channels.length;
  const readable = loggingReadable(bytes);
  const reader = await McapIndexedReader.Initialize({ readable });
  // t = i ms: [1.2345 s, 1.8 s] holds rows 1235..1800 (log times 1 235 000 000 .. 1 800 000 000 ns,
  // both ends inclusive in readMessages).
  const startTime = 1_234_500_000n;
  const endTime = 1_800_000_000n;
  const expected = [];
  for (let i = 0; i < fx.info.rows; ++i) {
    const ns = logTimeNs(fx.values[i * width]);
    if (ns >= startTime && ns <= endTime) expected.push(i);
  }
  assert.equal(expected[0], 1235);
  assert.equal(expected.at(-1), 1800);

  readable.reads.length = 0;
  const got = [];
  for await (const m of reader.readMessages({ startTime, endTime })) got.push(m.sequence);
  assert.deepEqual(got, expected);

  // Only the chunks whose time span overlaps the range (and their message indexes) were read.
  const overlapping = reader.chunkIndexes.filter((c) => c.messageEndTime >= startTime && c.messageStartTime <= endTime);
  const outside = reader.chunkIndexes.filter((c) => !overlapping.includes(c));
  assert.ok(outside.length > 5, 'most chunks lie outside the range');
  for (const [offset, length] of readable.reads) {
    const inside = overlapping.some((c) => offset >= c.chunkStartOffset &&
      offset + length <= c.chunkStartOffset + c.chunkLength + c.messageIndexLength);
    assert.ok(inside, `read of ${length} bytes at ${offset} lies outside the overlapping chunks`);
  }
});

test('the fixture MCAP read front to back by McapStreamReader (chunk CRCs checked)', () => {
  const fx = writeFixture();
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(fx.bytes('fixture.mcap'));
  const counts = {};
  for (let r; (r = reader.nextRecord());) counts[r.type] = (counts[r.type] ?? 0) + 1;
  assert.ok(reader.done(), 'the stream ends with Footer and magic');
  assert.equal(counts.Message, fx.info.rows);
  assert.equal(counts.Header, 1);
  assert.equal(counts.DataEnd, 1);
  assert.equal(counts.Footer, 1);
  assert.equal(counts.Statistics, 1);
  assert.equal(counts.ChunkIndex, fx.info.rows > 0 ? counts.ChunkIndex : 0);
  assert.ok(counts.ChunkIndex > 10);
});

test('rollout run --mcap: the messages equal the --csv rows of the same run', async () => {
  const dir = runCli('unicycle.straight', ['--csv', 'run.csv', '--mcap', 'run.mcap']);
  const csv = parseCsv(fs.readFileSync(path.join(dir, 'run.csv'), 'utf8'));
  const bytes = new Uint8Array(fs.readFileSync(path.join(dir, 'run.mcap')));
  const reader = await McapIndexedReader.Initialize({ readable: loggingReadable(bytes) });
  assert.equal(reader.statistics.messageCount, BigInt(csv.rows.length));
  assert.ok(csv.rows.length > 200);
  const truth = Float64Array.from(csv.rows.flat());
  assert.equal(await expectMessagesEqual(reader, csv.names, truth, csv.names.length), csv.rows.length);
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push(Object.fromEntries(m.metadata));
  assert.equal(metadata[0].scenario, 'unicycle.straight');
  assert.equal(JSON.parse(metadata[0].params).t_f, 1);
  assert.equal(reader.channelsById.get(1).topic, '/rollout/unicycle.straight');
});

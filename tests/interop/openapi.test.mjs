// api/openapi.json is valid OpenAPI 3.1 by an independent validator
// (@seriousme/openapi-schema-validator: the OpenAPI Initiative's JSON Schemas through Ajv), the
// document the server serves is the same one, and it keeps the sample formats it must document.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import test from 'node:test';
import { Validator } from '@seriousme/openapi-schema-validator';
import { repoRoot, startServer } from './support.mjs';

const file = path.join(repoRoot, 'api', 'openapi.json');
const load = () => JSON.parse(fs.readFileSync(file, 'utf8'));

async function validate(doc) {
  const validator = new Validator();
  const res = await validator.validate(doc);
  return { ...res, version: validator.version };
}

test('api/openapi.json is valid OpenAPI 3.1', async () => {
  const res = await validate(load());
  assert.equal(res.version, '3.1');
  assert.equal(res.valid, true, JSON.stringify(res.errors, null, 2));
});

// Regression: a `description` inside a media type object (it belongs to its schema) made the
// document invalid; the validator must keep telling.
test('the validator rejects a description inside a media type object', async () => {
  const doc = load();
  const csv = doc.paths['/api/runs/{id}/samples'].get.responses['200'].content['text/csv'];
  csv.description = 'metadata lines, a header row, one row per sample';
  const res = await validate(doc);
  assert.equal(res.valid, false);
  assert.ok(JSON.stringify(res.errors).includes('description'));
});

test('the samples operation documents json, csv, mcap, arrow and gzip', () => {
  const get = load().paths['/api/runs/{id}/samples'].get;
  const format = get.parameters.find((p) => p.name === 'format');
  assert.deepEqual(format.schema.enum, ['json', 'csv', 'mcap', 'arrow']);
  const content = get.responses['200'].content;
  for (const type of ['application/json', 'text/csv', 'application/x-mcap', 'application/vnd.apache.arrow.stream']) {
    assert.ok(content[type], `200 documents ${type}`);
  }
  assert.ok(get.parameters.some((p) => p.in === 'header' && p.name === 'Accept-Encoding'));
  assert.deepEqual(Object.keys(get.responses['200'].headers).sort(), ['Content-Disposition', 'Content-Encoding', 'Vary']);
});

test('the server serves the same valid document at /api/openapi.json', async (t) => {
  const server = await startServer();
  t.after(() => server.stop());
  const res = await fetch(`${server.base}/api/openapi.json`);
  assert.equal(res.status, 200);
  const served = await res.json();
  assert.deepEqual(served, load());
  assert.equal((await validate(served)).valid, true);
});

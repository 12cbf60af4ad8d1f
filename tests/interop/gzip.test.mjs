// Content-Encoding: gzip of the samples route on the real server: JSON, CSV and Arrow bodies are
// gzip-coded when Accept-Encoding allows it (q-values respected), with Vary: Accept-Encoding;
// each decodes (node's zlib) to exactly the identity body.
import assert from 'node:assert/strict';
import test from 'node:test';
import zlib from 'node:zlib';
import { rawGet, runToEnd, startServer } from './support.mjs';

let server;
let run;
test.before(async () => {
  server = await startServer();
  run = await runToEnd(server.base, { scenario: 'ball_plate.simultaneous', params: { output_dt: 0.001 } });
  assert.equal(run.status, 'succeeded');
});
test.after(async () => { await server?.stop(); });

const url = (format) => `${server.base}/api/runs/${run.id}/samples?format=${format}`;

for (const format of ['json', 'csv', 'arrow']) {
  test(`format=${format}: gzip-coded when accepted, decoding to the identity body`, async () => {
    const plain = await rawGet(url(format));
    assert.equal(plain.status, 200);
    assert.equal(plain.headers['content-encoding'], undefined);
    assert.match(plain.headers.vary ?? '', /Accept-Encoding/i);

    const coded = await rawGet(url(format), { 'Accept-Encoding': 'br;q=1, gzip;q=0.5' });
    assert.equal(coded.status, 200);
    assert.equal(coded.headers['content-encoding'], 'gzip');
    assert.match(coded.headers.vary ?? '', /Accept-Encoding/i);
    assert.equal(coded.headers['content-type'], plain.headers['content-type']);
    const decoded = zlib.gunzipSync(coded.body);
    assert.ok(decoded.equals(plain.body), `${format}: the decoded body differs from the identity body`);
    assert.ok(plain.body.length > 1_000_000);
    assert.ok(coded.body.length < plain.body.length, `${coded.body.length} < ${plain.body.length}`);
  });
}

test('q=0 refuses gzip, * allows it, identity is the default; MCAP is never gzip-coded', async () => {
  const cases = [
    ['gzip;q=0', undefined],
    ['identity', undefined],
    ['*;q=0.3', 'gzip'],
    ['*, gzip;q=0', undefined],
    ['deflate', undefined],
  ];
  for (const [accept, want] of cases) {
    const res = await rawGet(url('csv'), { 'Accept-Encoding': accept });
    assert.equal(res.status, 200);
    assert.equal(res.headers['content-encoding'], want, `Accept-Encoding: ${accept}`);
  }
  const mcap = await rawGet(url('mcap'), { 'Accept-Encoding': 'gzip' });
  assert.equal(mcap.headers['content-encoding'], undefined);
});

test('an error is not gzip-coded and stays readable problem+json', async () => {
  const res = await rawGet(`${server.base}/api/runs/r_nope/samples?format=csv`, { 'Accept-Encoding': 'gzip' });
  assert.equal(res.status, 404);
  assert.equal(res.headers['content-encoding'], undefined);
  assert.match(JSON.parse(res.body.toString('utf8')).detail, /r_nope/);
});

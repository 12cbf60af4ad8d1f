// The bearer token: where it is sent (state-changing requests and WebSocket URLs only), and the
// 401 -> ask -> repeat loop of the REST client, against a fetch that behaves like a server
// started with --token.
import { test, beforeEach } from 'node:test';
import assert from 'node:assert/strict';
import { authHeaders, withTokenQuery, changesState, getToken, setToken, setTokenPrompt, requestToken } from '../../web/src/token.js';
import { api, ApiError } from '../../web/src/api.js';

beforeEach(() => {
  setToken('');
  setTokenPrompt(null);
});

test('Authorization goes only with POST/PUT/PATCH/DELETE, never with GET', () => {
  assert.deepEqual(authHeaders('POST', 's3cret'), { Authorization: 'Bearer s3cret' });
  assert.deepEqual(authHeaders('delete', 's3cret'), { Authorization: 'Bearer s3cret' });
  assert.deepEqual(authHeaders('GET', 's3cret'), {});
  assert.deepEqual(authHeaders('POST', ''), {});
  assert.ok(changesState('PATCH') && !changesState('HEAD'));
});

test('a WebSocket path gets ?token= (percent-encoded) only when a token is known', () => {
  assert.equal(withTokenQuery('/api/runs/r_1/stream', ''), '/api/runs/r_1/stream');
  assert.equal(withTokenQuery('/api/runs/r_1/stream', 'a b&c'), '/api/runs/r_1/stream?token=a%20b%26c');
  assert.equal(withTokenQuery('/x?y=1', 't'), '/x?y=1&token=t');
});

// A fetch that answers 401 unless the request carries "Bearer good" (like http_app.cc).
function tokenServer() {
  const seen = [];
  globalThis.fetch = async (path, init) => {
    const auth = init.headers.Authorization || null;
    seen.push({ path, method: init.method, auth });
    const ok = init.method === 'GET' || auth === 'Bearer good';
    const body = ok ? JSON.stringify({ id: 'r_1', status: 'queued' }) : JSON.stringify({ title: 'Unauthorized', status: 401, detail: 'needs the token' });
    return new Response(body, { status: ok ? (init.method === 'POST' ? 202 : 200) : 401 });
  };
  return seen;
}

test('a 401 asks for the token, repeats the request with it, and keeps it for the next one', async () => {
  const seen = tokenServer();
  const asked = [];
  setTokenPrompt(async ({ rejected }) => {
    asked.push(rejected);
    return asked.length === 1 ? 'bad' : 'good';
  });
  const run = await api.submitRun({ scenario: 'unicycle.straight' });
  assert.equal(run.id, 'r_1');
  // no token, then the refused "bad" (the second prompt says so), then "good"
  assert.deepEqual(seen.map((s) => s.auth), [null, 'Bearer bad', 'Bearer good']);
  assert.deepEqual(asked, [false, true]);
  assert.equal(getToken(), 'good');
  await api.deleteRun('r_1');
  assert.equal(seen.at(-1).auth, 'Bearer good');
  assert.equal(asked.length, 2, 'a known good token is not asked for again');
  await api.run('r_1');
  assert.equal(seen.at(-1).auth, null, 'GET carries no token');
});

test('declining the prompt gives the caller the 401', async () => {
  tokenServer();
  setTokenPrompt(async () => null);
  await assert.rejects(api.cancelRun('r_1'), (e) => e instanceof ApiError && e.status === 401);
  assert.equal(getToken(), '');
});

test('requests that hit a 401 together share one prompt', async () => {
  let prompts = 0;
  let release;
  setTokenPrompt(() => { prompts++; return new Promise((r) => (release = r)); });
  const a = requestToken();
  const b = requestToken();
  release('good');
  assert.deepEqual(await Promise.all([a, b]), ['good', 'good']);
  assert.equal(prompts, 1);
});

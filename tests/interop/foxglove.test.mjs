// WS /foxglove read by Foxglove's own client (@foxglove/ws-protocol's FoxgloveClient over the
// `ws` package) against a real rollout-server on 127.0.0.1: serverInfo, the advertisement of a
// running run (samples and scene topics), Message Data equal to the stored samples row for row
// (GET /api/runs/{id}/samples), SceneUpdate messages valid against Foxglove's published schema
// (@foxglove/schemas), unadvertise at the end; a client that never reads does not stall a run;
// a foreign Origin, a missing subprotocol or token are refused; bad client messages get an
// error status and leave the connection working.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import WebSocket from 'ws';
import { startServer } from './support.mjs';

const require = createRequire(import.meta.url);
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const { SceneUpdate } = require('@foxglove/schemas/jsonschema');
const Ajv2020 = require('ajv/dist/2020').default;

const SUBPROTOCOL = 'foxglove.websocket.v1';
const decoder = new TextDecoder();

function wsUrl(base, query = '') {
  return base.replace('http://', 'ws://') + '/foxglove' + query;
}

// A FoxgloveClient that records everything; `until(pred, what)` waits (bounded) for a state.
function connect(base, { query = '', headers = {} } = {}) {
  const ws = new WebSocket(wsUrl(base, query), [SUBPROTOCOL], { headers });
  const client = new FoxgloveClient({ ws });
  const state = { serverInfo: null, channels: new Map(), advertised: [], unadvertised: [], status: [],
    messages: new Map(), closed: null, error: null, ws, client };
  client.on('serverInfo', (m) => (state.serverInfo = m));
  client.on('advertise', (cs) => cs.forEach((c) => { state.channels.set(c.id, c); state.advertised.push(c); }));
  client.on('unadvertise', (ids) => state.unadvertised.push(...ids));
  client.on('status', (s) => state.status.push(s));
  client.on('message', (m) => {
    if (!state.messages.has(m.subscriptionId)) state.messages.set(m.subscriptionId, []);
    const bytes = new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength);
    state.messages.get(m.subscriptionId).push({ timestamp: m.timestamp, json: JSON.parse(decoder.decode(bytes)) });
  });
  client.on('close', (e) => (state.closed = e));
  client.on('error', (e) => (state.error = e));
  state.until = async (pred, what, ms = 60000) => {
    const t0 = Date.now();
    while (!pred()) {
      if (Date.now() - t0 > ms) throw new Error(`no ${what} within ${ms} ms (status: ${JSON.stringify(state.status)})`);
      await new Promise((r) => setTimeout(r, 20));
    }
  };
  return state;
}

async function submit(base, request) {
  const res = await fetch(`${base}/api/runs`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(request),
  });
  assert.equal(res.status, 202, await res.clone().text());
  return (await res.json()).id;
}

async function waitFinished(base, id, ms = 60000) {
  const t0 = Date.now();
  for (;;) {
    const run = await (await fetch(`${base}/api/runs/${id}`)).json();
    if (!['queued', 'running'].includes(run.status)) return run;
    if (Date.now() - t0 > ms) throw new Error(`run ${id} still ${run.status} after ${ms} ms`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

// The upgrade's HTTP answer when it is refused: {status, body}.
function refusal(url, protocols, headers = {}) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url, protocols, { headers });
    ws.on('unexpected-response', (_req, res) => {
      let body = '';
      res.on('data', (d) => (body += d));
      res.on('end', () => resolve({ status: res.statusCode, body }));
    });
    ws.on('open', () => { ws.close(); reject(new Error(`${url}: the upgrade was accepted`)); });
    ws.on('error', () => {});
  });
}

function sameBits(a, b) {
  const x = new Float64Array([a, b]);
  const u = new BigUint64Array(x.buffer);
  return u[0] === u[1];
}

test('FoxgloveClient sees a live run advertised, and its messages are the stored samples row for row', async () => {
  const server = await startServer();
  let fox;
  try {
    fox = connect(server.base);
    await fox.until(() => fox.serverInfo, 'serverInfo');
    assert.equal(fox.ws.protocol, SUBPROTOCOL);
    assert.equal(fox.serverInfo.name, 'rollout');
    assert.deepEqual(fox.serverInfo.capabilities, []);
    // Paced at 2x: 4.8 s of simulated time in about 2.4 s, long enough to subscribe mid-run.
    const id = await submit(server.base, { scenario: 'unicycle.straight', params: { t_f: 4 }, mode: 'live', speed: 2 });
    const topic = `/rollout/${id}/unicycle.straight`;
    await fox.until(() => [...fox.channels.values()].some((c) => c.topic === `${topic}/scene`), 'advertisement');
    const samples = [...fox.channels.values()].find((c) => c.topic === topic);
    const scene = [...fox.channels.values()].find((c) => c.topic === `${topic}/scene`);
    assert.equal(samples.encoding, 'json');
    assert.equal(samples.schemaEncoding, 'jsonschema');
    assert.equal(samples.schemaName, 'rollout.unicycle.straight');
    const schema = JSON.parse(samples.schema);
    assert.match(schema.properties.t.description, /\[s\]$/);
    assert.match(schema.properties.x.description, /\[m\]$/);
    assert.match(schema.properties.theta.description, /\[rad\]$/);
    assert.match(schema.properties.v.description, /\[m\/s\]$/);
    assert.equal(scene.schemaName, 'foxglove.SceneUpdate');
    assert.equal(scene.encoding, 'json');
    assert.deepEqual(JSON.parse(scene.schema), SceneUpdate);  // Foxglove's published schema

    const samplesSub = fox.client.subscribe(samples.id);
    const sceneSub = fox.client.subscribe(scene.id);
    await fox.until(() => fox.unadvertised.includes(samples.id) && fox.unadvertised.includes(scene.id), 'unadvertise', 60000);
    const run = await waitFinished(server.base, id);
    assert.equal(run.status, 'succeeded');

    const stored = await (await fetch(`${server.base}/api/runs/${id}/samples`)).json();
    const names = stored.channels.map((c) => c.name);
    const rows = stored.rows;
    assert.equal(rows.length, run.samples);
    const got = fox.messages.get(samplesSub);
    assert.equal(got.length, rows.length, 'one message per stored row, none missing, none twice');
    for (let i = 0; i < rows.length; i++) {
      assert.deepEqual(Object.keys(got[i].json), names);
      for (let c = 0; c < names.length; c++) {
        if (!sameBits(got[i].json[names[c]], rows[i][c])) {
          assert.fail(`row ${i} ${names[c]}: got ${got[i].json[names[c]]}, stored ${rows[i][c]}`);
        }
      }
      assert.equal(got[i].timestamp, BigInt(Math.round(rows[i][0] * 1e9)), `row ${i}: log time = t in ns`);
    }

    // The scene: one SceneUpdate per row, valid against the published schema, the vehicle at
    // (x, y) heading theta.
    const ajv = new Ajv2020({ strict: false });
    const validate = ajv.compile(SceneUpdate);
    const updates = fox.messages.get(sceneSub);
    assert.equal(updates.length, rows.length);
    const ix = names.indexOf('x'), iy = names.indexOf('y'), ith = names.indexOf('theta');
    for (let i = 0; i < rows.length; i += 1) {
      const u = updates[i].json;
      if (i % 50 === 0 || i === rows.length - 1) assert.ok(validate(u), JSON.stringify(validate.errors));
      const vehicle = u.entities.find((e) => e.id === 'vehicle');
      assert.equal(vehicle.frame_id, 'world');
      assert.ok(sameBits(vehicle.cubes[0].pose.position.x, rows[i][ix]));
      assert.ok(sameBits(vehicle.cubes[0].pose.position.y, rows[i][iy]));
      const q = vehicle.cubes[0].pose.orientation;
      const yaw = 2 * Math.atan2(q.z, q.w);
      assert.ok(Math.abs(Math.atan2(Math.sin(yaw - rows[i][ith]), Math.cos(yaw - rows[i][ith]))) < 1e-12);
      const ns = BigInt(Math.round(rows[i][0] * 1e9));
      assert.equal(BigInt(vehicle.timestamp.sec) * 1000000000n + BigInt(vehicle.timestamp.nsec), ns);
      assert.equal(updates[i].timestamp, ns);
      assert.ok(u.entities.some((e) => e.id === 'target'));
    }
    assert.deepEqual(fox.status, []);
  } finally {
    fox?.client.close();
    await server.stop();
  }
});

test('the scenes of ball-plate and arm runs: plate and ball, links', async () => {
  const server = await startServer();
  let fox;
  try {
    fox = connect(server.base);
    await fox.until(() => fox.serverInfo, 'serverInfo');
    const ids = {
      ball: await submit(server.base, { scenario: 'ball_plate.simultaneous', params: { duration: 2 }, mode: 'live', speed: 2 }),
      arm: await submit(server.base, { scenario: 'arm3.no_subtask', params: { duration: 2 }, mode: 'live', speed: 2 }),
    };
    const expect = { ball: ['lower_plate', 'ball', 'plate'], arm: ['links', 'target'] };
    const subs = {};
    for (const [k, id] of Object.entries(ids)) {
      await fox.until(() => [...fox.channels.values()].some((c) => c.topic.startsWith(`/rollout/${id}/`) && c.topic.endsWith('/scene')), `${k} scene advertisement`);
      const ch = [...fox.channels.values()].find((c) => c.topic.startsWith(`/rollout/${id}/`) && c.topic.endsWith('/scene'));
      subs[k] = { ch, sub: fox.client.subscribe(ch.id) };
    }
    for (const [k, { ch }] of Object.entries(subs)) {
      await fox.until(() => fox.unadvertised.includes(ch.id), `${k} unadvertise`);
    }
    for (const [k, id] of Object.entries(ids)) {
      const stored = await (await fetch(`${server.base}/api/runs/${id}/samples`)).json();
      const updates = fox.messages.get(subs[k].sub);
      assert.equal(updates.length, stored.rows.length, k);
      const last = updates[updates.length - 1].json;
      assert.deepEqual(last.entities.map((e) => e.id), expect[k]);
      const names = stored.channels.map((c) => c.name);
      const row = stored.rows[stored.rows.length - 1];
      if (k === 'ball') {
        const ball = last.entities[1].spheres[0];
        assert.ok(sameBits(ball.pose.position.x, row[names.indexOf('xb')]));
        assert.ok(sameBits(ball.pose.position.y, row[names.indexOf('yb')]));
        assert.ok(sameBits(last.entities[2].cubes[0].pose.position.x, row[names.indexOf('xp')]));
      } else {
        const pts = last.entities[0].lines[0].points;
        assert.equal(pts.length, 4);  // base + 3 joints
        assert.ok(Math.abs(pts[3].x - row[names.indexOf('ee_x')]) < 1e-12);
        assert.ok(Math.abs(pts[3].y - row[names.indexOf('ee_y')]) < 1e-12);
      }
    }
  } finally {
    fox?.client.close();
    await server.stop();
  }
});

test('a Foxglove client that never reads does not stall a run, and is dropped', async () => {
  const server = await startServer(['--subscriber-queue', '8', '--ws-write-timeout-ms', '3000']);
  let slow;
  try {
    slow = connect(server.base);
    await slow.until(() => slow.serverInfo, 'serverInfo');
    const id = await submit(server.base, { scenario: 'ball_plate.simultaneous', params: { duration: 40, output_dt: 0.001 }, mode: 'live', speed: 20 });
    await slow.until(() => [...slow.channels.values()].some((c) => c.topic.startsWith(`/rollout/${id}/`) && c.topic.endsWith('/scene')), 'advertisement');
    for (const c of slow.channels.values()) slow.client.subscribe(c.id);
    slow.ws._socket.pause();  // from here on the client reads nothing
    const t0 = Date.now();
    const run = await waitFinished(server.base, id, 30000);
    assert.equal(run.status, 'succeeded');
    assert.ok(run.samples > 20000, `${run.samples} rows`);
    // 40 s at speed 20 is 2 s of pacing; the stalled viewer must not add to it.
    assert.ok(Date.now() - t0 < 15000, `the run took ${Date.now() - t0} ms`);
    slow.ws._socket.resume();
    await slow.until(() => slow.closed, 'the server closing the slow client', 30000);
    // Either the protocol's error status arrived before the close (1013 "too slow"), or the write
    // timeout cut the socket first (1006): both drop the client.
    if (slow.closed.code === 1013) {
      assert.ok(slow.status.some((s) => s.level === 2 && /keep up/.test(s.message)), JSON.stringify(slow.status));
    } else {
      assert.equal(slow.closed.code, 1006);
    }
    // Nothing else is disturbed: a new client connects and sees the server.
    const next = connect(server.base);
    await next.until(() => next.serverInfo, 'serverInfo on a new connection');
    next.client.close();
  } finally {
    await server.stop();
  }
});

test('the upgrade is refused for a foreign Origin, without the subprotocol, and without the token', async () => {
  const server = await startServer(['--token', 'sesame']);
  try {
    const url = wsUrl(server.base, '?token=sesame');
    const foreign = await refusal(url, [SUBPROTOCOL], { Origin: 'http://evil.example' });
    assert.equal(foreign.status, 403);
    const noProtocol = await refusal(url, []);
    assert.equal(noProtocol.status, 400);
    assert.match(JSON.parse(noProtocol.body).detail, /foxglove\.websocket\.v1/);
    const noToken = await refusal(wsUrl(server.base), [SUBPROTOCOL]);
    assert.equal(noToken.status, 401);
    const sameOrigin = connect(server.base, { query: '?token=sesame', headers: { Origin: server.base } });
    await sameOrigin.until(() => sameOrigin.serverInfo, 'serverInfo with the token');
    sameOrigin.client.close();
  } finally {
    await server.stop();
  }
});

test('bad client messages get an error status and the connection keeps working', async () => {
  const server = await startServer();
  let fox;
  try {
    fox = connect(server.base);
    await fox.until(() => fox.serverInfo, 'serverInfo');
    fox.ws.send('{"op":"subscribe","subscriptions":[{"id":1,"channelId":999}]}');
    await fox.until(() => fox.status.length === 1, 'status for an unknown channel');
    assert.equal(fox.status[0].level, 2);
    assert.match(fox.status[0].message, /channel 999: no such channel/);
    fox.ws.send('{"op":"subscribe",');
    await fox.until(() => fox.status.length === 2, 'status for malformed JSON');
    assert.equal(fox.status[1].level, 2);
    assert.match(fox.status[1].message, /malformed JSON/);
    fox.ws.send('{"op":"getParameters","parameterNames":[]}');
    await fox.until(() => fox.status.length === 3, 'status for an unsupported op');
    assert.match(fox.status[2].message, /unsupported operation 'getParameters'/);
    fox.ws.send('{"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]}');
    await fox.until(() => fox.status.length === 4, 'status for a bad id');
    assert.match(fox.status[3].message, /\/subscriptions\/0\/id/);
    fox.ws.send(new Uint8Array([1, 0, 0, 0, 0]));
    await fox.until(() => fox.status.length === 5, 'status for a binary client message');
    assert.equal(fox.status[4].level, 2);
    // Still connected and served: a run is advertised and its rows arrive.
    const id = await submit(server.base, { scenario: 'unicycle.straight', params: { t_f: 1 }, mode: 'live', speed: 4 });
    await fox.until(() => [...fox.channels.values()].some((c) => c.topic === `/rollout/${id}/unicycle.straight`), 'advertisement');
    const ch = [...fox.channels.values()].find((c) => c.topic === `/rollout/${id}/unicycle.straight`);
    const sub = fox.client.subscribe(ch.id);
    await fox.until(() => fox.unadvertised.includes(ch.id), 'unadvertise');
    const run = await waitFinished(server.base, id);
    assert.equal(fox.messages.get(sub).length, run.samples);
    assert.equal(fox.closed, null);
  } finally {
    fox?.client.close();
    await server.stop();
  }
});

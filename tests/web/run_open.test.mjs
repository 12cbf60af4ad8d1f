// A run page's early requests (web/src/run_open.js): the samples and events asked for together
// with the run's document are used only when the document, once it says the run has finished,
// counts exactly what they hold; otherwise they are asked for again.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { requestRunOpen, storedRunData, earlyAnswersFit } from '../../web/src/run_open.js';

// A client whose answers are the given values, recording each call and the signal it got.
function fakeClient({ run, samples, events }) {
  const calls = [];
  // the value is taken when the request is made, as a server answers
  const answer = (v) => (v instanceof Error ? Promise.reject(v) : new Promise((resolve) => resolve(typeof v === 'function' ? v() : v)));
  return {
    calls,
    run: (id) => { calls.push(['run', id]); return answer(run); },
    storedSamples: (id, format, opts = {}) => { calls.push(['samples', id, !!opts.signal]); return answer(samples); },
    events: (id, opts = {}) => { calls.push(['events', id, !!opts.signal]); return answer(events); },
  };
}

const rows = (n) => ({ length: n, tag: `${n} rows` });
const evs = (n) => Array.from({ length: n }, (_, i) => ({ t: i, type: 'e' }));

test('a finished run whose early samples and events are complete is not asked for again', async () => {
  const client = fakeClient({ run: { status: 'succeeded', samples: 30001, events: 2 }, samples: rows(30001), events: evs(2) });
  const early = requestRunOpen('r_1', client);
  // all three leave at once, the samples and events with an abort signal
  assert.deepEqual(client.calls, [['run', 'r_1'], ['samples', 'r_1', true], ['events', 'r_1', true]]);
  const run = await early.run;
  const [store, events] = await storedRunData('r_1', run, early, client);
  assert.equal(store.tag, '30001 rows');
  assert.equal(events.length, 2);
  assert.equal(client.calls.length, 3, 'no request after the document');
});

test('samples taken before the run finished (fewer rows than the document counts) are asked for again', async () => {
  let stored = 1718;
  const client = fakeClient({ run: { status: 'succeeded', samples: 3001, events: 2 }, samples: () => rows(stored), events: evs(2) });
  const early = requestRunOpen('r_2', client);
  stored = 3001;  // the run finishes after the early samples were answered
  const run = await early.run;
  const [store, events] = await storedRunData('r_2', run, early, client);
  assert.equal(store.tag, '3001 rows');
  assert.equal(events.length, 2);
  assert.deepEqual(client.calls.slice(3), [['samples', 'r_2', false]], 'only the samples again, without the abort signal');
});

test('events that miss the last one are asked for again; a failed early request is repeated', async () => {
  let n = 1;
  const client = fakeClient({ run: { status: 'failed', samples: 10, events: 2 }, samples: rows(10), events: () => evs(n) });
  const early = requestRunOpen('r_3', client);
  n = 2;
  const [, events] = await storedRunData('r_3', await early.run, early, client);
  assert.equal(events.length, 2);
  assert.deepEqual(client.calls.slice(3), [['events', 'r_3', false]]);

  let fail = true;
  const c2 = fakeClient({ run: { status: 'succeeded', samples: 10, events: 0 }, samples: () => { if (fail) throw new Error('reset'); return rows(10); }, events: [] });
  const e2 = requestRunOpen('r_4', c2);
  fail = false;
  const [store] = await storedRunData('r_4', await e2.run, e2, c2);
  assert.equal(store.tag, '10 rows');
  assert.deepEqual(c2.calls.slice(3), [['samples', 'r_4', false]]);
});

test('the rule: finished, and both counts equal; a document without counts uses nothing early', () => {
  const ok = { value: rows(5) };
  const ev = { value: evs(1) };
  assert.deepEqual(earlyAnswersFit({ status: 'succeeded', samples: 5, events: 1 }, ok, ev), { samples: true, events: true });
  assert.deepEqual(earlyAnswersFit({ status: 'running', samples: 5, events: 1 }, ok, ev), { samples: false, events: false });
  assert.deepEqual(earlyAnswersFit({ status: 'cancelled', samples: 6, events: 1 }, ok, ev), { samples: false, events: true });
  assert.deepEqual(earlyAnswersFit({ status: 'succeeded' }, ok, ev), { samples: false, events: false });
  assert.deepEqual(earlyAnswersFit({ status: 'succeeded', samples: 5, events: 1 }, { error: new Error('x') }, null), { samples: false, events: false });
});

test('with no early requests both are asked for; a failure of the events is an empty list', async () => {
  const client = fakeClient({ run: null, samples: rows(3), events: new Error('down') });
  const [store, events] = await storedRunData('r_5', { status: 'succeeded', samples: 3, events: 1 }, null, client);
  assert.equal(store.tag, '3 rows');
  assert.deepEqual(events, []);
  const c2 = fakeClient({ run: null, samples: new Error('HTTP 404'), events: [] });
  await assert.rejects(storedRunData('r_6', { status: 'succeeded', samples: 3, events: 0 }, null, c2), /HTTP 404/);
});

test('abort() reaches the samples and events requests, and a failed document is not left unhandled', async () => {
  let signal = null;
  const client = {
    run: () => Promise.reject(new Error('HTTP 404')),
    storedSamples: (id, f, opts) => { signal = opts.signal; return new Promise((_, reject) => opts.signal.addEventListener('abort', () => reject(new Error('aborted')))); },
    events: () => Promise.resolve([]),
  };
  const unhandled = [];
  const onUnhandled = (e) => unhandled.push(e);
  process.on('unhandledRejection', onUnhandled);
  const early = requestRunOpen('r_7', client);
  early.abort();
  assert.equal(signal.aborted, true);
  assert.match((await early.samples).error.message, /aborted/);
  await new Promise((r) => setTimeout(r, 20));
  process.off('unhandledRejection', onUnhandled);
  assert.deepEqual(unhandled, []);
  await assert.rejects(early.run, /HTTP 404/);
});

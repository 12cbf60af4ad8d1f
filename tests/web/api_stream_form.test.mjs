import { test } from 'node:test';
import assert from 'node:assert/strict';
import { problemFieldErrors, fieldForPointer, buildQuery, parseSamples, parseEvents, parseRunList, pointerTokens } from '../../web/src/api.js';
import { reduceStream, initialStreamState } from '../../web/src/stream.js';
import { parseValue, collectParams, boundsText, errorsByField, formatValue } from '../../web/src/form.js';

test('problem+json errors map to form fields by JSON pointer', () => {
  const problem = { type: 'about:blank', title: 'Invalid', status: 422, detail: 'x', errors: [
    { pointer: '/params/rho_n', message: 'must be > 0' },
    { pointer: '/params/q0/2', message: 'must be <= 3.14' },
    { pointer: '/speed', message: 'must be > 0' },
    { pointer: '', message: 'bad' },
    { pointer: '/params/a~1b', message: 'odd name' }] };
  const errs = problemFieldErrors(problem);
  assert.equal(errs.length, 5);
  assert.equal(fieldForPointer('/params/rho_n'), 'params.rho_n');
  assert.equal(fieldForPointer('/params/q0/2'), 'params.q0');
  assert.equal(fieldForPointer('/speed'), 'speed');
  assert.equal(fieldForPointer(''), null);
  assert.deepEqual(pointerTokens('/params/a~1b~0'), ['params', 'a/b~']);
  const by = errorsByField(errs);
  assert.deepEqual(by['params.rho_n'], ['must be > 0']);
  assert.deepEqual(by['params.q0'], ['element 3: must be <= 3.14']);
  assert.deepEqual(by[''], ['bad']);
  assert.deepEqual(by['params.a/b'], ['odd name']);
  assert.deepEqual(problemFieldErrors(null), []);
});

test('buildQuery drops empty filters and encodes the rest', () => {
  assert.equal(buildQuery({ scenario: 'arm3.no_subtask', status: '', label: 'a b', limit: 20, cursor: null }), '?scenario=arm3.no_subtask&label=a+b&limit=20');
  assert.equal(buildQuery({}), '');
});

test('samples parse from rows, columns, or a column object', () => {
  const rows = parseSamples({ channels: [{ name: 't', unit: 's' }, { name: 'x', unit: 'm' }], rows: [[0, 1], [0.01, 2]] });
  const cols = parseSamples({ channels: ['t', 'x'], columns: [[0, 0.01], [1, 2]] });
  const obj = parseSamples({ channels: ['t', 'x'], data: { t: [0, 0.01], x: [1, 2] } });
  const flat = parseSamples({ t: [0, 0.01], x: [1, 2] });
  for (const s of [rows, cols, obj, flat]) {
    assert.equal(s.length, 2);
    assert.deepEqual(Array.from(s.column('x')), [1, 2]);
  }
  assert.throws(() => parseSamples({ nothing: 1 }));
  assert.equal(parseEvents({ events: [{ t: '0.5', type: 'disturbance' }] })[0].t, 0.5);
  assert.deepEqual(parseRunList({ runs: [{ id: 'a' }], next_cursor: 'c' }), { runs: [{ id: 'a' }], next_cursor: 'c' });
});

test('stream reducer: meta, frames, events, status, end; a second meta restarts the history', () => {
  const s = initialStreamState();
  reduceStream(s, { type: 'meta', run: { id: 'r1', status: 'running' }, channels: [{ name: 't' }, { name: 'x' }], output_dt: 0.01, settable_states: ['x', 'y'] });
  reduceStream(s, { type: 'frames', rows: [[0, 1], [0.01, 2]] });
  reduceStream(s, { type: 'event', event: { t: 0.01, type: 'disturbance', detail: '', values: { x: 8 } } });
  reduceStream(s, { type: 'status', status: 'running', progress: 0.5, paused: true, speed: 2 });
  assert.equal(s.store.length, 2);
  assert.equal(s.paused, true);
  assert.equal(s.speed, 2);
  assert.deepEqual(s.settable, ['x', 'y']);
  assert.equal(reduceStream(s, { type: 'end', status: 'succeeded', summary: { final_error: 1e-9 } }), 'end');
  assert.equal(s.ended, true);
  assert.equal(s.run.status, 'succeeded');
  assert.equal(s.summary.final_error, 1e-9);
  reduceStream(s, { type: 'meta', run: { id: 'r1' }, channels: [{ name: 't' }, { name: 'x' }] });
  assert.equal(s.store.length, 0);
  assert.equal(reduceStream(s, { type: 'nonsense' }), null);
});

test('form values parse by schema type', () => {
  const num = { name: 'rho_n', type: 'number', default: 0.05 };
  const int = { name: 'max_cycles', type: 'integer', default: 10 };
  const arr = { name: 'x0', type: 'array', default: [-10, 0, 0] };
  const ch = { name: 'gamma_mode', type: 'string', default: 'exact', choices: ['exact', 'paper'] };
  assert.deepEqual(parseValue(num, ' 1e-3 '), { value: 0.001 });
  assert.equal(parseValue(num, 'abc').error, 'must be a number');
  assert.equal(parseValue(num, '').error, 'required');
  assert.equal(parseValue(int, '2.5').error, 'must be an integer');
  assert.deepEqual(parseValue(arr, '[1, 2 3]'), { value: [1, 2, 3] });
  assert.match(parseValue(arr, '1, x').error, /element 2/);
  assert.equal(formatValue(arr, [-10, 0, 0]), '-10, 0, 0');
  const { params, errors } = collectParams([num, int, arr, ch], { rho_n: '0.05', max_cycles: '12', x0: '-10, 0, 0', gamma_mode: 'paper' });
  assert.deepEqual(params, { max_cycles: 12, gamma_mode: 'paper' });
  assert.deepEqual(errors, {});
  assert.equal(boundsText({ min: 0, max: 100, min_exclusive: true }), 'in (0, 100]');
  assert.equal(boundsText({ min: null, max: 5 }), 'in (-inf, 5]');
  assert.equal(boundsText({ bounds: 'in (0, 1) s' }), 'in (0, 1) s');
});

test('history date filter: local days become created_from (inclusive) and created_to (next midnight, exclusive)', async () => {
  const { dayRange } = await import('../../web/src/api.js');
  const r = dayRange('2024-05-01', '2024-05-03');
  assert.equal(r.created_from, new Date(2024, 4, 1).getTime());
  assert.equal(r.created_to, new Date(2024, 4, 4).getTime());
  // the last day of a month rolls over
  assert.equal(dayRange('', '2024-02-29').created_to, new Date(2024, 2, 1).getTime());
  assert.deepEqual(dayRange('', ''), {});
  assert.deepEqual(dayRange('yesterday', '5/1/2024'), {});
});

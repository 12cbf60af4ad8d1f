// The study form: typed values -> the POST /api/studies body, local type errors and the server's
// JSON pointers -> the field beside which they are shown.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseValueList, buildStudy, slotForPointer, restLabel, errorsBySlot } from '../../web/src/studies/study_spec.js';

const SPECS = new Map([
  ['t_f', { name: 't_f', type: 'number' }],
  ['n', { name: 'n', type: 'integer' }],
  ['x0', { name: 'x0', type: 'array' }],
  ['gamma_mode', { name: 'gamma_mode', type: 'string', choices: ['exact', 'approx'] }],
]);

test('value lists: numbers, integers, bracketed vectors, choices', () => {
  assert.deepEqual(parseValueList(SPECS.get('t_f'), '1, 2 3;4.5'), { values: [1, 2, 3, 4.5] });
  assert.deepEqual(parseValueList(SPECS.get('t_f'), '1, x'), { error: '"x" is not a number', index: 1 });
  assert.deepEqual(parseValueList(SPECS.get('n'), '1, 2.5'), { error: '"2.5" is not an integer', index: 1 });
  assert.deepEqual(parseValueList(SPECS.get('x0'), '[-10, 0, 1.57] [10 0 0]'), { values: [[-10, 0, 1.57], [10, 0, 0]] });
  assert.deepEqual(parseValueList(SPECS.get('x0'), '[1, 2], [3, q]'), { error: '"q" is not a number', index: 1 });
  assert.match(parseValueList(SPECS.get('x0'), '1, 2, 3').error, /bracketed/);
  assert.deepEqual(parseValueList(SPECS.get('gamma_mode'), 'exact, approx'), { values: ['exact', 'approx'] });
  assert.deepEqual(parseValueList(SPECS.get('t_f'), '  '), { error: 'give at least one value' });
});

test('a grid of a value list and a range, with seeds, keep and label', () => {
  const { body, errors } = buildStudy({
    scenario: 'unicycle.straight', params: { p: 4 }, kind: 'grid', seeds: '3', keep: 'summary', label: ' sweep ',
    rows: [{ param: 't_f', source: 'values', values: '1, 2, 3' }, { param: 'beta', source: 'range', from: '0.5', to: '1', steps: '6', log: false }],
  }, SPECS);
  assert.deepEqual(errors, {});
  assert.deepEqual(body, {
    scenario: 'unicycle.straight', params: { p: 4 }, seeds: 3, keep: 'summary', label: 'sweep',
    vary: { grid: [{ param: 't_f', values: [1, 2, 3] }, { param: 'beta', range: { from: 0.5, to: 1, steps: 6, log: false } }] },
  });
});

test('zip and random bodies; steps is sent as typed so the server judges integers', () => {
  const zip = buildStudy({ scenario: 's', kind: 'zip', rows: [{ param: 't_f', source: 'values', values: '1 2' }, { param: 'x0', source: 'values', values: '[1,2,0] [3,4,0]' }] }, SPECS);
  assert.deepEqual(zip.body.vary, { zip: [{ param: 't_f', values: [1, 2] }, { param: 'x0', values: [[1, 2, 0], [3, 4, 0]] }] });
  assert.equal(zip.body.params, undefined);
  const rnd = buildStudy({ scenario: 's', kind: 'random', samples: '200', seed: '7', rows: [{ param: 't_f', dist: 'uniform', a: '1', b: '3' }, { param: 'n', dist: 'normal', a: '0', b: '0.1' }] }, SPECS);
  assert.deepEqual(rnd.errors, {});
  assert.deepEqual(rnd.body.vary, { random: { samples: 200, seed: 7, dists: { t_f: { uniform: [1, 3] }, n: { normal: [0, 0.1] } } } });
  const half = buildStudy({ scenario: 's', kind: 'grid', rows: [{ param: 't_f', source: 'range', from: '1', to: '2', steps: '2.5' }] }, SPECS);
  assert.deepEqual(half.errors, {});
  assert.equal(half.body.vary.grid[0].range.steps, 2.5);
});

test('local type errors carry the pointer the server would use', () => {
  const { errors } = buildStudy({
    scenario: 's', kind: 'grid', seeds: 'many',
    rows: [{ param: 't_f', source: 'values', values: '1, two' }, { param: 'beta', source: 'range', from: '', to: '1', steps: '3' }],
  }, SPECS);
  assert.deepEqual(errors, {
    '/vary/grid/0/values/1': ['"two" is not a number'],
    '/vary/grid/1/range/from': ['must be a number'],
    '/seeds': ['must be a number'],
  });
  assert.deepEqual(buildStudy({ scenario: 's', kind: 'random', samples: '10', rows: [] }, SPECS).errors, { '/vary/random': ['pick at least one parameter to vary'] });
  const r = buildStudy({ scenario: 's', kind: 'random', samples: 'x', seed: 'y', rows: [{ param: 't_f', dist: 'normal', a: '1', b: '' }] }, SPECS);
  assert.deepEqual(Object.keys(r.errors).sort(), ['/vary/random/dists/t_f/normal/1', '/vary/random/samples', '/vary/random/seed']);
});

test('a server pointer goes to the deepest slot that holds it, with what is below it in words', () => {
  const slots = ['/vary/grid/0/values', '/vary/grid/0/range/steps', '/vary/grid/0/param', '/vary/grid/1/param', '/vary/random/dists/t_f', '/seeds', '/params/t_f', '/vary/grid'];
  assert.deepEqual(slotForPointer('/vary/grid/0/values/3', slots), { key: '/vary/grid/0/values', rest: '3' });
  assert.deepEqual(slotForPointer('/vary/grid/0/range/steps', slots), { key: '/vary/grid/0/range/steps', rest: '' });
  assert.deepEqual(slotForPointer('/vary/grid/1', slots), { key: '/vary/grid', rest: '1' });
  assert.equal(slotForPointer('/vary/grid/0/values', ['/vary/grid/0/v']), null);
  assert.equal(slotForPointer('/label', slots), null);
  assert.equal(restLabel('3'), 'value 4');
  assert.equal(restLabel('0/2'), 'value 1, element 3');
  assert.equal(restLabel('normal/1'), 'normal std');
  assert.equal(restLabel('uniform/0'), 'uniform low');
  assert.deepEqual(errorsBySlot([
    { pointer: '/vary/grid/0/values/3', message: 'must be <= 100 s' },
    { pointer: '/vary/random/dists/t_f/normal/1', message: 'must be > 0' },
    { pointer: '', message: 'study of 200000 members is over the cap of 100000' },
    { pointer: '/seeds', message: 'must be an integer >= 1' },
  ], slots), {
    '/vary/grid/0/values': ['value 4: must be <= 100 s'],
    '/vary/random/dists/t_f': ['normal std: must be > 0'],
    '': ['study of 200000 members is over the cap of 100000'],
    '/seeds': ['must be an integer >= 1'],
  });
});

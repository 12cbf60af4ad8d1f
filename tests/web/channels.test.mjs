import { test } from 'node:test';
import assert from 'node:assert/strict';
import { groupChannels, systemOf, commonChannels, pathChannels, formatNumber } from '../../web/src/channels.js';

const ch = (names, unit = 'm') => ['t', ...names].map((name) => ({ name, unit }));

test('systemOf maps scenario ids and run objects to the three systems', () => {
  assert.equal(systemOf('ball_plate.simultaneous_perturbed'), 'ball_plate');
  assert.equal(systemOf('arm3.manipulability'), 'arm');
  assert.equal(systemOf('arm4.polar_circle'), 'arm');
  assert.equal(systemOf({ scenario: 'unicycle.disturbance' }), 'unicycle');
  assert.equal(systemOf({ system: 'arm', scenario: 'x.y' }), 'arm');
});

test('ball-plate channels of section 13 fall into the paper-style groups, each exactly once', () => {
  const names = ['xb', 'yb', 'xp', 'yp', 'phi', 'u', 'v', 'psi', 'att_err', 'xp_dot', 'yp_dot', 'phi_dot',
    'tau', 'tau_ref', 'eta', 'e_c', 'e_u', 'coord_angle', 'phase', 'cx', 'cy', 'e_phys'];
  const groups = groupChannels('ball_plate', ch(names));
  const all = groups.flatMap((g) => g.names);
  assert.equal(all.length, names.length);
  assert.deepEqual(new Set(all), new Set(names));
  assert.deepEqual(groups.find((g) => g.id === 'attitude').names, ['u', 'v', 'psi']);
  assert.ok(groups.find((g) => g.id === 'ball').visible);
});

test('arm joint families are sorted naturally (q10 after q9) and unknown channels grouped by unit', () => {
  const channels = [{ name: 't', unit: 's' }, ...['q10', 'q2', 'q1', 'q9'].map((name) => ({ name, unit: 'rad' })),
    { name: 'foo', unit: 'N' }, { name: 'bar', unit: 'N' }, { name: 'baz', unit: 'J' }];
  const groups = groupChannels('arm', channels);
  assert.deepEqual(groups.find((g) => g.id === 'q').names, ['q1', 'q2', 'q9', 'q10']);
  assert.deepEqual(groups.find((g) => g.id === 'unit:N').names, ['foo', 'bar']);
  assert.deepEqual(groups.find((g) => g.id === 'unit:J').names, ['baz']);
});

test('commonChannels keeps the first list order and drops missing names', () => {
  const a = ch(['x', 'y', 'theta']);
  const b = ch(['theta', 'x']);
  assert.deepEqual(commonChannels([a, b]).map((c) => c.name), ['t', 'x', 'theta']);
});

test('pathChannels and formatNumber', () => {
  assert.deepEqual(pathChannels('arm'), ['ee_x', 'ee_y']);
  assert.equal(formatNumber(1.4621123), '1.462');
  assert.equal(formatNumber(7.2511e-7), '7.251e-7');
  assert.equal(formatNumber(null), '—');
});

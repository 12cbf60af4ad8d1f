// web/src/hash.js: which page a hash names, and that a page's own rewrite of the hash never
// overwrites a hash that already names another page (the race of a link followed while the
// first page was still being built).
import assert from 'node:assert/strict';
import test from 'node:test';
import { pageOfHash, replaceOwnHash } from '../../web/src/hash.js';

test('pageOfHash: the first path part, "new" for an empty hash', () => {
  assert.equal(pageOfHash(''), 'new');
  assert.equal(pageOfHash('#'), 'new');
  assert.equal(pageOfHash('#/'), 'new');
  assert.equal(pageOfHash('#/new?scenario=ball_plate.position'), 'new');
  assert.equal(pageOfHash('#/runs/r_1_a'), 'runs');
  assert.equal(pageOfHash('#/history?label=x'), 'history');
  assert.equal(pageOfHash('#/studies/new'), 'studies');
});

test('replaceOwnHash rewrites only while the hash still names the page', () => {
  const replaced = [];
  globalThis.history = { replaceState: (_s, _t, url) => { replaced.push(url); globalThis.location.hash = url; } };
  globalThis.location = { hash: '#/new' };
  replaceOwnHash('new', '#/new?scenario=a');
  assert.deepEqual(replaced, ['#/new?scenario=a']);
  // a link to a run was followed before the new-run page finished building
  globalThis.location.hash = '#/runs/r_1_a';
  replaceOwnHash('new', '#/new?scenario=b');
  assert.equal(globalThis.location.hash, '#/runs/r_1_a');
  assert.deepEqual(replaced, ['#/new?scenario=a']);
});

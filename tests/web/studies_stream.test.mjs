// The study page's stream state: meta, progress, member and end messages folded in order.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { initialStudyState, reduceStudy, memberRow } from '../../web/src/studies/study_stream.js';

test('progress and member messages update counts and rows; end settles the status', () => {
  const s = initialStudyState({ id: 's1', status: 'queued', counts: { queued: 4 }, progress: 0 });
  assert.equal(reduceStudy(s, { type: 'meta', study: { id: 's1', status: 'queued', counts: { queued: 4 }, progress: 0 } }), 'meta');
  assert.equal(reduceStudy(s, { type: 'progress', counts: { queued: 2, running: 1, succeeded: 1 }, progress: 0.25 }), 'progress');
  assert.equal(s.status, 'running');  // a progress message with work running moves a queued study on
  assert.equal(s.progress, 0.25);
  assert.equal(reduceStudy(s, { type: 'member', member: 3, run_id: 'r3', status: 'succeeded', varied: { t_f: 2, 'x0[0]': 1 }, summary: { arrival_error: 1e-9 } }), 'member');
  assert.deepEqual(s.members.get(3), { member: 3, run_id: 'r3', status: 'succeeded', t_f: 2, 'x0[0]': 1, arrival_error: 1e-9 });
  reduceStudy(s, { type: 'member', member: 3, run_id: 'r3', status: 'succeeded', varied: { t_f: 2 }, summary: {} });
  assert.equal(s.members.size, 1);
  assert.equal(reduceStudy(s, { type: 'end', status: 'failed', counts: { succeeded: 3, failed: 1 } }), 'end');
  assert.equal(s.ended, true);
  assert.equal(s.status, 'failed');
  assert.equal(s.progress, 1);
  assert.deepEqual(s.counts, { succeeded: 3, failed: 1 });
  assert.equal(reduceStudy(s, { type: 'nonsense' }), null);
});

test('a cancelled study keeps the progress it reached; lists of {name, value} are read too', () => {
  const s = initialStudyState();
  reduceStudy(s, { type: 'progress', progress: 0.4, counts: {} });
  reduceStudy(s, { type: 'end', study: { status: 'cancelled', counts: { cancelled: 6, succeeded: 4 } } });
  assert.equal(s.status, 'cancelled');
  assert.equal(s.progress, 0.4);
  assert.deepEqual(memberRow({ member: 0, run_id: 'a', status: 'failed', varied: [{ name: 'p', value: 2 }], summary: null }), { member: 0, run_id: 'a', status: 'failed', p: 2 });
});

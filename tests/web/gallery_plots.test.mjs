// The gallery's plot specs as models (gallery/plot_specs.js), a uPlot chart's data as a model
// (plot_model.js) and the download file names (plot_export.js).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { plotKind, channelsNeeded, channelPlotModel, summaryPlotModel, heatmapCellsOf, heatmapPlotModel, conditionText, withUnit, spansDecades, memberName } from '../../web/src/gallery/plot_specs.js';
import { modelFromUplot } from '../../web/src/plot_model.js';
import { fileName } from '../../web/src/plot_export.js';
import { viridis } from '../../web/src/studies/color_scale.js';

test('plot kinds and the channels a card reads', () => {
  const plots = [{ title: 'a', x: 't', y: ['v', 'w'] }, { title: 'b', x: 'x', y: ['y'] }, { title: 'c', summary: 'end_t', over: 't_f' }, { title: 'd', heatmap: 'e', x: 'p', y: 'q', reduce: 'mean' }];
  assert.deepEqual(plots.map(plotKind), ['channels', 'channels', 'summary', 'heatmap']);
  assert.deepEqual(channelsNeeded(plots), ['t', 'v', 'w', 'x', 'y']);
  assert.equal(withUnit('v', 'm/s'), 'v [m/s]');
  assert.equal(withUnit('count', '1'), 'count');
});

test('a run\'s channel plot: a series per y channel, axis labels with units; x-y in metres keeps its shape', () => {
  const src = [{ name: 'r1', columns: new Map([['t', [0, 1]], ['x', [1, 2]], ['y', [3, 4]], ['v', [5, 6]]]) }];
  const units = { t: 's', x: 'm', y: 'm', v: 'm/s' };
  const m = channelPlotModel({ title: 'Speed', x: 't', y: ['v', 'missing'] }, src, units);
  assert.deepEqual(m.series.map((s) => [s.name, s.y]), [['v', [5, 6]]]);
  assert.equal(m.x.label, 't [s]');
  assert.equal(m.y.label, 'v [m/s]');
  assert.equal(m.equalAspect, false);
  assert.equal(channelPlotModel({ title: 'Path', x: 'x', y: ['y'] }, src, units).equalAspect, true);
});

test('a member is named by its varied values; a noise seed by the member number instead', () => {
  assert.equal(memberName({ member: 1, t_f: 2, start_angle_deg: 30 }, [{ name: 't_f' }, { name: 'start_angle_deg' }]), 't_f = 2, start_angle_deg = 30');
  assert.equal(memberName({ member: 3, noise_std: 0.002, seed: 2.21e15 }, [{ name: 'noise_std' }, { name: 'seed' }]), 'noise_std = 0.002, member 3');
  assert.equal(memberName({ member: 4 }, []), 'member 4');
});

test('study members: one series per member and channel, named by the member', () => {
  const src = [1, 2, 3].map((k) => ({ name: `t_f = ${k}`, columns: { t: [0, 1], v: [k, k] } }));
  const m = channelPlotModel({ title: 'v', x: 't', y: ['v'] }, src, { t: 's', v: 'm/s' });
  assert.deepEqual(m.series.map((s) => s.name), ['t_f = 1', 't_f = 2', 't_f = 3']);
  assert.equal(new Set(m.series.map((s) => s.color)).size, 3);
});

const rows = [
  { member: 0, t_f: 1, seed: 0, group: 'a', e: 1 },
  { member: 1, t_f: 1, seed: 1, group: 'a', e: 3 },
  { member: 2, t_f: 2, seed: 0, group: 'a', e: 5 },
  { member: 3, t_f: 1, seed: 0, group: 'b', e: 10 },
  { member: 4, t_f: 2, seed: 0, group: 'b', e: null },
];
const varied = [{ name: 't_f', unit: 's' }, { name: 'group', unit: '' }];

test('a summary against a parameter: the median over members at each value, a series per group', () => {
  const m = summaryPlotModel({ title: 's', summary: 'e', over: 't_f', group: 'group' }, rows, { columns: [{ name: 't_f', unit: 's' }, { name: 'e', unit: 'm' }], varied });
  assert.deepEqual(m.series.map((s) => [s.name, s.x, s.y]), [['group = a', [1, 2], [2, 5]], ['group = b', [1, 2], [10, null]]]);
  assert.equal(m.x.label, 't_f [s]');
  assert.equal(m.y.label, 'e [m]');
  assert.equal(m.y.log, false, 'e spans one decade');
  assert.equal(spansDecades([1e-12, null, 1e-6]), true);
  assert.equal(spansDecades([0, 1e-12, 1e-6]), false);
});

test('heat-map cells: the reduce of a figure, or the fraction of members a condition holds for', () => {
  const mean = heatmapCellsOf({ heatmap: 'e', x: 't_f', y: 'group', reduce: 'mean' }, rows, varied);
  assert.equal(`${mean.nx}x${mean.ny}`, '2x2');
  assert.deepEqual(Array.from(mean.values), [2, 5, 10, NaN]);
  assert.deepEqual(mean.counts, [2, 1, 1, 1]);
  const holds = (c, r) => typeof r.e === 'number' && r.e < c.lt;
  const frac = heatmapCellsOf({ heatmap: { of: 'e', lt: 2 }, x: 't_f', y: 'group' }, rows, varied, holds);
  assert.deepEqual(Array.from(frac.values), [0.5, 0, 0, 0]);
  const m = heatmapPlotModel({ title: 'h', heatmap: { of: 'e', lt: 2 }, x: 't_f', y: 'group' }, rows, { varied, holds, columns: [{ name: 't_f', unit: 's' }] });
  assert.equal(m.colors[0], viridis(0.5));
  assert.match(m.legend.title, /^fraction with e < 2/);
  assert.equal(m.x.label, 't_f [s]');
  assert.equal(conditionText({ of: 'end_t', minus: 't_f', abs: true, le: 0.001 }), '|end_t - t_f| ≤ 0.001');
});

test('a uPlot chart as a model: its data, visible series with colours, the range and ticks on screen', () => {
  const u = {
    data: [[0, 1, 2], [3, 4, 5], [6, 7, 8]],
    series: [{ label: 't [s]' }, { label: 'x', stroke: () => '#123456', dash: [4, 2] }, { label: 'hidden', show: false, stroke: '#000' }],
    axes: [{ label: 't [s]', _splits: [0, 1, 2], _values: ['0', '1', null] }, {}],
    scales: { x: { min: 0, max: 2 }, y: { min: 2, max: 6 } },
  };
  const m = modelFromUplot(u, { title: 'X', yLabel: 'x [m]' });
  assert.equal(m.series.length, 1);
  assert.deepEqual([m.series[0].name, m.series[0].color, m.series[0].dash, m.series[0].y], ['x', '#123456', [4, 2], [3, 4, 5]]);
  assert.deepEqual([m.x.label, m.y.label, m.y.min, m.y.max], ['t [s]', 'x [m]', 2, 6]);
  assert.deepEqual(m.x.ticks, [{ v: 0, label: '0' }, { v: 1, label: '1' }]);
});

test('file names: prefix and title, lower case, no units or punctuation', () => {
  assert.equal(fileName('r_1715_00a1b2', 'Position (x, y) [m]', 'svg'), 'r_1715_00a1b2-position-x-y.svg');
  assert.equal(fileName('tbg.unicycle.arrival_times', 'Arrival error vs t_f', 'png'), 'tbg.unicycle.arrival_times-arrival-error-vs-t_f.png');
  assert.equal(fileName('', '', 'svg'), 'plot.svg');
});

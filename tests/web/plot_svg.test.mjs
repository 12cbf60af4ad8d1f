// The SVG writer of the plot downloads and the gallery's cards: the file parses as XML, holds
// one named path per series whose points map back to the plotted values, labels its axes with
// units, draws a heat map's cells as rects with their colours, and escapes what it prints.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { lineSvg, heatmapSvg, pathData, axisRange, equalAspect, escapeXml, legendLayout } from '../../web/src/plot_svg.js';
import { parseXml, findAll, pathPieces } from './xml_tree.mjs';

const t = Array.from({ length: 51 }, (_, k) => k * 0.02);
const model = {
  kind: 'line',
  title: 'Position (x, y) [m]',
  x: { label: 't [s]' },
  y: { label: 'x, y [m]' },
  series: [
    { name: 'x', color: '#1c7ed6', x: t, y: t.map((s) => Math.sin(2 * s)) },
    { name: 'y <&> "quoted"', color: '#e8590c', dash: [6, 3], x: t, y: t.map((s) => (s > 0.5 && s < 0.6 ? null : s * s)) },
  ],
};

// Data coordinates of a path's points, through the plot area's stated mapping.
function dataPoints(svg, seriesName) {
  const root = parseXml(svg);
  const area = findAll(root, (e) => e.attrs.class === 'plot-area')[0];
  const a = Object.fromEntries(Object.entries(area.attrs).filter(([k]) => k.startsWith('data-')).map(([k, v]) => [k.slice(5), Number(v)]));
  const path = findAll(area, (e) => e.name === 'path' && e.attrs['data-series'] === seriesName)[0];
  assert.ok(path, `a path for ${seriesName}`);
  const yLog = area.attrs['data-y-log'] === 'true';
  return {
    a,
    pieces: pathPieces(path.attrs.d).map((piece) => piece.map(([px, py]) => {
      const y = a['y-min'] + ((a.top + a.height - py) / a.height) * (a['y-max'] - a['y-min']);
      return [a['x-min'] + ((px - a.left) / a.width) * (a['x-max'] - a['x-min']), yLog ? 10 ** y : y];
    })),
  };
}

test('a line plot is well-formed XML with a named path per series that holds every plotted point', () => {
  const svg = lineSvg(model, { width: 720, height: 440 });
  const root = parseXml(svg);
  assert.equal(root.name, 'svg');
  assert.equal(root.attrs.xmlns, 'http://www.w3.org/2000/svg');
  const paths = findAll(root, (e) => e.name === 'path' && e.attrs.class === 'series');
  assert.deepEqual(paths.map((p) => p.attrs['data-series']), ['x', 'y <&> "quoted"']);
  // each path's <title> is its legend name, for an editor's layers panel
  assert.equal(paths[1].children.find((c) => c.name === 'title').text, 'y <&> "quoted"');
  const { a, pieces } = dataPoints(svg, 'x');
  assert.equal(pieces.length, 1);
  assert.equal(pieces[0].length, t.length);
  // coordinates are written to 0.01 px: a value is recovered to 0.005 px of its axis's range
  const tolX = (0.005 / a.width) * (a['x-max'] - a['x-min']);
  const tolY = (0.005 / a.height) * (a['y-max'] - a['y-min']);
  pieces[0].forEach(([x, y], k) => {
    assert.ok(Math.abs(x - t[k]) <= tolX * 1.01, `x[${k}]`);
    assert.ok(Math.abs(y - Math.sin(2 * t[k])) <= tolY * 1.01, `y[${k}]`);
  });
});

test('a gap (null) in a series splits its path; the points on either side are all there', () => {
  const { pieces } = dataPoints(lineSvg(model), 'y <&> "quoted"');
  const gaps = t.filter((s) => s > 0.5 && s < 0.6).length;
  assert.equal(pieces.length, 2);
  assert.equal(pieces[0].length + pieces[1].length, t.length - gaps);
});

test('axes carry tick labels and the axis labels with their units', () => {
  const root = parseXml(lineSvg(model));
  const texts = (cls) => findAll(root, (e) => e.name === 'text' && e.attrs.class === cls).map((e) => e.text);
  assert.deepEqual(texts('axis-label-x'), ['t [s]']);
  assert.deepEqual(texts('axis-label-y'), ['x, y [m]']);
  // t spans [0, 1]: round ticks at a step of 0.2
  assert.deepEqual(texts('tick-x'), ['0', '0.2', '0.4', '0.6', '0.8', '1']);
  assert.ok(texts('tick-y').length >= 3);
  const legend = findAll(root, (e) => e.attrs.class === 'legend-entry').map((g) => g.children.find((c) => c.name === 'text').text);
  assert.deepEqual(legend, ['x', 'y <&> "quoted"']);
});

test('given ticks (a uPlot axis, a list of levels) are used as they are', () => {
  const root = parseXml(lineSvg({ ...model, x: { label: 'x0', ticks: [{ v: 0, label: '[1, 2]' }, { v: 0.5, label: '[3, 4]' }, { v: 7, label: 'outside' }] } }));
  assert.deepEqual(findAll(root, (e) => e.attrs.class === 'tick-x').map((e) => e.text), ['[1, 2]', '[3, 4]']);
});

test('bars, steps and points are drawn as rects, a stepped path and circles', () => {
  const root = parseXml(lineSvg({
    kind: 'line', title: 'h', x: { label: 'v' }, y: { label: 'n' },
    series: [
      { name: 'bars', color: '#000', style: 'bars', x: [0.5, 1.5, 2.5], y: [1, 3, 2] },
      { name: 'cdf', color: '#111', style: 'step', x: [0, 1, 2], y: [0, 0.5, 1] },
      { name: 'pts', color: '#222', style: 'linepoints', x: [0, 1], y: [1, 2] },
    ],
  }));
  assert.equal(findAll(root, (e) => e.attrs['data-series'] === 'bars')[0].children.filter((c) => c.name === 'rect').length, 3);
  assert.match(findAll(root, (e) => e.attrs['data-series'] === 'cdf')[0].attrs.d, /^M[\d.]+ [\d.]+H[\d.]+V[\d.]+H[\d.]+V[\d.]+$/);
  assert.equal(findAll(root, (e) => e.name === 'circle').length, 2);
});

test('ranges: the data extent, a flat series widened, an empty one [0, 1], equal units on both axes', () => {
  assert.deepEqual(axisRange({}, [[3, NaN, 1, null, 2]]), [1, 3]);
  assert.deepEqual(axisRange({ min: 0 }, [[3, 1]]), [0, 3]);
  assert.deepEqual(axisRange({}, [[5, 5]]), [4.5, 5.5]);
  assert.deepEqual(axisRange({}, [[]]), [0, 1]);
  // 10 m over 500 px and 2 m over 250 px: y grows to 5 m, centred
  assert.deepEqual(equalAspect([0, 10], [-1, 1], 500, 250), [[0, 10], [-2.5, 2.5]]);
});

test('pathData skips non-finite points and starts a piece after each gap', () => {
  assert.equal(pathData([0, 1, 2, 3], [0, NaN, 2, 3], (x) => x, (y) => y), 'M0 0M2 2L3 3');
});

test('a heat map writes one rect per cell with its colour and value, labels and a colour bar', () => {
  const svg = heatmapSvg({
    kind: 'heatmap', title: 'Converged fraction', x: { label: 'rho_ratio', levels: ['0.9', '1', '1.1'] }, y: { label: 'noise_std [m]', levels: ['0', '0.001'] },
    nx: 3, ny: 2, values: [1, 1, 0.5, 0.2, NaN, 0], colors: ['#a', '#b', '#c', '#d', '#e', '#f'],
    legend: { title: 'fraction converged', stops: ['#000', '#fff'], ticks: [{ t: 0, label: '0' }, { t: 1, label: '1' }] },
  });
  const root = parseXml(svg);
  const cells = findAll(root, (e) => e.name === 'rect' && e.attrs['data-i'] !== undefined);
  assert.equal(cells.length, 6);
  const at = (i, j) => cells.find((c) => c.attrs['data-i'] === String(i) && c.attrs['data-j'] === String(j));
  assert.equal(at(2, 0).attrs.fill, '#c');
  assert.equal(at(2, 0).attrs['data-value'], '0.5');
  assert.equal(at(1, 1).attrs['data-value'], '');
  // j = 0 is the bottom row
  assert.ok(Number(at(0, 0).attrs.y) > Number(at(0, 1).attrs.y));
  const texts = findAll(root, (e) => e.name === 'text').map((e) => e.text);
  for (const s of ['rho_ratio', 'noise_std [m]', '0.9', '1.1', '0.001', 'fraction converged']) assert.ok(texts.includes(s), s);
  assert.equal(findAll(root, (e) => e.name === 'linearGradient').length, 1);
});

test('escapeXml escapes the five XML specials', () => {
  assert.equal(escapeXml(`<a & "b" 'c'>`), '&lt;a &amp; &quot;b&quot; &apos;c&apos;&gt;');
});

test('a log y axis maps log10 of the values, ticks at powers of ten, and leaves out values <= 0', () => {
  const ys = [1e-12, 1e-9, 0, 1e-6, 1e-3];
  const svg = lineSvg({ kind: 'line', title: 'e', x: { label: 'k' }, y: { label: 'e [m]', log: true }, series: [{ name: 'e', color: '#000', x: [0, 1, 2, 3, 4], y: ys }] });
  const root = parseXml(svg);
  const { pieces } = dataPoints(svg, 'e');
  assert.equal(pieces.length, 2, 'the 0 breaks the line');
  const back = pieces.flat().map(([, y]) => y);
  // 0.01 px of a 300 px axis over about ten decades: 2e-4 of a decade
  [1e-12, 1e-9, 1e-6, 1e-3].forEach((v, k) => assert.ok(Math.abs(Math.log10(back[k]) - Math.log10(v)) < 5e-4, `${v}`));
  const ticks = findAll(root, (e) => e.attrs.class === 'tick-y').map((e) => e.text);
  // ten decades: every second power of ten
  assert.deepEqual(ticks, ['1e-12', '1e-10', '1e-8', '1e-6', '1e-4']);
});

test('the legend: one column on a narrow plot, names shortened to it, the rest counted', () => {
  const many = Array.from({ length: 24 }, (_, k) => ({ name: `theta0 = 1.571, start_angle_deg = ${k * 30}`, color: '#000', x: [0], y: [0] }));
  const narrow = legendLayout(many, 250);
  assert.equal(narrow.cols, 1);
  assert.equal(narrow.entries.length, 5);
  assert.equal(narrow.more, 19);
  assert.ok(narrow.entries.every((e) => e.label.length * 6.6 <= 250 - 30 + 6.6 && e.label.endsWith('…')));
  const wide = legendLayout(many, 640);
  assert.deepEqual([wide.cols, wide.entries.length, wide.more, wide.rows], [2, 11, 13, 6]);
  // every series keeps its full name on its path, whatever the legend shows
  const root = parseXml(lineSvg({ kind: 'line', title: 't', x: {}, y: {}, series: many }, { width: 340 }));
  assert.equal(findAll(root, (e) => e.name === 'path' && e.attrs['data-series'] === many[23].name).length, 1);
});

// The Gallery page and the plot downloads end to end: the real rollout-server (ROLLOUT_SERVER)
// with a small catalogue of its own (fixtures/figures.json: a run, a study with a summary plot, a
// heat-map study, an entry whose check cannot hold) and headless Chromium. Every entry is listed;
// Run ends in pass, the impossible entry in fail with its check's text; the SVG downloads parse
// in the browser and hold the plotted series, the PNGs are PNGs, on the gallery, a run page and
// a study page. The page's load time is measured with the repository's own catalogue.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { startServer, launchBrowser, newPage, screenshot, until, repoRoot } from './harness.mjs';

const fixture = path.join(repoRoot, 'tests', 'e2e', 'fixtures', 'figures.json');
const entries = JSON.parse(fs.readFileSync(fixture, 'utf8')).figures;
const catalogue = path.join(repoRoot, 'api', 'figures.json');

let server;
let browser;
// the server with the repository's catalogue, whose entries run while the other tests do
let real;
let realRun;

async function api(p) {
  const res = await fetch(server.base + p);
  return res.json();
}

async function openPage(p, viewport) {
  const { page, errors } = await newPage(browser.context);
  if (viewport) await page.setViewportSize(viewport);
  await page.goto(server.base + p);
  return { page, errors };
}

async function closePage(p) {
  assert.deepEqual(p.errors, [], 'no console errors or uncaught exceptions');
  await p.page.close();
}

const card = (id) => `.figure-card[data-figure="${id}"]`;
const stateOf = (page, id) => page.getAttribute(card(id), 'data-state');

// Clicks a download button; the file's name and bytes.
async function download(page, selector) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  const file = await dl.path();
  return { name: dl.suggestedFilename(), bytes: fs.readFileSync(file) };
}

// An SVG file parsed by the browser's DOMParser: whether it parsed, its axis labels, and per
// series path the points mapped back to data coordinates through the plot area's stated range.
function readSvg(page, text) {
  return page.evaluate((svgText) => {
    const doc = new DOMParser().parseFromString(svgText, 'image/svg+xml');
    if (doc.querySelector('parsererror') || doc.documentElement.nodeName !== 'svg') return { parsed: false };
    const area = doc.querySelector('.plot-area');
    const n = (k) => Number(area ? area.getAttribute(`data-${k}`) : NaN);
    const series = [...doc.querySelectorAll('path.series')].map((p) => {
      const pts = [...p.getAttribute('d').matchAll(/[ML](-?[\d.]+) (-?[\d.]+)/g)].map((m) => [
        n('x-min') + ((Number(m[1]) - n('left')) / n('width')) * (n('x-max') - n('x-min')),
        n('y-min') + ((n('top') + n('height') - Number(m[2])) / n('height')) * (n('y-max') - n('y-min')),
      ]);
      return { name: p.dataset.series, pts };
    });
    const texts = (sel) => [...doc.querySelectorAll(sel)].map((t) => t.textContent);
    return {
      parsed: true, series, xLabel: texts('.axis-label-x')[0], yLabel: texts('.axis-label-y')[0],
      tol: { x: (0.006 / n('width')) * (n('x-max') - n('x-min')), y: (0.006 / n('height')) * (n('y-max') - n('y-min')) },
      cells: doc.querySelectorAll('rect[data-i]').length,
    };
  }, text);
}

const isPng = (bytes) => bytes.subarray(0, 8).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]));

// Each point of an SVG series lies on a sample row: same t, same value, to the 0.01 px the file
// writes coordinates in.
function assertOnSamples(svgSeries, tol, rows, col) {
  let k = 0;
  for (const [t, v] of svgSeries.pts) {
    while (k < rows.length && rows[k][0] < t - tol.x) k++;
    assert.ok(k < rows.length && Math.abs(rows[k][0] - t) <= tol.x, `a sample at t = ${t}`);
    assert.ok(Math.abs(rows[k][col] - v) <= tol.y, `${svgSeries.name} at t = ${t}: ${v} vs ${rows[k][col]}`);
  }
}

before(async () => {
  server = await startServer(process.env.ROLLOUT_SERVER, ['--figures', fixture]);
  browser = await launchBrowser();
  real = await startServer(process.env.ROLLOUT_SERVER, ['--figures', catalogue]);
  realRun = runCatalogue(real.base, JSON.parse(fs.readFileSync(catalogue, 'utf8')).figures, 90000);
  // a failure is the load test's to report
  realRun.catch(() => {});
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
  if (real) await real.stop();
});

test('the first page points to the gallery; it lists every catalogue entry, none run yet', async () => {
  const p = await openPage('/#/new');
  const { page } = p;
  await page.waitForSelector('[data-testid=gallery-hint] a[href="#/gallery"]');
  await page.click('nav a[data-page=gallery]');
  await page.waitForSelector('.page[data-ready=true]');
  assert.deepEqual(await page.$$eval('.figure-card', (c) => c.map((e) => e.dataset.figure)), entries.map((e) => e.id));
  assert.deepEqual(await page.$$eval('.figure-card', (c) => c.map((e) => e.dataset.state)), entries.map(() => 'not-run'));
  assert.equal(await page.textContent(`${card('fixture.straight')} [data-testid=figure-mark]`), '○ not run yet');
  assert.equal(await page.locator('[data-action=run-figure]:enabled').count(), entries.length);
  assert.match(await page.textContent('[data-testid=gallery-tally]'), /^4 figures: 0 pass, 0 fail, 4 not run yet/);
  // a card's id links to it: the page opens scrolled to that card
  assert.equal(await page.getAttribute(`${card('fixture.impossible')} .figure-link`, 'href'), '#/gallery?figure=fixture.impossible');
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.click(`${card('fixture.impossible')} .figure-link`);
  // the last card: scrolled as far as the page goes, its top on screen
  await until(async () => page.evaluate((sel) => {
    const top = document.querySelector(sel)?.getBoundingClientRect().top;
    return scrollY > 0 && top >= 0 && top < innerHeight - 100;
  }, card('fixture.impossible')), { message: 'the linked card on screen' });
  await closePage(p);
});

test('Run: the entries end with pass marks, the impossible one with fail and its check\'s text', async () => {
  const p = await openPage('/#/gallery');
  const { page } = p;
  await page.waitForSelector('.page[data-ready=true]');
  for (const e of entries) await page.click(`${card(e.id)} [data-action=run-figure]`);
  await until(async () => {
    const states = await page.$$eval('.figure-card', (c) => c.map((e) => e.dataset.state));
    return states.every((s) => s === 'pass' || s === 'fail') && states;
  }, { timeout: 60000, message: 'every card marked' });
  for (const e of entries) assert.equal(await stateOf(page, e.id), e.id === 'fixture.impossible' ? 'fail' : 'pass', e.id);
  const failed = `${card('fixture.impossible')} .figure-checks li[data-passed=false]`;
  assert.equal(await page.textContent(`${failed} .check-text`), 'arrival error below zero (impossible on purpose)');
  assert.match(await page.textContent(`${failed} .check-detail`), /^arrival_error < 0 fails \(0 of 2 members\): member 0: /);
  // the failing members link to their runs
  const failing = (await api('/api/studies?label=figure%3Afixture.impossible&limit=1')).studies[0];
  const runIds = (await api(`/api/studies/${failing.id}/members?format=json`)).rows.map((r) => `#/runs/${r.run_id}`);
  assert.deepEqual(await page.$$eval(`${failed} .check-detail a`, (a) => a.map((x) => x.getAttribute('href'))), runIds);
  // the card's result is the newest one stored under the entry's label, and it links to it
  const run = (await api('/api/runs?label=figure%3Afixture.straight&limit=1')).runs[0];
  assert.equal(await page.getAttribute(card('fixture.straight'), 'data-result'), run.id);
  assert.equal(await page.getAttribute(`${card('fixture.straight')} [data-action=open-result]`, 'href'), `#/runs/${run.id}`);
  const study = (await api('/api/studies?label=figure%3Afixture.arrival_times&limit=1')).studies[0];
  assert.equal(await page.getAttribute(`${card('fixture.arrival_times')} [data-action=open-result]`, 'href'), `#/studies/${study.id}`);
  // every plot of every card is drawn
  await until(async () => (await page.locator('.figure-card[data-plotted=true]').count()) === entries.length, { message: 'every card plotted' });
  assert.equal(await page.locator('.gallery-plot[data-drawn=true]').count(), entries.reduce((n, e) => n + e.plots.length, 0));
  assert.equal(await page.locator(`${card('fixture.start_map')} .gallery-plot[data-plot-kind=heatmap] rect[data-i]`).count(), 16);
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.evaluate(() => scrollTo(0, 0));
  await page.waitForTimeout(200);
  await screenshot(page, 'gallery-desktop');
  await page.setViewportSize({ width: 390, height: 844 });
  await page.evaluate(() => scrollTo(0, 0));
  await page.waitForTimeout(300);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth) <= 1, 'the gallery fits a phone');
  await screenshot(page, 'gallery-phone');
  await closePage(p);
});

test('gallery downloads: the SVG parses and holds the run\'s samples, the PNG is a PNG', async () => {
  const p = await openPage('/#/gallery');
  const { page } = p;
  await page.waitForSelector(`${card('fixture.straight')}[data-plotted=true]`);
  const plot = `${card('fixture.straight')} .gallery-plot:first-child`;
  const svg = await download(page, `${plot} [data-export=svg]`);
  assert.equal(svg.name, 'fixture.straight-distance-and-speed.svg');
  const doc = await readSvg(page, svg.bytes.toString('utf8'));
  assert.ok(doc.parsed, 'the SVG parses');
  assert.deepEqual(doc.series.map((s) => s.name), ['r', 'v']);
  assert.equal(doc.xLabel, 't [s]');
  assert.equal(doc.yLabel, 'r, v [m, m/s]');
  const run = (await api('/api/runs?label=figure%3Afixture.straight&limit=1')).runs[0];
  const samples = await api(`/api/runs/${run.id}/samples?format=json&channels=t,r,v`);
  // a 241-row run is read whole for its card: one point per sample row
  assert.equal(doc.series[0].pts.length, samples.rows.length);
  assertOnSamples(doc.series[0], doc.tol, samples.rows, 1);
  assertOnSamples(doc.series[1], doc.tol, samples.rows, 2);
  const png = await download(page, `${plot} [data-export=png]`);
  assert.equal(png.name, 'fixture.straight-distance-and-speed.png');
  assert.ok(isPng(png.bytes), 'PNG magic bytes');
  const heat = await download(page, `${card('fixture.start_map')} .gallery-plot:first-child [data-export=svg]`);
  assert.equal((await readSvg(page, heat.bytes.toString('utf8'))).cells, 8);
  await closePage(p);
});

test('run page downloads: each time plot\'s SVG holds its plotted points; PNG too', async () => {
  const run = (await api('/api/runs?label=figure%3Afixture.straight&limit=1')).runs[0];
  const p = await openPage(`/#/runs/${run.id}`);
  const { page } = p;
  await page.waitForSelector('.plot[data-points]');
  const first = '.plot-grid .plot:first-child';
  const points = Number(await page.getAttribute(first, 'data-points'));
  const svg = await download(page, `${first} [data-export=svg]`);
  assert.match(svg.name, new RegExp(`^${run.id}-[a-z0-9-]+\\.svg$`));
  const doc = await readSvg(page, svg.bytes.toString('utf8'));
  assert.ok(doc.parsed);
  assert.ok(doc.series.length >= 1);
  assert.equal(doc.xLabel, 't [s]');
  assert.match(doc.yLabel, /\[m\]$/);
  const names = doc.series.map((s) => s.name);
  const samples = await api(`/api/runs/${run.id}/samples?format=json&channels=t,${names.join(',')}`);
  for (const [k, s] of doc.series.entries()) {
    assert.equal(s.pts.length, points, `${s.name}: as many points as the plot drew`);
    assertOnSamples(s, doc.tol, samples.rows, k + 1);
  }
  assert.ok(isPng((await download(page, `${first} [data-export=png]`)).bytes));
  await closePage(p);
});

test('study page downloads: the line of a summary figure, the overlay of paths; compare offers them too', async () => {
  const study = (await api('/api/studies?label=figure%3Afixture.arrival_times&limit=1')).studies[0];
  const members = await api(`/api/studies/${study.id}/members?format=json`);
  const p = await openPage(`/#/studies/${study.id}`);
  const { page } = p;
  await page.waitForSelector('[data-view=line][data-drawn=true]');
  await page.selectOption('[data-testid=line-figure]', 'arrival_error');
  const svg = await download(page, '[data-view=line] [data-export=svg]');
  assert.equal(svg.name, `${study.id}-arrival_error-against-t_f.svg`);
  const doc = await readSvg(page, svg.bytes.toString('utf8'));
  assert.ok(doc.parsed);
  assert.equal(doc.xLabel, 't_f [s]');
  assert.equal(doc.yLabel, 'arrival_error [m]');
  const byTf = [...members.rows].sort((a, b) => a.t_f - b.t_f);
  assert.equal(doc.series[0].pts.length, 3);
  doc.series[0].pts.forEach(([x, y], k) => {
    assert.ok(Math.abs(x - byTf[k].t_f) <= doc.tol.x);
    assert.ok(Math.abs(y - byTf[k].arrival_error) <= doc.tol.y);
  });
  await page.waitForSelector('[data-view=overlay][data-drawn=true]');
  const paths = await readSvg(page, (await download(page, '[data-view=overlay] [data-export=svg]')).bytes.toString('utf8'));
  assert.equal(paths.series.length, 3, 'one path per member');
  assert.ok(isPng((await download(page, '[data-view=overlay] [data-export=png]')).bytes));
  // a grid's heat map: a rect per cell holding the median of the figure over its members
  const grid = (await api('/api/studies?label=figure%3Afixture.start_map&limit=1')).studies[0];
  const gridRows = (await api(`/api/studies/${grid.id}/members?format=json`)).rows;
  await page.goto(`${server.base}/#/studies/${grid.id}`);
  await page.waitForSelector('[data-view=heatmap][data-drawn=true]');
  await page.selectOption('[data-testid=heatmap-figure]', 'arrival_error');
  const heat = (await download(page, '[data-view=heatmap] [data-export=svg]')).bytes.toString('utf8');
  const cells = await page.evaluate((text) => [...new DOMParser().parseFromString(text, 'image/svg+xml').querySelectorAll('rect[data-i]')].map((r) => Number(r.dataset.value)), heat);
  assert.equal(cells.length, 8);
  assert.deepEqual([...cells].sort((a, b) => a - b), gridRows.map((r) => r.arrival_error).sort((a, b) => a - b), 'one member per cell: the cell is its value');
  const ids = members.rows.slice(0, 2).map((r) => r.run_id);
  await page.goto(`${server.base}/#/compare?ids=${ids.join(',')}`);
  await page.waitForSelector('.plot[data-points]');
  const cmp = await download(page, '.plot-grid .plot:first-child [data-export=svg]');
  assert.match(cmp.name, new RegExp(`^compare-${ids[0]}-`));
  assert.ok((await readSvg(page, cmp.bytes.toString('utf8'))).series.length >= 2);
  await closePage(p);
});

test('Run all sends one entry at a time and waits out a full queue (429, Retry-After) before trying again', async () => {
  const { page, errors } = await newPage(browser.context, { expected: [429] });
  // the server's own 429 needs a queue filled at the right moment; the browser-side answer
  // is the same bytes, given once to the first run submitted
  let refused = 0;
  const posts = [];
  await page.route('**/api/{runs,studies}', async (route) => {
    if (route.request().method() !== 'POST') return route.continue();
    posts.push({ t: Date.now(), url: route.request().url() });
    if (!refused++) {
      return route.fulfill({ status: 429, headers: { 'Content-Type': 'application/problem+json', 'Retry-After': '1' }, body: JSON.stringify({ type: 'urn:rollout:problem:queue-full', title: 'Run queue is full', status: 429, detail: 'the run queue is full (1 waiting); retry later', errors: [] }) });
    }
    return route.continue();
  });
  await page.goto(`${server.base}/#/gallery`);
  await page.waitForSelector('.page[data-ready=true]');
  const before = await api('/api/runs?label=figure%3Afixture.straight&limit=1');
  await page.click('[data-action=run-all]');
  await page.waitForSelector(`${card('fixture.straight')} [data-testid=figure-mark]:text("server queue full, retrying in 1 s")`);
  // nothing else is sent while the first entry waits
  await page.waitForTimeout(500);
  assert.equal(posts.length, 1);
  await until(async () => (await page.isEnabled('[data-action=run-all]')) && (await page.$$eval('.figure-card', (c) => c.map((e) => e.dataset.state))).every((st) => st === 'pass' || st === 'fail'), { timeout: 60000, message: 'Run all finished' });
  assert.equal(posts.length, entries.length + 1, 'every entry sent once more after the refused one');
  assert.ok(posts[1].t - posts[0].t >= 900, 'the retry waited Retry-After');
  const after = await api('/api/runs?label=figure%3Afixture.straight&limit=1');
  assert.notEqual(after.runs[0].id, before.runs[0].id, 'a new run of the entry');
  assert.equal(await page.getAttribute(card('fixture.straight'), 'data-result'), after.runs[0].id);
  assert.deepEqual(errors, []);
  await page.close();
});

// Submits every entry of a catalogue (label figure:<id>, a full queue waited out) and waits for
// them to end, at most `budget` ms: the load test then reads a stored result for each card.
async function runCatalogue(base, figures, budget) {
  const t0 = Date.now();
  const submitted = [];
  for (const e of figures) {
    const kind = e.run ? 'runs' : 'studies';
    for (;;) {
      const res = await fetch(`${base}/api/${kind}`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ ...(e.run || e.study), label: `figure:${e.id}` }) });
      if (res.status === 429) { await new Promise((r) => setTimeout(r, 500)); continue; }
      const text = await res.text();
      assert.equal(res.status, 202, `${e.id}: ${text}`);
      submitted.push({ kind, id: JSON.parse(text).id });
      break;
    }
  }
  const done = (s) => ['succeeded', 'failed', 'cancelled', 'interrupted'].includes(s);
  for (const r of submitted) {
    while (Date.now() - t0 < budget && !done((await (await fetch(`${base}/api/${r.kind}/${r.id}`)).json()).status)) await new Promise((res) => setTimeout(res, 250));
  }
  return Date.now() - t0;
}

// Opens the gallery in a new tab: when every mark was read and the cards on screen drawn, in ms
// after the navigation began.
async function openGallery(base) {
  const { page, errors } = await newPage(browser.context);
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.goto(`${base}/#/gallery`);
  await page.waitForSelector('.page[data-ready=true]', { timeout: 15000 });
  const ms = Number(await page.getAttribute('.page', 'data-ready-at'));
  return { page, errors, ms };
}

test('the gallery with the repository\'s catalogue, every entry run, opens and draws every card', async () => {
  const figures = JSON.parse(fs.readFileSync(catalogue, 'utf8')).figures;
  // the entries were submitted when the tests began: by now most have run
  const ranMs = await realRun;
  // the first visit compiles the viewer's modules; later ones have them cached, as a person
  // coming back to the gallery does. The best of three: other processes on a small CI machine
  // (a build, this test's server) only ever add to the time.
  const first = await openGallery(real.base);
  await first.page.close();
  const later = [];
  for (let k = 0; k < 3; k++) {
    const v = await openGallery(real.base);
    later.push(v);
    if (k < 2) await v.page.close();
  }
  const again = later[2];
  const { page } = again;
  const best = Math.min(...later.map((v) => v.ms));
  console.log(`gallery: ${figures.length} entries (all run ${ranMs} ms after the tests began); every mark read and the cards on screen drawn ${first.ms} ms after navigation on the first visit, ${later.map((v) => v.ms).join(', ')} ms on the next three`);
  assert.equal(await page.locator('.figure-card').count(), figures.length);
  assert.equal(await page.locator('.figure-card[data-state=not-run]').count(), 0, 'every card has a stored result');
  // scrolled through, every card draws its plots, none fails to
  for (let y = 0; y < await page.evaluate(() => document.documentElement.scrollHeight); y += 1200) {
    await page.evaluate((top) => scrollTo(0, top), y);
    await page.waitForTimeout(30);
  }
  await until(async () => (await page.locator('.figure-card[data-plotted]').count()) === figures.length, { message: 'every card plotted' });
  assert.deepEqual(await page.$$eval('.figure-card:not([data-plotted=true])', (c) => c.map((e) => e.dataset.figure)), []);
  assert.equal(await page.locator('.gallery-plot[data-drawn=true]').count(), figures.reduce((n, e) => n + e.plots.length, 0));
  await page.evaluate(() => scrollTo(0, 0));
  await screenshot(page, 'gallery-catalogue-desktop');
  assert.deepEqual([...first.errors, ...later.flatMap((v) => v.errors)], []);
  await page.close();
  // The time to open is a benchmark figure (BENCHMARKS.md, Viewer: the gallery, < 1 s on a quiet
  // machine), not a test bound: on a loaded CI machine it doubles. This bound only catches a hang.
  assert.ok(best < 5000, `opens in ${best} ms`);
});

// A run page opened after another one of the same system draws on the charts and the canvas the
// last page left (web/src/plot_pool.js, WorldCanvas `keep`): what it shows must be its own run,
// as a page built from nothing would show it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, newPage, until } from './harness.mjs';

let server;
let browser;

before(async () => {
  server = await startServer(process.env.ROLLOUT_SERVER);
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

async function json(path, init) {
  const res = await fetch(server.base + path, init);
  return res.json();
}

async function storedRun(params) {
  const run = await json('/api/runs', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ scenario: 'unicycle.straight', params }) });
  const done = await until(async () => {
    const r = await json(`/api/runs/${run.id}`);
    return ['succeeded', 'failed', 'cancelled'].includes(r.status) ? r : null;
  }, { timeout: 60000, message: `run ${run.id} done` });
  assert.equal(done.status, 'succeeded');
  return run.id;
}

async function open(page, id) {
  await page.evaluate(() => { location.hash = '#/new'; });
  await page.waitForSelector('.param-row');
  await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, id);
  await page.waitForSelector('[data-testid=summary][data-ready=true]');
}

const plotState = (page) => page.$$eval('.plot', (list) => list.map((f) => ({ group: f.dataset.group, tLast: Number(f.dataset.tLast), points: Number(f.dataset.points) })));

// Pixels of the run page's path canvas that are not the background (the canvas is 2-D: read back).
const pathInk = (page) => page.evaluate(() => {
  const c = document.querySelector('.anim canvas.world-canvas');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0) n++;
  return n;
});

test('a run page after another one of the same system shows its own run on the kept charts and canvas', async () => {
  // different lengths and spacings: 101 rows (each a plotted point) after 3 001 rows
  const first = await storedRun({ duration: 3, output_dt: 0.001 });
  const second = await storedRun({ duration: 5, output_dt: 0.05 });
  const doc = await json(`/api/runs/${second}/samples?format=json`);
  const events = await json(`/api/runs/${second}/events`);
  const { page, errors } = await newPage(browser.context);
  await page.goto(`${server.base}/#/new`);
  await page.waitForSelector('.param-row');

  await open(page, first);
  const before = await plotState(page);
  assert.ok(before.length >= 2, 'the first run has plots');
  const kept = await page.evaluateHandle(() => ({ plot: document.querySelector('.plot canvas'), path: document.querySelector('.anim canvas.world-canvas') }));
  // the person hides the first plot's first series on the first page
  await page.locator('.plot').first().scrollIntoViewIfNeeded();
  await page.locator('.plot').first().locator('.u-legend .u-series').nth(1).click();
  await until(() => page.locator('.plot').first().locator('.u-legend .u-series.u-off').count(), { message: 'the series hidden' });

  await open(page, second);
  assert.deepEqual(await page.evaluate((k) => [k.plot === document.querySelector('.plot canvas'), k.path === document.querySelector('.anim canvas.world-canvas')], kept), [true, true],
    'the second page drew on the charts and the canvas the first one left');
  const after = await plotState(page);
  assert.deepEqual(after.map((s) => s.group), before.map((s) => s.group), 'the same plots');
  const tLast = doc.rows.at(-1)[0];
  assert.deepEqual(after.filter((s) => s.tLast !== tLast || s.points !== doc.rows.length), [], `every plot draws the second run's ${doc.rows.length} rows to t = ${tLast}`);
  assert.equal(await page.locator('.plot .u-legend .u-series.u-off').count(), 0, 'no series is hidden on the new page');
  const types = [...new Set((Array.isArray(events) ? events : events.events).map((e) => e.type))].sort();
  const legend = await page.$$eval('[data-testid=event-legend] li', (lis) => lis.map((li) => li.dataset.eventType).sort());
  assert.deepEqual(legend, types, 'the event legend is the second run\'s');
  assert.ok((await pathInk(page)) > 1000, 'the path view is drawn');
  assert.deepEqual(errors, [], 'no console errors or uncaught exceptions');
  await page.close();
});

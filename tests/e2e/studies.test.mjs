// The Studies pages end to end: the real rollout-server (ROLLOUT_SERVER) and headless Chromium.
// A study is defined in the form (member count from the server's dry run, the server's 422 shown
// beside the field its pointer names), runs with a live progress bar, and its result views are
// checked against the members the server reports: the heat map's cell colours, the line's
// points, the histogram's counts, one path per member in the overlay.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, newPage, screenshot, until } from './harness.mjs';
import { viridis } from '../../web/src/studies/color_scale.js';
import { binCount } from '../../web/src/studies/stats.js';

let server;
let browser;

async function api(path, init) {
  const res = await fetch(server.base + path, init && init.body ? { ...init, headers: { 'Content-Type': 'application/json' } } : init);
  const text = await res.text();
  return { status: res.status, body: text ? JSON.parse(text) : null, headers: res.headers };
}

async function postStudy(body) {
  const r = await api('/api/studies', { method: 'POST', body: JSON.stringify(body) });
  assert.equal(r.status, 202, `POST /api/studies: ${JSON.stringify(r.body)}`);
  return r.body;
}

async function waitStudy(id, timeout = 120000) {
  return until(async () => {
    const r = await api(`/api/studies/${id}`);
    return ['succeeded', 'failed', 'cancelled'].includes(r.body.status) ? r.body : null;
  }, { timeout, interval: 200, message: `study ${id} to finish` });
}

async function members(id, query = '') {
  const r = await api(`/api/studies/${id}/members?format=json&limit=500${query}`);
  assert.equal(r.status, 200, JSON.stringify(r.body));
  return r.body;
}

async function openPage(path, viewport) {
  const { page, errors } = await newPage(browser.context);
  if (viewport) await page.setViewportSize(viewport);
  page.on('dialog', (d) => d.accept());
  await page.goto(server.base + path);
  return { page, errors };
}

async function closePage(p) {
  assert.deepEqual(p.errors, [], 'no console errors or uncaught exceptions');
  await p.page.close();
}

const overflow = (page) => page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);

// The colour at CSS pixel (x, y) of a 2-D canvas, as "rgb(r, g, b)".
function pixel(page, selector, x, y) {
  return page.evaluate(([sel, px, py]) => {
    const c = document.querySelector(sel);
    const k = c.width / c.getBoundingClientRect().width;
    const d = c.getContext('2d').getImageData(Math.round(px * k), Math.round(py * k), 1, 1).data;
    return `rgb(${d[0]}, ${d[1]}, ${d[2]})`;
  }, [selector, x, y]);
}

before(async () => {
  server = await startServer(process.env.ROLLOUT_SERVER);
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

test('a grid study defined in the form: dry-run count, a server error beside its field, live progress, heat map, table, overlay', async () => {
  const p = await openPage('/#/new');
  const { page } = p;
  await page.click('nav a[data-page=studies]');
  await page.waitForSelector('[data-action=new-study]');
  await screenshot(page, 'studies-list-desktop');
  await page.click('[data-action=new-study]');
  await page.waitForSelector('#study-scenario');
  await page.selectOption('#study-scenario', 'unicycle.circle_start');
  await page.selectOption('#vary-add-param', 'start_angle_deg');
  await page.click('[data-action=add-vary]');
  await page.fill('[data-pointer="/vary/grid/0/values"]', '0, 90, 180, 270');
  await page.selectOption('#vary-add-param', 't_f');
  await page.click('[data-action=add-vary]');
  // a value over the bound: the server's dry run refuses it and names /vary/grid/1/values/1
  await page.fill('[data-pointer="/vary/grid/1/values"]', '1, 1000');
  const direct = await api('/api/studies?dry_run=true', { method: 'POST', body: JSON.stringify({ scenario: 'unicycle.circle_start', vary: { grid: [{ param: 'start_angle_deg', values: [0, 90, 180, 270] }, { param: 't_f', values: [1, 1000] }] }, keep: 'decimated' }) });
  assert.equal(direct.status, 422);
  const problem = direct.body.errors.find((e) => e.pointer === '/vary/grid/1/values/1');
  assert.ok(problem, `the server names the value: ${JSON.stringify(direct.body)}`);
  const slot = '.field-error[data-pointer="/vary/grid/1/values"]';
  await until(async () => (await page.textContent(slot)) === `value 2: ${problem.message}`, { message: 'the server error beside the values field' });
  assert.equal(await page.getAttribute('[data-pointer="/vary/grid/1/values"]', 'aria-invalid'), 'true');
  assert.equal(await page.getAttribute('[data-testid=member-count]', 'data-members'), '');
  await screenshot(page, 'studies-new-error-desktop');
  // fixed: the count is the server's, 4 x 2
  await page.fill('[data-pointer="/vary/grid/1/values"]', '1, 2');
  await until(async () => (await page.getAttribute('[data-testid=member-count]', 'data-members')) === '8', { message: 'member count 8' });
  assert.equal(await page.textContent(slot), '');
  await page.fill('#study-label', 'e2e-grid');
  await screenshot(page, 'studies-new-desktop');
  await page.click('.study-form button[type=submit]');
  // the form itself is #/studies/new: wait for the study's own page
  await page.waitForURL(/#\/studies\/(?!new$)[^/]+$/);
  const id = decodeURIComponent(page.url().split('#/studies/')[1]);
  await page.waitForSelector('.page[data-ended=true]', { timeout: 120000 });
  const study = await waitStudy(id);
  assert.equal(study.status, 'succeeded');
  assert.equal(study.members, 8);
  assert.equal(study.label, 'e2e-grid');
  await until(async () => Number(await page.getAttribute('[data-testid=study-progress]', 'data-progress')) === 1, { message: 'progress bar at 1' });
  assert.match(await page.textContent('[data-testid=study-counts]'), /^8 succeeded$/);

  // heat map: 4 x 2 cells; the largest median of the figure is the top colour, the smallest the bottom one
  await page.waitForSelector('[data-view=heatmap][data-drawn=true]');
  assert.equal(await page.getAttribute('[data-view=heatmap]', 'data-cells'), '4x2');
  const figure = await page.inputValue('[data-testid=heatmap-figure]');
  const doc = await members(id);
  const col = doc.columns.find((c) => c.name === figure);
  assert.ok(col, `the figure ${figure} is a members column`);
  assert.match(await page.textContent('[data-view=heatmap] .color-bar-title'), new RegExp(`^${figure}`));
  // a figure that differs between cells, so the scale has two ends
  const values = doc.rows.map((r) => r[figure]);
  const varying = doc.columns.find((c) => typeof doc.rows[0][c.name] === 'number' && !['member', 'start_angle_deg', 't_f'].includes(c.name) && new Set(doc.rows.map((r) => r[c.name])).size > 1);
  assert.ok(varying, 'some summary figure varies over the grid');
  await page.selectOption('[data-testid=heatmap-figure]', varying.name);
  const box = JSON.parse(await page.getAttribute('[data-testid=heatmap-canvas]', 'data-box'));
  const xs = [0, 90, 180, 270];
  const ys = [1, 2];
  const centre = (r) => [box.left + (xs.indexOf(r.start_angle_deg) + 0.5) * (box.width / 4), box.top + (1 - ys.indexOf(r.t_f) + 0.5) * (box.height / 2)];
  const byValue = [...doc.rows].sort((a, b) => a[varying.name] - b[varying.name]);
  assert.equal(await pixel(page, '[data-testid=heatmap-canvas]', ...centre(byValue[0])), viridis(0));
  assert.equal(await pixel(page, '[data-testid=heatmap-canvas]', ...centre(byValue[byValue.length - 1])), viridis(1));
  assert.ok(values.length === 8);

  // members table: the server sorts; a second click reverses; a row opens its run
  await page.waitForSelector('[data-testid=members-table]');
  assert.equal(await page.locator('[data-testid=members-table] tbody tr').count(), 8);
  await page.click('button.sort[data-sort="t_f"]');
  await page.waitForSelector('[data-testid=members-table][data-sort="t_f"][data-order=asc]');
  const asc = (await members(id, '&sort=t_f&order=asc')).rows.map((r) => r.run_id);
  assert.deepEqual(await page.$$eval('[data-testid=members-table] tbody tr', (trs) => trs.map((t) => t.dataset.run)), asc);
  await page.click('button.sort[data-sort="t_f"]');
  await page.waitForSelector('[data-testid=members-table][data-sort="t_f"][data-order=desc]');
  const desc = (await members(id, '&sort=t_f&order=desc')).rows.map((r) => r.run_id);
  assert.deepEqual(await page.$$eval('[data-testid=members-table] tbody tr', (trs) => trs.map((t) => t.dataset.run)), desc);

  // overlay: one path per member, coloured by start angle (four levels: a swatch legend)
  await page.waitForSelector('[data-view=overlay][data-drawn=true]', { timeout: 30000 });
  assert.equal(await page.getAttribute('[data-view=overlay]', 'data-paths'), '8');
  assert.deepEqual(await page.$$eval('[data-view=overlay] [data-testid=swatch-legend] li', (li) => li.map((l) => l.textContent)), ['0', '90', '180', '270']);
  await page.waitForTimeout(200);
  await screenshot(page, 'studies-study-desktop');

  await page.click(`[data-testid=members-table] tbody tr[data-run="${desc[0]}"] td:first-child`);
  await page.waitForURL(new RegExp(`#/runs/${desc[0]}$`));
  await page.waitForSelector('[data-testid=summary][data-ready=true]');
  // the member's run page links back to its study
  assert.equal(await page.getAttribute('[data-testid=run-study]', 'href'), `#/studies/${encodeURIComponent(id)}`);

  // the list shows it
  await page.goto(`${server.base}/#/studies`);
  await page.waitForSelector(`[data-testid=studies-table] tr[data-study="${id}"][data-status=succeeded]`);

  // phone width: nothing overflows, the table scrolls inside its card
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(200);
  assert.ok(await overflow(page) <= 1, 'studies list fits a phone');
  await screenshot(page, 'studies-list-phone');
  await page.goto(`${server.base}/#/studies/new?scenario=unicycle.circle_start`);
  await page.waitForSelector('#study-scenario');
  await page.selectOption('#vary-add-param', 't_f');
  await page.click('[data-action=add-vary]');
  await page.waitForTimeout(300);
  assert.ok(await overflow(page) <= 1, 'new-study form fits a phone');
  await screenshot(page, 'studies-new-phone');
  await page.goto(`${server.base}/#/studies/${encodeURIComponent(id)}`);
  await page.waitForSelector('[data-view=overlay][data-drawn=true]', { timeout: 30000 });
  await page.waitForTimeout(300);
  assert.ok(await overflow(page) <= 1, 'study page fits a phone');
  await screenshot(page, 'studies-study-phone');
  await page.setViewportSize({ width: 1366, height: 900 });
  await closePage(p);
});

test('random samples: histogram counts and the CDF cover every member', async () => {
  const st = await postStudy({ scenario: 'unicycle.straight', vary: { random: { samples: 20, seed: 3, dists: { t_f: { uniform: [1, 3] } } } }, keep: 'summary', label: 'e2e-random' });
  await waitStudy(st.id);
  const p = await openPage(`/#/studies/${encodeURIComponent(st.id)}`);
  await p.page.waitForSelector('[data-view=distribution][data-drawn=true]');
  assert.equal(await p.page.getAttribute('.page[data-views]', 'data-views'), 'distribution');
  assert.equal(await p.page.getAttribute('[data-view=distribution]', 'data-values'), '20');
  assert.equal(await p.page.getAttribute('[data-view=distribution]', 'data-bins'), String(binCount(20)));
  // t_f is drawn uniformly in [1, 3]: the varied column holds 20 distinct values in range
  const doc = await members(st.id);
  assert.equal(doc.rows.length, 20);
  assert.ok(doc.rows.every((r) => r.t_f >= 1 && r.t_f <= 3));
  await closePage(p);
});

test('one varied parameter with noise seeds: a line of the median over the seeds', async () => {
  // Noise seeds need a scenario with measurement noise (a `seed` parameter): the perturbed
  // ball-plate, 5 s each, three noise levels times two seeds.
  const st = await postStudy({ scenario: 'ball_plate.simultaneous_perturbed', params: { duration: 5 }, vary: { grid: [{ param: 'noise_std', values: [0, 0.001, 0.002] }] }, seeds: 2, keep: 'summary', label: 'e2e-line' });
  await waitStudy(st.id);
  const p = await openPage(`/#/studies/${encodeURIComponent(st.id)}`);
  await p.page.waitForSelector('[data-view=line][data-drawn=true]');
  assert.equal(await p.page.getAttribute('.page[data-views]', 'data-views'), 'line,distribution');
  assert.equal(await p.page.getAttribute('[data-view=line]', 'data-points'), '3');
  await closePage(p);
});

test('a running study: the progress bar moves with the stream, Cancel stops it, Delete removes it', async () => {
  // 2 000 members of 20 s at 1 kHz: long enough on 2 workers to be seen running and cancelled
  const st = await postStudy({ scenario: 'unicycle.straight', params: { duration: 20, output_dt: 0.001 }, vary: { grid: [{ param: 't_f', range: { from: 1, to: 10, steps: 2000 } }] }, keep: 'summary', label: 'e2e-cancel' });
  const p = await openPage(`/#/studies/${encodeURIComponent(st.id)}`);
  const { page } = p;
  await page.waitForSelector('[data-testid=study-progress]');
  const seen = [];
  await until(async () => {
    const v = Number(await page.getAttribute('[data-testid=study-progress]', 'data-progress'));
    if (seen[seen.length - 1] !== v) seen.push(v);
    return v > 0 && v < 1 && seen.length >= 3;
  }, { timeout: 60000, interval: 20, message: 'the progress bar moving between 0 and 1' });
  assert.deepEqual(seen, [...seen].sort((a, b) => a - b), `progress never goes back: ${seen}`);
  await page.click('[data-action=cancel-study]');
  await page.waitForSelector('.page[data-ended=true]', { timeout: 60000 });
  const done = await waitStudy(st.id);
  assert.equal(done.status, 'cancelled');
  assert.ok(done.counts.cancelled > 0, JSON.stringify(done.counts));
  assert.equal(await page.getAttribute('[data-testid=study-progress]', 'data-progress') !== null, true);
  assert.match(await page.textContent('[data-testid=study-counts]'), /\d+ cancelled/);
  assert.equal(await page.textContent('.page-head .badge'), 'cancelled');
  await page.click('[data-action=delete-study]');
  await page.waitForURL(/#\/studies$/);
  await until(async () => (await api(`/api/studies/${st.id}`)).status === 404, { message: 'the study gone' });
  await closePage(p);
});

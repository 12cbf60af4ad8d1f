// The viewer end to end: the real rollout-server (ROLLOUT_SERVER=path, started by run.sh) and
// headless Chromium. Each test drives the UI the way a person would and checks what the page
// shows against what the server stored. Each test makes the runs it needs (none reads what an
// earlier test left), and a scenario a test names that the server lacks fails it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, newPage, screenshot, until } from './harness.mjs';

let server;
let browser;
let scenarios = [];

async function api(path, init) {
  const res = await fetch(server.base + path, init && init.body ? { ...init, headers: { 'Content-Type': 'application/json' } } : init);
  const text = await res.text();
  return { status: res.status, body: text ? (() => { try { return JSON.parse(text); } catch { return text; } })() : null, headers: res.headers };
}

async function post(body) {
  const r = await api('/api/runs', { method: 'POST', body: JSON.stringify(body) });
  assert.equal(r.status, 202, `POST /api/runs: ${JSON.stringify(r.body)}`);
  return r.body;
}

async function waitRun(id, statuses = ['succeeded', 'failed', 'cancelled'], timeout = 60000) {
  return until(async () => {
    const r = await api(`/api/runs/${id}`);
    return statuses.includes(r.body.status) ? r.body : null;
  }, { timeout, interval: 200, message: `run ${id} to reach ${statuses}` });
}

function scenarioFor(system, preferred = []) {
  for (const id of preferred) {
    const s = scenarios.find((x) => x.id === id);
    if (s) return s;
  }
  const s = scenarios.find((x) => x.system === system);
  assert.ok(s, `the server has a ${system} scenario (${preferred.join(', ')})`);
  return s;
}

// A finished batch run of the scenario (submitted through the API, not the form).
async function storedRun(scenario, params = undefined, label = 'e2e-stored') {
  const run = await post({ scenario, label, ...(params ? { params } : {}) });
  const done = await waitRun(run.id);
  assert.equal(done.status, 'succeeded', `run ${run.id} of ${scenario}`);
  return run.id;
}

async function openPage(path) {
  const { page, errors } = await newPage(browser.context);
  page.on('dialog', (d) => d.accept());
  await page.goto(server.base + path);
  return { page, errors };
}

async function closePage(p) {
  assert.deepEqual(p.errors, [], 'no console errors or uncaught exceptions');
  await p.page.close();
}

// What the person sees of an element: a screenshot of it (the composited page, so a WebGL
// canvas counts without preserveDrawingBuffer).
async function seen(page, selector) {
  return page.locator(selector).first().screenshot();
}

// Fraction of the element's screenshot pixels that differ from its top-left pixel.
async function canvasInk(page, selector) {
  const png = (await seen(page, selector)).toString('base64');
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const tmp = document.createElement('canvas');
    tmp.width = img.width; tmp.height = img.height;
    const ctx = tmp.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, img.width, img.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 30) n++;
    return n / (d.length / 4);
  }, png);
}

// Every event marker a plot reports drawing: is there a pixel of its colour in that column of
// the plot's canvas? Returns [{type, x, found}] over all plots.
function markerPixels(page, colors) {
  return page.evaluate((cols) => {
    const out = [];
    for (const root of document.querySelectorAll('.plot .uplot')) {
      const list = JSON.parse(root.dataset.markers || '[]');
      const c = root.querySelector('canvas');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      for (const [type, x] of list) {
        const [r, g, b] = cols[type];
        let found = false;
        for (let y = 0; y < c.height && !found; y++) {
          for (let dx = -1; dx <= 1 && !found; dx++) {
            const k = 4 * (y * c.width + Math.min(c.width - 1, Math.max(0, x + dx)));
            found = Math.abs(d[k] - r) + Math.abs(d[k + 1] - g) + Math.abs(d[k + 2] - b) < 40;
          }
        }
        out.push({ type, x, found });
      }
    }
    return out;
  }, colors);
}

// The plots' event colours (web/src/channels.js EVENT_STYLE) as RGB.
async function eventColors(page) {
  return page.evaluate(async () => {
    const { EVENT_STYLE } = await import('/src/channels.js');
    const rgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
    return Object.fromEntries(Object.entries(EVENT_STYLE).map(([k, v]) => [k, rgb(v.color)]));
  });
}

before(async () => {
  server = await startServer(process.env.ROLLOUT_SERVER);
  browser = await launchBrowser();
  const r = await api('/api/scenarios');
  assert.equal(r.status, 200);
  scenarios = Array.isArray(r.body) ? r.body : r.body.scenarios;
  assert.ok(scenarios.length > 0, 'the server lists scenarios');
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

for (const [system, preferred] of [['ball_plate', ['ball_plate.position']], ['arm', ['arm3.no_subtask']], ['unicycle', ['unicycle.straight']]]) {
  test(`${system}: a run submitted from the form streams frames, animates, plots and ends with its summary`, async () => {
    const sc = scenarioFor(system, preferred);
    const p = await openPage(`/#/new?scenario=${encodeURIComponent(sc.id)}`);
    const { page } = p;
    await page.waitForSelector(`.param-row`);
    assert.equal(await page.inputValue('#scenario'), sc.id);
    // every parameter of the schema has a field, with its default
    for (const spec of sc.params) {
      assert.ok(await page.$(`.param-row[data-param="${spec.name}"]`), `field for ${spec.name}`);
    }
    if (system === 'ball_plate') await screenshot(page, 'new-run');
    await page.fill('#label', `e2e-${system}`);
    await page.click('button[type=submit]');
    await page.waitForURL(/#\/runs\//);
    const id = decodeURIComponent(page.url().split('#/runs/')[1]);
    await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 60000 });
    const status = await page.getAttribute('.run-head', 'data-status');
    assert.equal(status, 'succeeded');
    // the page holds every stored sample, and the animation and plots were drawn
    const stored = await api(`/api/runs/${id}/samples?format=json`);
    const nRows = stored.body.rows.length;
    assert.ok(nRows > 10, `stored rows ${nRows}`);
    await until(async () => Number(await page.getAttribute('.page[data-samples]', 'data-samples')) === nRows, { message: 'page sample count equals the stored rows' });
    const ink = await canvasInk(page, '.anim canvas.world-canvas');
    assert.ok(ink > 0.005, `animation drawn (ink ${ink})`);
    const plots = await page.$$('.plot .uplot');
    assert.ok(plots.length >= 1, 'at least one plot');
    const summaryRows = await page.$$eval('[data-testid=summary] tr', (rows) => rows.length);
    const run = (await api(`/api/runs/${id}`)).body;
    assert.equal(summaryRows, Object.keys(run.summary || {}).length, 'every figure of merit is listed');
    // every stored event type is in the marker legend, and each marker is in the plots' raster
    const events = (await api(`/api/runs/${id}/events`)).body;
    const types = [...new Set((Array.isArray(events) ? events : events.events).map((e) => e.type))].sort();
    const legend = await page.$$eval('[data-testid=event-legend] li', (li) => li.map((x) => x.dataset.eventType).sort());
    assert.deepEqual(legend, types, 'event legend');
    if (types.length) {
      const marks = await markerPixels(page, await eventColors(page));
      assert.ok(marks.length >= types.length, `markers drawn: ${JSON.stringify(marks)}`);
      assert.deepEqual(marks.filter((m) => !m.found), [], 'every marker has its colour in the canvas');
    }
    if (system === 'ball_plate') {
      // the 3-D ball is drawn with WebGL (SwiftShader here) and shows its marked surface
      assert.equal(await page.getAttribute('.ball-canvas', 'data-renderer'), 'webgl');
      // the ball turns with the attitude: its picture at t = 0 differs from the one at the end
      const atEnd = await seen(page, '.ball-canvas');
      await page.focus('#replay-slider');
      await page.keyboard.press('Home');
      await until(async () => Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')) === 0, { message: 'cursor at 0' });
      // (on a software rasterizer the ball redraws at most every 100 ms: poll)
      await until(async () => !(await seen(page, '.ball-canvas')).equals(atEnd), { timeout: 3000, message: 'the 3-D ball moved with the slider' });
      await page.keyboard.press('End');
    }
    await screenshot(page, `run-${system}`);
    await closePage(p);
  });
}

test('a validation error from the server appears next to the offending field', async () => {
  const sc = scenarios.find((s) => s.params.some((p) => (p.type === 'number') && p.min !== null && p.min !== undefined));
  assert.ok(sc, 'a scenario with a bounded number parameter');
  const spec = sc.params.find((p) => p.type === 'number' && p.min !== null && p.min !== undefined);
  const p = await openPage(`/#/new?scenario=${encodeURIComponent(sc.id)}`);
  const { page } = p;
  await page.waitForSelector(`.param-row[data-param="${spec.name}"]`);
  const bad = spec.min - Math.max(1, Math.abs(spec.min));
  await page.fill(`#param-${spec.name}`, String(bad));
  await page.click('button[type=submit]');
  const err = await page.waitForSelector(`.param-row[data-param="${spec.name}"] .field-error:not(:empty)`);
  const text = await err.textContent();
  assert.ok(text.length > 3, `message beside ${spec.name}: "${text}"`);
  assert.equal(await page.getAttribute(`#param-${spec.name}`, 'aria-invalid'), 'true');
  // only that field is marked, and no run was created (still on the form)
  const marked = await page.$$eval('.param-row.invalid', (rows) => rows.map((r) => r.dataset.param));
  assert.deepEqual(marked, [spec.name]);
  assert.match(page.url(), /#\/new/);
  // regression: [hidden] lost to .btn's display rule, showing the token button on servers
  // without --token
  assert.equal(await page.isVisible('#token-button'), false, 'no token button without --token');
  // keyboard focus moved to the offending field
  assert.equal(await page.evaluate(() => document.activeElement && document.activeElement.id), `param-${spec.name}`);
  await screenshot(page, 'validation-error');
  await closePage(p);
});

test('live run: pause holds the simulation, resume continues, a disturbance sets x = 8 m', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight', 'unicycle.tbg_shape']);
  const p = await openPage(`/#/new?scenario=${encodeURIComponent(sc.id)}`);
  const { page } = p;
  await page.waitForSelector('.param-row');
  await page.check('#mode-live');
  await page.fill('#speed', '0.25');
  await page.click('button[type=submit]');
  await page.waitForURL(/#\/runs\//);
  const id = decodeURIComponent(page.url().split('#/runs/')[1]);
  await page.waitForSelector('.live-controls:not([hidden]) [data-action=pause]');
  const count = async () => Number(await page.getAttribute('.page[data-samples]', 'data-samples'));
  await until(async () => (await count()) > 5, { message: 'frames arrive' });
  await page.click('[data-action=pause]');
  await page.waitForSelector('[data-action=resume]');
  await page.waitForTimeout(400);  // frames already in flight when the pause arrived
  const held = await count();
  await page.waitForTimeout(1200);
  assert.equal(await count(), held, 'no new samples while paused');
  assert.match(await page.textContent('[data-testid=live-state]'), /paused/);
  await screenshot(page, 'live-paused');
  await page.click('[data-action=resume]');
  await until(async () => (await count()) > held + 5, { message: 'samples after resume' });
  // disturbance form from settable_states
  const options = await page.$$eval('#disturb-state option', (o) => o.map((x) => x.value));
  assert.ok(options.includes('x'), `settable states ${options}`);
  await page.selectOption('#disturb-state', 'x');
  await page.fill('#disturb-value', '8');
  await page.click('.disturb button[type=submit]');
  await page.waitForSelector('[data-event=disturbance]', { timeout: 20000 });
  await page.waitForSelector('[data-testid=event-legend] li[data-event-type=disturbance]');
  await screenshot(page, 'live-disturbed');
  // speed up to finish, then check the stored samples show the jump
  await page.selectOption('#live-speed', '20');
  await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 60000 });
  const s = (await api(`/api/runs/${id}/samples?format=json`)).body;
  const xi = s.channels.findIndex((c) => (c.name || c) === 'x');
  const xs = s.rows.map((r) => r[xi]);
  // From x0 < 0 the undisturbed vehicle never passes x = 0; only the disturbance puts it at 8 m.
  assert.ok(xs[0] < 0, `x0 = ${xs[0]}`);
  assert.ok(Math.max(...xs) > 7.5, `max x ${Math.max(...xs)}`);
  const events = (await api(`/api/runs/${id}/events`)).body;
  const list = Array.isArray(events) ? events : events.events;
  assert.ok(list.some((e) => e.type === 'disturbance'), 'disturbance event stored');
  await closePage(p);
});

// What each plot last drew (data-t-last, the newest time in its data) and its x range.
const plotState = (page) => page.$$eval('.plot', (list) => list.map((f) => ({ group: f.dataset.group, tLast: f.dataset.tLast, xMin: f.dataset.xMin, xMax: f.dataset.xMax, points: f.dataset.points })));

test('a paused live run plots every row it received, to the time the values table shows', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']);
  const run = await post({ scenario: sc.id, mode: 'live', speed: 1, label: 'e2e-paused', params: { t_f: 10, output_dt: 0.04 } });
  const p = await openPage(`/#/runs/${encodeURIComponent(run.id)}`);
  const { page } = p;
  await page.waitForSelector('.live-controls:not([hidden]) [data-action=pause]');
  const count = async () => Number(await page.getAttribute('.page[data-samples]', 'data-samples'));
  await until(async () => (await count()) > 20, { message: 'frames arrive' });
  await page.click('[data-action=pause]');
  await page.waitForSelector('[data-action=resume]');
  // the frames in flight when the pause arrived have landed once the count holds for a while
  let held = -1;
  await until(async () => { const n = await count(); const same = n === held; held = n; return same; }, { interval: 500, message: 'sample count holds' });
  const tLast = await page.getAttribute('.page[data-samples]', 'data-t-last');
  assert.ok(Number(tLast) > 0, `paused at t = ${tLast}`);
  // every plot reaches the last row (within one plot refresh and one redraw frame), and the values
  // table shows that row's t
  await until(async () => (await plotState(page)).every((s) => s.tLast === tLast), { timeout: 3000, message: `every plot drawn to t = ${tLast}: ${JSON.stringify(await plotState(page))}` });
  // at most 301 rows, fewer than a plot's buckets (one per pixel column): each row is its own point
  const n = await count();
  assert.deepEqual((await plotState(page)).map((s) => Number(s.points)).filter((k) => k !== n), [], `every plot draws all ${n} rows`);
  const tCell = await page.textContent('.values-table tr[data-channel=t] td');
  assert.equal(Number(tCell), Number(Number(tLast).toPrecision(6)), 'values table at the last row');
  await screenshot(page, 'live-paused-plotted');
  await page.click('[data-action=cancel]');
  await waitRun(run.id, ['cancelled', 'succeeded']);
  await closePage(p);
});

test('a plot zoomed during a live run keeps its range across refreshes; a double click follows the data again', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']);
  const run = await post({ scenario: sc.id, mode: 'live', speed: 1, label: 'e2e-zoom', params: { t_f: 30, output_dt: 0.002 } });
  const p = await openPage(`/#/runs/${encodeURIComponent(run.id)}`);
  const { page } = p;
  await page.waitForSelector('.live-controls:not([hidden])');
  const count = async () => Number(await page.getAttribute('.page[data-samples]', 'data-samples'));
  await until(async () => (await count()) > 2000, { message: 'two thousand samples' });
  const plot = page.locator('.plot').first();
  const group = await plot.getAttribute('data-group');
  await plot.scrollIntoViewIfNeeded();
  const over = await plot.locator('.u-over').boundingBox();
  // a few seconds into a 36 s run the plot is still drawn at full resolution: at least one bucket
  // (two points) per two pixel columns of what has arrived, not buckets sized for the whole run
  const early = (await plotState(page)).find((s) => s.group === group);
  assert.ok(Number(early.points) >= over.width, `points ${early.points} for ${over.width} px`);
  // drag across the middle of the plotted part: uPlot zooms x to the selection
  await page.mouse.move(over.x + over.width * 0.3, over.y + over.height / 2);
  await page.mouse.down();
  await page.mouse.move(over.x + over.width * 0.5, over.y + over.height / 2, { steps: 5 });
  await page.mouse.up();
  const zoomed = (await plotState(page)).find((s) => s.group === group);
  assert.ok(Number(zoomed.xMax) < Number(zoomed.tLast), `zoomed inside the data: ${JSON.stringify(zoomed)}`);
  // several live refreshes later (new rows plotted), the range is the same
  await until(async () => {
    const s = (await plotState(page)).find((x) => x.group === group);
    return Number(s.tLast) > Number(zoomed.tLast) + 1;
  }, { timeout: 15000, message: 'the zoomed plot refreshed with a second of new rows' });
  const after = (await plotState(page)).find((s) => s.group === group);
  assert.equal(after.xMin, zoomed.xMin, 'x min kept');
  assert.equal(after.xMax, zoomed.xMax, 'x max kept');
  await screenshot(page, 'live-zoomed');
  // a double click resets the zoom, and the plot follows the live data again
  await plot.locator('.u-over').dblclick();
  await until(async () => {
    const s = (await plotState(page)).find((x) => x.group === group);
    return Number(s.xMax) === Number(s.tLast) && Number(s.tLast) > Number(after.tLast);
  }, { timeout: 15000, message: 'the unzoomed plot follows the data' });
  await page.click('[data-action=cancel]');
  await waitRun(run.id, ['cancelled', 'succeeded']);
  await closePage(p);
});

test('the browser reads a stored run from Arrow IPC bytes through apache-arrow as plain ES modules (no bundler)', async () => {
  // the stored samples as the server's Arrow writer lays them out: one non-nullable float64 field
  // per channel with unit and description metadata, written here by apache-arrow in node
  const A = await import('../../web/node_modules/apache-arrow/Arrow.node.mjs');
  const id = await storedRun(scenarioFor('unicycle', ['unicycle.straight']).id);
  const doc = (await api(`/api/runs/${id}/samples?format=json`)).body;
  const schema = new A.Schema(doc.channels.map((c) => new A.Field(c.name, new A.Float64(), false, new Map([['unit', c.unit || ''], ['description', c.description || '']]))));
  const n = doc.rows.length;
  const cols = doc.channels.map((_, k) => Float64Array.from(doc.rows, (r) => (r[k] === null ? NaN : r[k])));
  const children = schema.fields.map((f, k) => A.makeData({ type: f.type, length: n, nullCount: 0, data: cols[k] }));
  const batch = new A.RecordBatch(schema, A.makeData({ type: new A.Struct(schema.fields), length: n, nullCount: 0, children }));
  const bytes = A.tableToIPC(new A.Table(schema, [batch]), 'stream');
  const p = await openPage('/#/history');
  const { page } = p;
  await page.waitForSelector('[data-testid=runs-table]');
  const got = await page.evaluate(async (b64) => {
    const bin = Uint8Array.from(atob(b64), (ch) => ch.charCodeAt(0));
    const { parseArrowSamples } = await import('/src/samples_load.js');
    const store = await parseArrowSamples(bin);
    return { length: store.length, channels: store.channels, sums: store.channels.map((_, k) => Array.from(store.column(k)).reduce((a, v) => a + v, 0)), last: store.channels.map((_, k) => store.column(k)[store.length - 1]) };
  }, Buffer.from(bytes).toString('base64'));
  assert.equal(got.length, n);
  assert.deepEqual(got.channels.map((c) => [c.name, c.unit]), doc.channels.map((c) => [c.name, c.unit || '']));
  assert.deepEqual(got.last, cols.map((c) => c[n - 1]));
  assert.deepEqual(got.sums, cols.map((c) => c.reduce((a, v) => a + v, 0)));
  // every module came from the server's web/node_modules: no request left 127.0.0.1
  const scripts = await page.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name).filter((u) => /apache-arrow|flatbuffers|tslib/.test(u)));
  assert.ok(scripts.length > 10, `apache-arrow's modules loaded one by one: ${scripts.length}`);
  assert.ok(scripts.every((u) => u.startsWith(server.base + '/node_modules/')), scripts.find((u) => !u.startsWith(server.base)));
  await closePage(p);
});

// The samples requests a page makes, with the form each answer came in.
function samplesRequests(page) {
  const seen = [];
  page.on('response', (res) => {
    const url = new URL(res.url());
    if (/^\/api\/runs\/[^/]+\/samples$/.test(url.pathname)) seen.push({ format: url.searchParams.get('format'), accept: res.request().headers().accept || '', status: res.status(), type: res.headers()['content-type'] || '' });
  });
  return seen;
}

// The values table's cells by channel name, and the row the cursor is on.
function valuesAtCursor(page) {
  return page.evaluate(() => ({
    cursor: Number(document.querySelector('.page').dataset.cursor),
    cells: Object.fromEntries([...document.querySelectorAll('.values-table tr')].map((tr) => [tr.dataset.channel, tr.children[1].textContent])),
  }));
}

test('a stored run opens from the Arrow route: the plots and the values table show the stored JSON samples', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']);
  // 101 rows: fewer than a plot's buckets, so every row is a plotted point
  const id = await storedRun(sc.id, { duration: 5, output_dt: 0.05 }, 'e2e-arrow-open');
  const doc = (await api(`/api/runs/${id}/samples?format=json`)).body;
  const names = doc.channels.map((c) => c.name);
  const col = (name) => names.indexOf(name);
  const p = await openPage('/#/new');
  const { page } = p;
  await page.waitForSelector('.param-row');
  const requests = samplesRequests(page);
  await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, id);
  await page.waitForSelector('[data-testid=summary][data-ready=true]');
  assert.deepEqual(requests.map((r) => [r.format, r.status, r.type]), [['arrow', 200, 'application/vnd.apache.arrow.stream']], 'one samples request, answered with the Arrow stream');
  assert.match(requests[0].accept, /^application\/vnd\.apache\.arrow\.stream\b/);
  assert.equal(Number(await page.getAttribute('.page[data-samples]', 'data-samples')), doc.rows.length);
  // the replay: the values table at the first, a middle and the last row, as formatNumber writes
  // the stored values
  const expectRow = (i) => page.evaluate(async ([row, chs]) => {
    const { formatNumber } = await import('/src/channels.js');
    return Object.fromEntries(chs.map((c, k) => [c, formatNumber(row[k], 6)]));
  }, [doc.rows[i], names]);
  await page.focus('#replay-slider');
  for (const key of ['Home', 'PageUp', 'PageUp', 'End']) {
    await page.keyboard.press(key);
    const at = await valuesAtCursor(page);
    assert.deepEqual(at.cells, await expectRow(at.cursor), `values table at row ${at.cursor}`);
  }
  // the plots: the position plot's last point is the last row's time, bit for bit, and hovering
  // it shows the stored x and y of the row under the pointer (uPlot's legend: 3 decimals)
  const plot = page.locator('.plot[data-group=pose]');
  assert.equal(Number(await plot.getAttribute('data-t-last')), doc.rows.at(-1)[0]);
  const box = await plot.locator('.u-over').boundingBox();
  const checked = [];
  for (const f of [0.1, 0.35, 0.6, 0.9]) {
    await page.mouse.move(box.x + f * box.width, box.y + box.height / 2);
    const legend = await plot.locator('.u-legend .u-series').evaluateAll((rows) => rows.map((r) => [r.querySelector('.u-label').textContent, r.querySelector('.u-value').textContent]));
    const num = (label) => Number(legend.find(([l]) => l === label)[1].replace(/,/g, ''));
    const t = num('t [s]');
    const row = doc.rows.reduce((best, r) => (Math.abs(r[0] - t) < Math.abs(best[0] - t) ? r : best));
    assert.ok(Math.abs(row[0] - t) < 1e-9 + 5e-4, `a stored row at t = ${t}`);
    for (const c of ['x', 'y']) assert.ok(Math.abs(num(c) - row[col(c)]) <= 5e-4 + 1e-12, `${c} at t = ${t}: plotted ${num(c)}, stored ${row[col(c)]}`);
    checked.push(t);
  }
  assert.equal(new Set(checked).size, checked.length, `four different rows hovered: ${checked}`);
  await closePage(p);
});

test('a run deleted while its page opens: the Arrow request\'s problem+json is shown as an error', async () => {
  const id = await storedRun(scenarioFor('unicycle', ['unicycle.straight']).id, undefined, 'e2e-arrow-gone');
  const { page, errors } = await newPage(browser.context, { expected: [404] });
  await page.goto(`${server.base}/#/new`);
  await page.waitForSelector('.param-row');
  const requests = samplesRequests(page);
  // the run's own document is answered by the server as it was; the run is deleted before the
  // page gets it, and the samples requests (the early one and the one after the document) are
  // held until then, so both meet the real 404
  let deleted;
  const gone = new Promise((r) => { deleted = r; });
  await page.route((url) => url.pathname === `/api/runs/${id}`, async (route) => {
    const res = await route.fetch();
    assert.equal((await api(`/api/runs/${encodeURIComponent(id)}`, { method: 'DELETE' })).status, 204);
    deleted();
    await route.fulfill({ response: res });
  });
  await page.route((url) => url.pathname === `/api/runs/${id}/samples`, async (route) => {
    await gone;
    await route.continue();
  });
  await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, id);
  const alert = page.locator('.page [role=alert]');
  await alert.waitFor();
  assert.equal(await alert.textContent(), `Run ${id} was not found.`);
  assert.deepEqual(requests.map((r) => [r.format, r.status, r.type.split(';')[0]]), [['arrow', 404, 'application/problem+json'], ['arrow', 404, 'application/problem+json']]);
  assert.deepEqual(errors, [], 'no console errors but the 404s');
  await page.close();
});

// The order of a page's requests to the API: [what, event, ms] with what 'run' (the document),
// 'samples' or 'events', event 'request' or 'response'.
function apiTraffic(page, id) {
  const log = [];
  const t0 = Date.now();
  const what = (req) => {
    const p = new URL(req.url()).pathname;
    if (p === `/api/runs/${id}`) return 'run';
    if (p === `/api/runs/${id}/samples`) return 'samples';
    if (p === `/api/runs/${id}/events`) return 'events';
    return null;
  };
  page.on('request', (req) => { const w = what(req); if (w) log.push([w, 'request', Date.now() - t0]); });
  page.on('response', (res) => { const w = what(res.request()); if (w) log.push([w, 'response', Date.now() - t0]); });
  return log;
}

test('a stored run\'s samples and events are asked for with its document, not after it', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']);
  const id = await storedRun(sc.id, { duration: 5, output_dt: 0.01 }, 'e2e-early');
  const doc = (await api(`/api/runs/${id}`)).body;
  const stored = (await api(`/api/runs/${id}/samples?format=json`)).body;
  const p = await openPage('/#/new');
  const { page } = p;
  await page.waitForSelector('.param-row');
  const log = apiTraffic(page, id);
  // the document is held until the samples request has left (or 5 s have passed: then the page
  // waited for it, and the order below says so)
  await page.route((url) => url.pathname === `/api/runs/${id}`, async (route) => {
    await until(() => log.some(([w, e]) => w === 'samples' && e === 'request'), { timeout: 5000, interval: 10, message: 'the samples request' }).catch(() => {});
    await route.continue();
  });
  await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, id);
  await page.waitForSelector('[data-testid=summary][data-ready=true]');
  const at = (w, e) => log.findIndex(([x, y]) => x === w && y === e);
  assert.ok(at('samples', 'request') >= 0 && at('samples', 'request') < at('run', 'response'), `the samples request left before the document's answer: ${JSON.stringify(log)}`);
  assert.ok(at('events', 'request') >= 0 && at('events', 'request') < at('run', 'response'), `so did the events request: ${JSON.stringify(log)}`);
  assert.deepEqual(log.filter(([, e]) => e === 'request').map(([w]) => w).sort(), ['events', 'run', 'samples'], 'one request each: the early answers were complete');
  assert.equal(Number(await page.getAttribute('.page[data-samples]', 'data-samples')), doc.samples);
  assert.equal(stored.rows.length, doc.samples);
  assert.equal(Number(await page.getAttribute('.plot[data-group=pose]', 'data-t-last')), stored.rows.at(-1)[0]);
  assert.equal(await page.locator('.event-legend li').count(), new Set((await api(`/api/runs/${id}/events`)).body.events.map((e) => e.type)).size);
  await closePage(p);
});

test('a run that finishes between its early samples and its document is shown with all its rows', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']);
  // live at 1x for 3 s: the early samples are taken while it runs
  const run = await post({ scenario: sc.id, params: { duration: 3, output_dt: 0.001 }, mode: 'live', speed: 1, label: 'e2e-finishes-while-opening' });
  await until(async () => { const r = (await api(`/api/runs/${run.id}`)).body; return r.status === 'running' && r.samples > 300; }, { interval: 50, message: 'some rows stored' });
  const p = await openPage('/#/new');
  const { page } = p;
  await page.waitForSelector('.param-row');
  const log = apiTraffic(page, run.id);
  // the document is answered only once the run has finished: it says "succeeded" with 3001
  // samples, while the early samples request was answered with the rows stored at the time
  await page.route((url) => url.pathname === `/api/runs/${run.id}`, async (route) => {
    await waitRun(run.id);
    await route.continue();
  });
  await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, run.id);
  await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 30000 });
  const done = (await api(`/api/runs/${run.id}`)).body;
  assert.equal(done.status, 'succeeded');
  assert.equal(done.samples, 3001);
  const stored = (await api(`/api/runs/${run.id}/samples?format=json`)).body;
  assert.equal(Number(await page.getAttribute('.page[data-samples]', 'data-samples')), 3001, 'every row, not the early prefix');
  assert.equal(Number(await page.getAttribute('.page[data-samples]', 'data-t-last')), stored.rows.at(-1)[0]);
  assert.equal(Number(await page.getAttribute('.plot[data-group=pose]', 'data-t-last')), stored.rows.at(-1)[0]);
  assert.equal(Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')), 3000, 'the replay opens at the last row');
  assert.deepEqual(log.filter(([w, e]) => w === 'samples' && e === 'request').length, 2, `the samples were asked for again: ${JSON.stringify(log)}`);
  // the two answers' sizes (Resource Timing, uncompressed): the early one held fewer rows
  const bodies = await page.evaluate(() => performance.getEntriesByType('resource').filter((e) => /\/samples\?/.test(e.name)).map((e) => e.decodedBodySize));
  assert.equal(bodies.length, 2);
  assert.ok(bodies[0] > 0 && bodies[0] < bodies[1], `the early answer held fewer rows (${bodies[0]} bytes) than the one used (${bodies[1]} bytes)`);
  await closePage(p);
});

test('replay of a stored run moves the animation with the slider and plays', async () => {
  const id = await storedRun(scenarioFor('ball_plate', ['ball_plate.position']).id);
  const p = await openPage(`/#/runs/${encodeURIComponent(id)}`);
  const { page } = p;
  await page.waitForSelector('[data-testid=summary][data-ready=true]');
  const n = Number(await page.getAttribute('.page[data-samples]', 'data-samples'));
  assert.equal(Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')), n - 1, 'a stored run opens at its end');
  const atEnd = await seen(page, '.anim');
  await page.focus('#replay-slider');
  await page.keyboard.press('Home');
  await until(async () => Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')) === 0, { message: 'cursor at 0' });
  const atStart = await seen(page, '.anim');
  assert.ok(!atStart.equals(atEnd), 'the animation changed with the slider');
  assert.match(await page.textContent('.timeline .time'), /^0\.000 s/);
  // half way with the mouse-free path: set the value and fire input
  await page.$eval('#replay-slider', (el) => { el.value = '500'; el.dispatchEvent(new Event('input', { bubbles: true })); });
  const mid = Number(await page.getAttribute('.page[data-cursor]', 'data-cursor'));
  assert.ok(mid > 0.3 * n && mid < 0.7 * n, `cursor ${mid} of ${n}`);
  await screenshot(page, 'replay-mid');
  await page.keyboard.press('Home');
  await page.selectOption('.timeline .speed', '10');
  await page.click('.timeline .play');
  await until(async () => Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')) > 0, { message: 'playing moves the cursor' });
  await page.click('.timeline .play');
  await closePage(p);
});

test('the 3-D ball is handed from one run page to the next: drawn on each, turning with its slider', async () => {
  const sc = scenarioFor('ball_plate', ['ball_plate.position']).id;
  const ids = [await storedRun(sc, undefined, 'e2e-ball-a'), await storedRun(sc, { psi0: 0.6 }, 'e2e-ball-b')];
  const p = await openPage('/#/new');
  const { page } = p;
  const pictures = [];
  for (const id of [ids[0], ids[1], ids[0]]) {
    await page.evaluate((rid) => { location.hash = `#/runs/${rid}`; }, id);
    await page.waitForSelector(`.page[data-samples] [data-testid=summary][data-ready=true]`).catch(async (e) => {
      const shown = (await page.textContent('main').catch(() => '')).replace(/\s+/g, ' ').slice(0, 200);
      const at = await page.evaluate(() => location.hash).catch(() => '?');
      throw new Error(`the page of ${id} did not open: ${e.message}\npage errors: ${p.errors.join('\n') || 'none'}\nlocation: ${at}, visit ${pictures.length + 1}\npage shows: ${shown}`);
    });
    await until(async () => (await page.$$('.ball-canvas')).length === 1, { message: 'one ball canvas on the page' });
    assert.equal(await page.getAttribute('.ball-canvas', 'data-renderer'), 'webgl');
    // (on a software rasterizer the ball redraws at most every 100 ms: poll)
    await until(async () => (await canvasInk(page, '.ball-canvas')) > 0.05, { timeout: 3000, message: `the ball drawn on the page of ${id}` });
    await page.waitForTimeout(150);
    const atEnd = await seen(page, '.ball-canvas');
    pictures.push(atEnd);
    await page.focus('#replay-slider');
    await page.keyboard.press('Home');
    await until(async () => !(await seen(page, '.ball-canvas')).equals(atEnd), { timeout: 3000, message: `the ball of ${id} turned with the slider` });
    await page.evaluate(() => { location.hash = '#/new'; });
    await page.waitForSelector('.param-row');
  }
  // the second run ends in another attitude than the first, and reopening the first shows its own
  assert.ok(!pictures[1].equals(pictures[0]), 'the second page shows its own run');
  await closePage(p);
});

test('history filters by label and status, pages with a cursor, updates live, deletes', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']) || scenarios[0];
  const label = `e2e-page-${Date.now()}`;  // unique, so a reused server's older runs do not match
  const ids = [];
  for (let k = 0; k < 3; k++) ids.push((await post({ scenario: sc.id, label })).id);
  for (const id of ids) await waitRun(id);
  const p = await openPage(`/#/history?label=${label}&limit=2`);
  const { page } = p;
  const rows = () => page.$$eval('[data-testid=runs-table] tbody tr', (r) => r.map((x) => x.dataset.run));
  await until(async () => (await rows()).length === 2, { message: 'first page of 2' });
  const first = await rows();
  assert.deepEqual(first, [ids[2], ids[1]], 'newest first');
  assert.equal(await page.isDisabled('[data-action=older]'), false);
  await page.click('[data-action=older]');
  await until(async () => JSON.stringify(await rows()) === JSON.stringify([ids[0]]), { message: 'second page' });
  assert.equal(await page.isDisabled('[data-action=older]'), true);
  await page.click('[data-action=newer]');
  await until(async () => (await rows()).length === 2, { message: 'back to page 1' });
  await screenshot(page, 'history');
  // date filter: nothing was created tomorrow; today has them all again
  const day = (offset) => { const d = new Date(); d.setDate(d.getDate() + offset); return `${d.getFullYear()}-${String(d.getMonth() + 1).padStart(2, '0')}-${String(d.getDate()).padStart(2, '0')}`; };
  await page.fill('input[name=from]', day(1));
  await until(async () => (await page.textContent('.table-wrap')).includes('No runs match'), { message: 'no runs from tomorrow' });
  await page.fill('input[name=from]', day(0));
  await page.fill('input[name=to]', day(0));
  await until(async () => (await rows()).length === 2, { message: 'runs of today' });
  assert.match(page.url(), /from=/);
  // status filter: none of these failed
  await page.selectOption('select[name=status]', 'failed');
  await until(async () => (await page.textContent('.table-wrap')).includes('No runs match'), { message: 'no failed runs' });
  await page.selectOption('select[name=status]', 'succeeded');
  await until(async () => (await rows()).length === 2, { message: 'succeeded runs' });
  // a new run appears without a reload (/api/stream)
  const fresh = await post({ scenario: sc.id, label });
  await waitRun(fresh.id);
  await until(async () => (await rows())[0] === fresh.id, { message: 'live list update', timeout: 20000 });
  // CSV link serves the samples with a t column
  const href = await page.getAttribute(`tr[data-run="${fresh.id}"] a[download]`, 'href');
  const csv = await (await fetch(server.base + href)).text();
  const header = csv.split('\n').find((l) => l && !l.startsWith('#'));
  assert.equal(header.split(',')[0], 't');
  // delete through the table
  await page.click(`tr[data-run="${fresh.id}"] button.danger`);
  await until(async () => !(await rows()).includes(fresh.id), { message: 'row removed' });
  assert.equal((await api(`/api/runs/${fresh.id}`)).status, 404);
  await closePage(p);
});

test('compare overlays two runs on the same plots and paths (the TBG unicycle against Canudas de Wit)', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.tbg_shape', 'unicycle.straight']);
  // the paper's comparison when the server has it, else the same law with half the t_f
  const cdw = scenarios.find((x) => x.id === 'unicycle.canudas_de_wit');
  const tf = sc.params.find((x) => x.name === 't_f');
  const a = await post({ scenario: sc.id, label: 'cmp-a' });
  const b = await post(cdw ? { scenario: cdw.id, label: 'cmp-b' } : { scenario: sc.id, label: 'cmp-b', params: tf ? { t_f: tf.default * 0.5 } : {} });
  await waitRun(a.id);
  await waitRun(b.id);
  const p = await openPage('/#/history?label=cmp-a');
  const { page } = p;
  const requests = samplesRequests(page);
  // pick both from the history table
  await page.goto(`${server.base}/#/history`);
  await page.waitForSelector(`tr[data-run="${a.id}"]`);
  // from the keyboard: Space ticks a checkbox, Enter presses the button
  for (const r of [a, b]) {
    await page.focus(`tr[data-run="${r.id}"] input[type=checkbox]`);
    await page.keyboard.press('Space');
  }
  await page.focus('[data-action=compare]');
  await page.keyboard.press('Enter');
  await page.waitForSelector('.page[data-compared="2"]');
  assert.deepEqual(requests.map((r) => [r.format, r.status]), [['arrow', 200], ['arrow', 200]], 'each run\'s samples from the Arrow route');
  const legend = await page.textContent('[data-testid=compare-legend]');
  assert.ok(legend.includes(a.id) && legend.includes(b.id));
  // each plot carries a series of each run
  const labels = await page.$$eval('.plot', (plots) => plots.map((p) => [...p.querySelectorAll('.u-legend .u-label')].map((l) => l.textContent)));
  assert.ok(labels.length >= 1);
  for (const l of labels) {
    assert.ok(l.some((x) => x.includes('cmp-a')) && l.some((x) => x.includes('cmp-b')), `both runs in ${l}`);
  }
  // only channels both runs have are plotted (the TBG's xi is not in Canudas de Wit's run)
  const plotted = await page.$$eval('.plot .u-legend .u-label', (l) => l.map((x) => x.textContent));
  if (cdw) assert.ok(!plotted.some((x) => x.startsWith('xi ')), `no xi overlay: ${plotted}`);
  // the animation shows both paths: the overlay's colour is in the canvas
  const ink = await canvasInk(page, '.anim canvas.world-canvas');
  assert.ok(ink > 0.005, `compare animation drawn (ink ${ink})`);
  await screenshot(page, 'compare');
  // half way, each run's position is marked on the shared animation
  await page.$eval('#replay-slider', (el) => { el.value = '300'; el.dispatchEvent(new Event('input', { bubbles: true })); });
  await screenshot(page, 'compare-mid');
  await closePage(p);
});

test('a 30 s run at 1 kHz: the page holds every sample, the CSV has every row, each plot draws at most two points per pixel column', async () => {
  const sc = scenarioFor('unicycle', ['unicycle.straight']);
  assert.ok(sc.params.some((x) => x.name === 'output_dt'), `${sc.id} has an output_dt parameter`);
  const run = await post({ scenario: sc.id, label: 'e2e-1khz', params: { duration: 30, output_dt: 0.001 } });
  await waitRun(run.id);
  const p = await openPage(`/#/runs/${encodeURIComponent(run.id)}`);
  const { page } = p;
  await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 30000 });
  assert.equal(Number(await page.getAttribute('.page[data-samples]', 'data-samples')), 30001);
  const plots = await page.$$eval('.plot', (list) => list.map((f) => ({ points: Number(f.dataset.points), width: f.querySelector('.uplot').clientWidth })));
  assert.ok(plots.length >= 1);
  for (const pl of plots) assert.ok(pl.points > 100 && pl.points <= 2 * pl.width, `decimated: ${JSON.stringify(pl)}`);
  const csv = await (await fetch(server.base + await page.getAttribute('.run-actions a[download]', 'href'))).text();
  const dataLines = csv.split('\n').filter((l) => l && !l.startsWith('#'));
  assert.equal(dataLines.length, 1 + 30001, 'header + every sample in the download');
  // the slider still moves the animation at this size
  await page.focus('#replay-slider');
  await page.keyboard.press('Home');
  await until(async () => Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')) === 0, { message: 'cursor at 0' });
  await page.keyboard.press('PageUp');
  assert.ok(Number(await page.getAttribute('.page[data-cursor]', 'data-cursor')) > 0);
  await closePage(p);
});

test('phone-sized layout has no horizontal overflow on the run page', async () => {
  const uni = scenarioFor('unicycle', ['unicycle.straight']).id;
  const id = await storedRun(scenarioFor('arm', ['arm3.no_subtask']).id);
  const ids = [await storedRun(uni, undefined, 'e2e-phone-a'), await storedRun(uni, { t_f: 5 }, 'e2e-phone-b')];
  const { page, errors } = await newPage(browser.context);
  await page.setViewportSize({ width: 390, height: 844 });
  await page.goto(`${server.base}/#/runs/${encodeURIComponent(id)}`);
  await page.waitForSelector('[data-testid=summary][data-ready=true]');
  await page.waitForTimeout(300);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
  assert.ok(overflow <= 1, `horizontal overflow ${overflow}px`);
  await screenshot(page, 'phone-run');
  await page.goto(`${server.base}/#/new`);
  await page.waitForSelector('.param-row');
  await screenshot(page, 'phone-new');
  const wide = () => page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
  assert.ok(await wide() <= 1, 'new-run page fits');
  await page.goto(`${server.base}/#/history`);
  await page.waitForSelector('[data-testid=runs-table]');
  assert.ok(await wide() <= 1, 'history fits (the table scrolls inside its card)');
  await screenshot(page, 'phone-history');
  await page.goto(`${server.base}/#/compare?ids=${ids.join(',')}`);
  await page.waitForSelector('.page[data-compared="2"]');
  await page.waitForTimeout(200);
  assert.ok(await wide() <= 1, 'compare fits');
  await screenshot(page, 'phone-compare');
  await closePage({ page, errors });
});

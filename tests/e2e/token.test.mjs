// The viewer against a server started with --token: every state-changing request (POST, DELETE)
// and every WebSocket command needs the bearer token (server/net/http_app.cc, access.h). The
// viewer must ask for it when the server answers 401 (or refuses a command), from the keyboard,
// keep it for the tab's session and send it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, newPage, screenshot, until } from './harness.mjs';

const TOKEN = 'e2e-secret-token';
const SCENARIO = 'unicycle.straight';
let server;
let browser;

async function api(path, { method = 'GET', body, token } = {}) {
  const headers = {};
  if (body) headers['Content-Type'] = 'application/json';
  if (token) headers.Authorization = `Bearer ${token}`;
  const res = await fetch(server.base + path, { method, headers, body: body ? JSON.stringify(body) : undefined });
  const text = await res.text();
  return { status: res.status, body: text ? JSON.parse(text) : null };
}

async function openPage(path) {
  const p = await newPage(browser.context, { expected: [401] });
  p.page.on('dialog', (d) => d.accept());
  await p.page.goto(server.base + path);
  return p;
}

const liveState = (page) => page.textContent('[data-testid=live-state]');

before(async () => {
  server = await startServer(process.env.ROLLOUT_SERVER, ['--token', TOKEN]);
  browser = await launchBrowser();
  // the premise: without the token the server refuses a change
  const r = await api('/api/runs', { method: 'POST', body: { scenario: SCENARIO } });
  assert.equal(r.status, 401);
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

test('--token: submitting asks for the token in a keyboard dialog, a wrong one is refused, the right one starts the run and drives it', async () => {
  const { page, errors } = await openPage(`/#/new?scenario=${SCENARIO}`);
  await page.waitForSelector('.param-row');
  const label = `token-${Date.now()}`;
  await page.check('#mode-live');
  await page.fill('#speed', '0.25');
  await page.fill('#label', label);
  await page.click('button[type=submit]');
  await page.waitForSelector('[data-testid=token-dialog][open]');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'token-input', 'focus is in the token field');
  await screenshot(page, 'token-dialog');
  await page.keyboard.type('not-the-token');
  await page.keyboard.press('Enter');
  // refused: the dialog comes back saying so, and nothing was created
  await page.waitForSelector('[data-testid=token-dialog][open] #token-error:not(:empty)');
  assert.match(await page.textContent('#token-error'), /refused/);
  assert.equal((await api(`/api/runs?label=${label}`)).body.runs.length, 0);
  await page.keyboard.type(TOKEN);
  await page.keyboard.press('Enter');
  await page.waitForURL(/#\/runs\//);
  const id = decodeURIComponent(page.url().split('#/runs/')[1]);
  assert.equal((await api(`/api/runs/${id}`)).body.label, label);
  assert.equal(await page.evaluate(() => sessionStorage.getItem('rollout.token')), TOKEN);
  assert.equal(await page.textContent('#token-button'), 'Token set');
  // the run page opened its stream with the token, so live commands work without asking
  await page.waitForSelector('.live-controls:not([hidden]) [data-action=pause]');
  await page.click('[data-action=pause]');
  await page.waitForSelector('[data-action=resume]');
  assert.match(await liveState(page), /paused/);
  assert.equal(await page.isVisible('[data-testid=token-dialog]'), false);
  await page.click('[data-action=cancel]');
  await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 20000 });
  assert.equal((await api(`/api/runs/${id}`)).body.status, 'cancelled');
  assert.deepEqual(errors, []);
  await page.close();
});

test('--token: a tab without the token asks when a live command is refused, reopens the stream and the command takes effect; delete then needs no prompt', async () => {
  const created = await api('/api/runs', { method: 'POST', token: TOKEN, body: { scenario: SCENARIO, mode: 'live', speed: 0.25, label: 'token-tab', params: { t_f: 5 } } });
  // (t_f = 5 s: 24 s of wall time, so the run is still going when a loaded machine has opened the page)
  assert.equal(created.status, 202);
  const id = created.body.id;
  const { page, errors } = await openPage(`/#/runs/${encodeURIComponent(id)}`);
  await page.waitForSelector('.live-controls:not([hidden]) [data-action=pause]');
  await until(async () => Number(await page.getAttribute('.page[data-samples]', 'data-samples')) > 3, { message: 'frames arrive' });
  // Escape declines: the command stays undone and the page says why
  await page.focus('[data-action=pause]');
  await page.keyboard.press('Enter');
  await page.waitForSelector('[data-testid=token-dialog][open]');
  await page.keyboard.press('Escape');
  await until(async () => !(await page.isVisible('[data-testid=token-dialog]')), { message: 'dialog closed' });
  await until(async () => /token/.test(await page.textContent('#toast')), { message: 'toast names the token' });
  assert.doesNotMatch(await liveState(page), /paused/);
  // the keyboard again, now with the token
  await page.focus('[data-action=pause]');
  await page.keyboard.press('Enter');
  await page.waitForSelector('[data-testid=token-dialog][open]');
  await page.keyboard.type(TOKEN);
  await page.keyboard.press('Enter');
  await page.waitForSelector('[data-action=resume]', { timeout: 10000 });
  assert.match(await liveState(page), /paused/);
  // The stream reopened with the token replays the run's history: the page's count restarts from
  // 0, so take the count once the replay has settled (the same twice, 400 ms apart).
  let held = -1;
  await until(async () => {
    const now = Number(await page.getAttribute('.page[data-samples]', 'data-samples'));
    const settled = now > 0 && now === held;
    held = now;
    return settled;
  }, { interval: 400, message: 'the replayed history settles' });
  await page.waitForTimeout(800);
  assert.equal(Number(await page.getAttribute('.page[data-samples]', 'data-samples')), held, 'paused on the server');
  await page.click('[data-action=cancel]');
  await page.waitForSelector('[data-testid=summary][data-ready=true]', { timeout: 20000 });
  // the reopened stream replayed the history once: the page holds exactly the stored samples
  const stored = (await api(`/api/runs/${id}/samples?format=json`)).body.rows.length;
  await until(async () => Number(await page.getAttribute('.page[data-samples]', 'data-samples')) === stored, { message: `page samples = ${stored} stored` });
  // history delete sends the kept token: no dialog
  await page.goto(`${server.base}/#/history?label=token-tab`);
  await page.waitForSelector(`tr[data-run="${id}"]`);
  await page.click(`tr[data-run="${id}"] button.danger`);
  await until(async () => (await api(`/api/runs/${id}`)).status === 404, { message: 'run deleted' });
  assert.equal(await page.isVisible('[data-testid=token-dialog]'), false);
  assert.deepEqual(errors, []);
  await page.close();
});

// Shared pieces of the viewer's end-to-end tests: start the real rollout-server on 127.0.0.1 with
// a free port, a temporary database and --web pointing at web/; launch /usr/bin/chromium headless
// through playwright-core with a fresh profile; collect console errors; save screenshots under
// build/e2e-artifacts/.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
export const repoRoot = path.resolve(here, '../..');
export const artifacts = process.env.ROLLOUT_E2E_ARTIFACTS || path.join(repoRoot, 'build', 'e2e-artifacts');

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.unref();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

async function waitForHealth(base, proc, timeoutMs = 20000) {
  const t0 = Date.now();
  let lastErr = null;
  while (Date.now() - t0 < timeoutMs) {
    if (proc && proc.exitCode !== null) throw new Error(`rollout-server exited with ${proc.exitCode}`);
    try {
      const res = await fetch(`${base}/api/health`);
      if (res.ok) return;
    } catch (e) {
      lastErr = e;
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`rollout-server did not answer /api/health in ${timeoutMs} ms: ${lastErr}`);
}

// Starts the server binary (or uses ROLLOUT_E2E_URL when set, for a server already running).
// Returns {base, stop(), log()}. extraArgs: more command-line options (e.g. ['--token', 't']).
export async function startServer(binary, extraArgs = []) {
  if (process.env.ROLLOUT_E2E_URL) {
    const base = process.env.ROLLOUT_E2E_URL.replace(/\/$/, '');
    await waitForHealth(base, null);
    return { base, stop: async () => {}, log: () => '' };
  }
  if (!binary || !fs.existsSync(binary)) throw new Error(`rollout-server binary not found: ${binary}`);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'rollout-e2e-'));
  const port = await freePort();
  const args = ['--host', '127.0.0.1', '--port', String(port), '--db', path.join(dir, 'rollout.db'), '--web', path.join(repoRoot, 'web'), '--workers', '2'];
  args.push(...extraArgs);
  if (process.env.ROLLOUT_E2E_SERVER_ARGS) args.push(...process.env.ROLLOUT_E2E_SERVER_ARGS.split(' ').filter(Boolean));
  let output = '';
  const proc = spawn(binary, args, { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'] });
  proc.stdout.on('data', (d) => (output += d));
  proc.stderr.on('data', (d) => (output += d));
  const base = `http://127.0.0.1:${port}`;
  try {
    await waitForHealth(base, proc);
  } catch (e) {
    proc.kill('SIGKILL');
    throw new Error(`${e.message}\n--- server output ---\n${output}`);
  }
  return {
    base,
    log: () => output,
    stop: async () => {
      if (proc.exitCode === null) {
        proc.kill('SIGTERM');
        await new Promise((r) => {
          const t = setTimeout(() => { proc.kill('SIGKILL'); r(); }, 5000);
          proc.on('exit', () => { clearTimeout(t); r(); });
        });
      }
      fs.rmSync(dir, { recursive: true, force: true });
    },
  };
}

export async function launchBrowser() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'rollout-e2e-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run',
      // WebGL through the software rasterizer, so the three.js ball renders without a GPU.
      '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
    ],
    viewport: { width: 1366, height: 900 },
  });
  return {
    context,
    close: async () => {
      await context.close();
      fs.rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}

// A page whose console errors and uncaught exceptions are collected in `errors`. Chromium logs
// every 4xx response as a console error; `expected` lists the statuses a test provokes on purpose
// (422 for the validation test's bad value, 401 for the token test), which are not script errors.
export async function newPage(context, { expected = [422] } = {}) {
  const page = await context.newPage();
  const errors = [];
  const allowed = new RegExp(`status of (${expected.join('|')})\\b`);
  page.on('console', (msg) => {
    if (msg.type() === 'error' && !(expected.length && allowed.test(msg.text()))) errors.push(`console: ${msg.text()}`);
  });
  page.on('pageerror', (err) => errors.push(`pageerror: ${err.message}`));
  return { page, errors };
}

export async function screenshot(page, name) {
  fs.mkdirSync(artifacts, { recursive: true });
  const file = path.join(artifacts, `${name}.png`);
  await page.screenshot({ path: file, fullPage: true });
  return file;
}

// Polls fn() until it returns a truthy value.
export async function until(fn, { timeout = 20000, interval = 100, message = 'condition' } = {}) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeout) {
    last = await fn();
    if (last) return last;
    await new Promise((r) => setTimeout(r, interval));
  }
  throw new Error(`timed out waiting for ${message} (last: ${JSON.stringify(last)})`);
}

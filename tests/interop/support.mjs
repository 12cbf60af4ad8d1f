// Shared pieces of the interop tests: the fixture writer, the rollout CLI and a real
// rollout-server on 127.0.0.1 (free port, temporary database), raw HTTP without automatic
// decompression, and readers of the truth files.
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const repoRoot = path.resolve(here, '../..');

function binary(envName) {
  const p = process.env[envName];
  if (!p || !fs.existsSync(p)) throw new Error(`${envName} must name a built binary (CTest sets it), got '${p}'`);
  return p;
}

export function tempDir(prefix = 'rollout-interop-') {
  return fs.mkdtempSync(path.join(os.tmpdir(), prefix));
}

// Runs the fixture writer; returns {dir, info, values (Float64Array, row-major), bytes(name)}.
export function writeFixture() {
  const dir = tempDir();
  execFileSync(binary('ROLLOUT_INTEROP_FIXTURE'), [dir]);
  const info = JSON.parse(fs.readFileSync(path.join(dir, 'fixture.json'), 'utf8'));
  const raw = fs.readFileSync(path.join(dir, 'fixture.f64'));
  const values = new Float64Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.byteLength));
  return { dir, info, values, bytes: (name) => new Uint8Array(fs.readFileSync(path.join(dir, name))) };
}

// `rollout run SCENARIO args...` in a temporary folder; returns the folder.
export function runCli(scenario, args) {
  const dir = tempDir();
  execFileSync(binary('ROLLOUT_CLI'), ['run', scenario, ...args], { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'] });
  return dir;
}

// CSV as written by rollout (optional '#' preamble, a header row, numbers in shortest
// round-trip form): {names, rows: number[][]}.
export function parseCsv(text) {
  const lines = text.split('\n').filter((l) => l && !l.startsWith('#'));
  const names = lines[0].split(',');
  return { names, rows: lines.slice(1).map((l) => l.split(',').map(Number)) };
}

// Same double, bit for bit (Object.is tells -0 from 0; NaN payloads need the bytes).
export function sameBits(a, b) {
  const x = new Float64Array([a, b]);
  const u = new BigUint64Array(x.buffer);
  return u[0] === u[1];
}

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

// GET without any decoding: {status, headers, body (Buffer)}. Bounded by a 30 s timeout.
export function rawGet(url, headers = {}) {
  return new Promise((resolve, reject) => {
    const req = http.get(url, { headers }, (res) => {
      const parts = [];
      res.on('data', (d) => parts.push(d));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(parts) }));
      res.on('error', reject);
    });
    req.setTimeout(30000, () => req.destroy(new Error(`GET ${url}: no answer in 30 s`)));
    req.on('error', reject);
  });
}

// Starts rollout-server; returns {base, stop(), log()}.
export async function startServer(extraArgs = []) {
  const dir = tempDir('rollout-interop-server-');
  const port = await freePort();
  const args = ['--host', '127.0.0.1', '--port', String(port), '--db', path.join(dir, 'rollout.db'),
    '--web', path.join(repoRoot, 'web'), '--openapi', path.join(repoRoot, 'api', 'openapi.json'),
    '--workers', '2', ...extraArgs];
  let output = '';
  const proc = spawn(binary('ROLLOUT_SERVER'), args, { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'] });
  proc.stdout.on('data', (d) => (output += d));
  proc.stderr.on('data', (d) => (output += d));
  const base = `http://127.0.0.1:${port}`;
  const t0 = Date.now();
  for (;;) {
    if (proc.exitCode !== null) throw new Error(`rollout-server exited with ${proc.exitCode}\n${output}`);
    try {
      if ((await fetch(`${base}/api/health`)).ok) break;
    } catch {
      // not listening yet
    }
    if (Date.now() - t0 > 20000) {
      proc.kill('SIGKILL');
      throw new Error(`rollout-server did not answer /api/health in 20 s\n${output}`);
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  return {
    base,
    dir,
    log: () => output,
    stop: async () => {
      if (proc.exitCode !== null) return;
      proc.kill('SIGTERM');
      await new Promise((r) => {
        const t = setTimeout(() => { proc.kill('SIGKILL'); r(); }, 5000);
        proc.on('exit', () => { clearTimeout(t); r(); });
      });
    },
  };
}

// Submits a batch run and waits (at most 60 s) until it has finished; returns the run object.
export async function runToEnd(base, request) {
  const res = await fetch(`${base}/api/runs`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(request),
  });
  if (res.status !== 202) throw new Error(`POST /api/runs: ${res.status} ${await res.text()}`);
  const { id } = await res.json();
  const t0 = Date.now();
  for (;;) {
    const run = await (await fetch(`${base}/api/runs/${id}`)).json();
    if (!['queued', 'running'].includes(run.status)) return run;
    if (Date.now() - t0 > 60000) throw new Error(`run ${id} still ${run.status} after 60 s`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

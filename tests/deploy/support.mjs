// What the deployment tests share: the manifests parsed with a real YAML parser, what
// rollout-server --help and the Dockerfile say, and the real server started as a container spec
// would start it.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseAllDocuments } from 'yaml';

export const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const server = process.env.ROLLOUT_SERVER;
if (!server) throw new Error('ROLLOUT_SERVER is not set (CTest sets it: tests/deploy/CMakeLists.txt)');

// Every document of a YAML file, as plain data. Merge keys (`<<: *anchor`) are YAML 1.1, which
// compose follows; a parse error or warning fails the test, as it would fail the tool.
export function loadYaml(relative) {
  const text = fs.readFileSync(path.join(repo, relative), 'utf8');
  return parseAllDocuments(text, { merge: true, prettyErrors: true }).map((doc) => {
    if (doc.errors.length || doc.warnings.length) {
      throw new Error(`${relative}: ${[...doc.errors, ...doc.warnings].join('\n')}`);
    }
    return doc.toJS({ maxAliasCount: 100 });
  });
}

// The options and environment variables rollout-server has: CLI11 prints each option as
// "--name TYPE (Env:ROLLOUT_NAME)".
export function serverHelp() {
  const run = spawnSync(server, ['--help'], { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`${server} --help exited ${run.status}: ${run.stderr}`);
  const options = new Set(run.stdout.match(/--[a-z0-9-]+/g));
  const envs = new Set([...run.stdout.matchAll(/\(Env:(ROLLOUT_[A-Z0-9_]+)\)/g)].map((m) => m[1]));
  if (options.size < 10 || envs.size < 10) throw new Error(`unexpected --help:\n${run.stdout}`);
  return { options, envs, text: run.stdout };
}

// The options a command line uses ("--name value" or "--name=value").
export function optionsOf(args) {
  return (args ?? []).filter((a) => a.startsWith('--')).map((a) => a.split('=')[0]);
}

// The image's stage of the Dockerfile (the last one): its ENV, USER, EXPOSE, VOLUME, ENTRYPOINT
// and the uid/gid its user is created with.
export function dockerImage() {
  const text = fs.readFileSync(path.join(repo, 'Dockerfile'), 'utf8').replace(/\\\n/g, ' ');
  const stage = text.split(/^FROM /m).pop();
  const line = (word) => (stage.match(new RegExp(`^${word} (.*)$`, 'm')) ?? [])[1]?.trim();
  // The commands that make the user: "useradd ... NAME" up to the next && (or the line's end).
  const useradd = (stage.match(/useradd ([^&\n]*)/) ?? ['', ''])[1];
  const groupadd = (stage.match(/groupadd ([^&\n]*)/) ?? ['', ''])[1];
  const env = Object.fromEntries(
    [...(line('ENV') ?? '').matchAll(/([A-Z_][A-Z0-9_]*)=(\S+)/g)].map((m) => [m[1], m[2]]));
  return {
    env,
    user: line('USER'),
    port: Number(line('EXPOSE')),
    volumes: JSON.parse(line('VOLUME') ?? '[]'),
    entrypoint: JSON.parse(line('ENTRYPOINT') ?? '[]'),
    userName: useradd.trim().split(/\s+/).pop(),
    uid: Number((useradd.match(/--uid (\d+)/) ?? [])[1]),
    gid: Number((groupadd.match(/--gid (\d+)/) ?? [])[1]),
  };
}

// A URI with a password in it ("postgresql://user:PASSWORD@host", "password=...").
export function hasInlinePassword(text) {
  return /:\/\/[^/@:\s]+:[^@\s]+@/.test(text) || /password=/i.test(text);
}

// Where the image keeps what the build stage copied, and where that is in this repository.
const imagePaths = {
  '/usr/local/share/rollout/web': path.join(repo, 'web'),
  '/usr/local/share/rollout/openapi.json': path.join(repo, 'api/openapi.json'),
  '/usr/local/share/rollout/figures.json': path.join(repo, 'api/figures.json'),
};

// Starts rollout-server with a container's command-line arguments and environment (the image's
// ENV under the container's own), as the container would, except: paths inside the image point
// into this repository, files the container mounts (`files`: container path -> content; the
// string DATABASE stands for the database) are made in a temporary folder, the database is a
// SQLite file there, and it listens on 127.0.0.1 on a free port. Resolves to
// { port, stop(), stderr() } once the server prints its listening line.
export async function startLikeContainer({ args = [], env = {}, files = {} }) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'rollout-deploy-'));
  const database = path.join(dir, 'rollout.db');
  const mounted = {};
  for (const [where, content] of Object.entries(files)) {
    const local = path.join(dir, 'mounts', where);
    fs.mkdirSync(path.dirname(local), { recursive: true });
    fs.writeFileSync(local, content === 'DATABASE' ? `${database}\n` : content);
    mounted[where] = local;
  }
  const local = (value) => mounted[value] ?? imagePaths[value] ??
    (value === '/data/rollout.db' ? database : value);
  const environment = { PATH: process.env.PATH, HOME: dir };
  for (const [name, value] of Object.entries({ ...dockerImage().env, ...env })) {
    environment[name] = local(String(value));
  }
  environment.ROLLOUT_HOST = '127.0.0.1';
  environment.ROLLOUT_PORT = '0';
  const argv = args.map((a, i) => (args[i - 1] === '--host' ? '127.0.0.1'
    : args[i - 1] === '--port' ? '0' : local(a)));
  const child = spawn(server, argv, { env: environment, stdio: ['ignore', 'pipe', 'pipe'] });
  let stdout = '';
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  const port = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no listening line in 20 s; stderr:\n${stderr}`)), 20000);
    child.stdout.on('data', (d) => {
      stdout += d;
      const m = stdout.match(/listening on http:\/\/127\.0\.0\.1:(\d+)/);
      if (m) { clearTimeout(timer); resolve(Number(m[1])); }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`rollout-server ${argv.join(' ')} exited ${code}:\n${stderr}`));
    });
  });
  const stop = () => new Promise((resolve) => {
    child.removeAllListeners('exit');
    child.on('exit', () => { fs.rmSync(dir, { recursive: true, force: true }); resolve(); });
    child.kill('SIGTERM');
  });
  return { port, stop, stderr: () => stderr };
}

// One HTTP request with any Host header (fetch does not let a caller set it).
export function request(port, { method = 'GET', path: target = '/', headers = {}, body } = {}) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: '127.0.0.1', port, method, path: target, headers }, (res) => {
      let text = '';
      res.setEncoding('utf8');
      res.on('data', (d) => { text += d; });
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, text }));
    });
    req.on('error', reject);
    req.end(body);
  });
}

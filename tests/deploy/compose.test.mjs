// deploy/compose.yaml against rollout-server and the Dockerfile: the options and variables exist,
// secrets stay out of the file, ports and the image's user and volume agree, and each replica's
// options, given to the real server, start it and answer its health check.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import {
  dockerImage, hasInlinePassword, loadYaml, optionsOf, repo, request, serverHelp, startLikeContainer,
} from './support.mjs';

const [compose] = loadYaml('deploy/compose.yaml');
const help = serverHelp();
const image = dockerImage();
const token = 'deploy-test-token';
// The variables a compose file may take from deploy/.env, with the values the test gives them.
const interpolated = { ROLLOUT_TOKEN: token };

// The services that run the repository's image.
const replicas = Object.entries(compose.services).filter(([, s]) => s.build?.dockerfile === 'Dockerfile');
const environment = (s) => s.environment ?? {};
const replicaId = (s) => {
  const args = s.command ?? [];
  const at = args.indexOf('--replica-id');
  return at >= 0 ? args[at + 1] : environment(s).ROLLOUT_REPLICA_ID;
};
// "127.0.0.1:8081:8080" -> { ip, published, target }
const portOf = (p) => {
  const [ip, published, target] = String(p).split(':');
  return { ip, published: Number(published), target: Number(target) };
};

test('two or more replicas of the Dockerfile image, with distinct replica ids', () => {
  assert.ok(replicas.length >= 2, `replicas: ${replicas.map(([n]) => n)}`);
  for (const [name, s] of replicas) {
    assert.equal(s.build.context, '..', `${name}: builds the repository (deploy/..)`);
    assert.equal(s.entrypoint, undefined, `${name}: keeps the image's entrypoint (rollout-server)`);
    assert.ok(image.entrypoint[0].endsWith('/rollout-server'));
    assert.ok(replicaId(s), `${name}: has a --replica-id`);
  }
  const ids = replicas.map(([, s]) => replicaId(s));
  assert.equal(new Set(ids).size, ids.length, `replica ids: ${ids}`);
});

test('PostgreSQL 15 with a named volume, a pg_isready healthcheck, and the replicas wait for it', () => {
  const db = compose.services.db;
  assert.equal(db.image, 'postgres:15');
  assert.ok(db.healthcheck.test.includes('pg_isready'), JSON.stringify(db.healthcheck.test));
  const [volume] = db.volumes[0].split(':');
  assert.ok(volume in (compose.volumes ?? {}), `named volume ${volume}`);
  assert.equal(db.environment.POSTGRES_PASSWORD, undefined, 'the password comes from a file');
  const passwordFile = db.environment.POSTGRES_PASSWORD_FILE;
  assert.match(passwordFile, /^\/run\/secrets\//);
  assert.ok(db.secrets.includes(passwordFile.split('/').pop()));
  for (const [name, s] of replicas) {
    assert.equal(s.depends_on?.db?.condition, 'service_healthy', name);
  }
});

test('every option and ROLLOUT_ variable the replicas use is one rollout-server has', () => {
  for (const [name, s] of replicas) {
    for (const option of optionsOf(s.command)) {
      assert.ok(help.options.has(option), `${name}: rollout-server has no option ${option}`);
    }
    for (const variable of Object.keys(environment(s))) {
      assert.ok(help.envs.has(variable), `${name}: rollout-server reads no ${variable}`);
    }
  }
  for (const variable of Object.keys(image.env).filter((v) => v.startsWith('ROLLOUT_'))) {
    assert.ok(help.envs.has(variable), `Dockerfile ENV: rollout-server reads no ${variable}`);
  }
});

test('secrets are referenced, not written in the file', () => {
  for (const [name, s] of replicas) {
    const args = s.command ?? [];
    assert.ok(!args.includes('--token') && !args.includes('--db'), `${name}: no secret on a command line`);
    for (const [variable, value] of Object.entries(environment(s))) {
      assert.ok(!hasInlinePassword(String(value)), `${name}: ${variable} holds a password`);
    }
    assert.match(environment(s).ROLLOUT_TOKEN, /^\$\{ROLLOUT_TOKEN[:?}]/, `${name}: token from deploy/.env`);
    const dbFile = environment(s).ROLLOUT_DB_FILE;
    assert.match(dbFile, /^\/run\/secrets\/[a-z_]+$/, `${name}: the URI from a secret's file`);
    const secret = dbFile.split('/').pop();
    assert.ok(s.secrets.includes(secret), `${name} mounts ${secret}`);
    assert.ok(compose.secrets[secret]?.file, `secret ${secret} is a file`);
  }
  // The files and deploy/.env (the token) are made by hand and never committed.
  const ignored = fs.readFileSync(path.join(repo, 'deploy/.gitignore'), 'utf8').split('\n');
  assert.ok(ignored.includes('secrets/') && ignored.includes('.env'), 'deploy/.gitignore');
  for (const { file } of Object.values(compose.secrets)) assert.match(file, /^\.\/secrets\//);
});

test("ports, user and volume agree with the Dockerfile's image", () => {
  assert.equal(image.env.ROLLOUT_PORT, String(image.port), 'EXPOSE is the port the server listens on');
  const published = [];
  for (const [name, s] of replicas) {
    assert.equal(s.user, undefined, `${name}: runs as the image's user (${image.user})`);
    const [volume] = image.volumes;
    assert.ok((s.tmpfs ?? []).includes(volume) || (s.volumes ?? []).some((v) => v.endsWith(`:${volume}`)),
      `${name}: mounts the image's volume ${volume}`);
    for (const p of s.ports.map(portOf)) {
      assert.equal(p.ip, '127.0.0.1', `${name}: published on loopback only`);
      assert.equal(p.target, image.port, `${name}: to the server's --port`);
      published.push(p.published);
    }
  }
  assert.equal(new Set(published).size, published.length, `published ports: ${published}`);
});

for (const [name, s] of replicas) {
  test(`${name}: rollout-server starts with its options and answers its health checks`, async () => {
    const env = Object.fromEntries(Object.entries(environment(s)).map(([variable, value]) => [
      variable, String(value).replace(/\$\{(\w+)[^}]*\}/g, (_, v) => {
        assert.ok(v in interpolated, `${name}: ${variable} takes \${${v}}, which the test does not know`);
        return interpolated[v];
      })]));
    const files = Object.fromEntries(s.secrets.map((secret) => [`/run/secrets/${secret}`, 'DATABASE']));
    const running = await startLikeContainer({ args: s.command, env, files });
    try {
      // What a browser on the machine sends through the published port.
      const host = `127.0.0.1:${portOf(s.ports[0]).published}`;
      const health = await request(running.port, { path: '/api/health', headers: { Host: host } });
      assert.equal(health.status, 200, health.text);
      const body = JSON.parse(health.text);
      assert.equal(body.status, 'ok');
      assert.equal(body.replica, replicaId(s));
      const viewer = await request(running.port, { path: '/', headers: { Host: host } });
      assert.equal(viewer.status, 200, 'the server serves the viewer');
      assert.match(viewer.headers['content-type'], /text\/html/);
      const unauthorized = await request(running.port, {
        method: 'POST', path: '/api/runs', headers: { Host: host, 'Content-Type': 'application/json' }, body: '{}',
      });
      assert.equal(unauthorized.status, 401, 'the token is in force');
      // The compose healthcheck itself, pointed at this server's port.
      const [kind, ...command] = s.healthcheck.test;
      assert.equal(kind, 'CMD');
      const probe = command.map((a) => a.replace('/dev/tcp/127.0.0.1/8080', `/dev/tcp/127.0.0.1/${running.port}`));
      assert.ok(probe.join(' ').includes(`/${running.port}`), 'the healthcheck connects to port 8080');
      const check = spawnSync(probe[0], probe.slice(1), { encoding: 'utf8', timeout: 10000 });
      assert.equal(check.status, 0, `healthcheck failed: ${check.stderr}`);
    } finally {
      await running.stop();
    }
  });
}

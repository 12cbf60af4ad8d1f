// deploy/k8s against rollout-server and the Dockerfile: the objects and their selectors, the
// options and variables, the Secret's keys, the user and ports, and the container's spec given to
// the real server, which must then answer every probe as the kubelet sends it.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import {
  dockerImage, hasInlinePassword, loadYaml, optionsOf, repo, request, serverHelp, startLikeContainer,
} from './support.mjs';

const help = serverHelp();
const image = dockerImage();
const [kustomization] = loadYaml('deploy/k8s/kustomization.yaml');
const [deployment] = loadYaml('deploy/k8s/deployment.yaml');
const [service] = loadYaml('deploy/k8s/service.yaml');
const [secret] = loadYaml('deploy/k8s/secret.example.yaml');
const pod = deployment.spec.template.spec;
const [container] = pod.containers;
const podName = 'rollout-5d8f7c9b6-x2x7q';
const token = 'deploy-test-token';
// What the kubelet sends as Host when a probe names none: the pod's IP and port.
const podHost = '10.244.0.7:8080';

const subset = (small, large) => Object.entries(small).every(([k, v]) => large[k] === v);
// A port given by name or number -> the container's port number.
const containerPort = (port) =>
  container.ports.find((p) => p.name === port || p.containerPort === port)?.containerPort;
const secretKeys = new Set(Object.keys(secret.stringData ?? {}));
const argValue = (option) => {
  const at = (container.args ?? []).indexOf(option);
  return at >= 0 ? container.args[at + 1] : undefined;
};

test('the objects: a Deployment, a Service and a Secret, and kustomize lists the first two', () => {
  assert.equal(deployment.apiVersion, 'apps/v1');
  assert.equal(deployment.kind, 'Deployment');
  assert.equal(service.kind, 'Service');
  assert.equal(secret.kind, 'Secret');
  assert.equal(kustomization.kind, 'Kustomization');
  for (const file of kustomization.resources) {
    assert.ok(fs.existsSync(path.join(repo, 'deploy/k8s', file)), `kustomization: ${file}`);
  }
  assert.deepEqual([...kustomization.resources].sort(), ['deployment.yaml', 'service.yaml']);
  // No manifest in the folder that this test does not read.
  const files = fs.readdirSync(path.join(repo, 'deploy/k8s')).filter((f) => /\.ya?ml$/.test(f)).sort();
  assert.deepEqual(files, ['deployment.yaml', 'kustomization.yaml', 'secret.example.yaml', 'service.yaml']);
  assert.ok(deployment.spec.replicas >= 2, `replicas: ${deployment.spec.replicas}`);
  assert.equal(pod.containers.length, 1);
});

test("selectors match the pods' labels, and the Service reaches the server's port", () => {
  const labels = deployment.spec.template.metadata.labels;
  assert.ok(subset(deployment.spec.selector.matchLabels, labels), 'Deployment selector');
  assert.ok(subset(service.spec.selector, labels), 'Service selector');
  for (const p of service.spec.ports) {
    assert.equal(containerPort(p.targetPort), image.port, `Service port ${p.name}`);
  }
  assert.equal(container.ports[0].containerPort, image.port, 'EXPOSE');
  assert.equal(image.env.ROLLOUT_PORT, String(image.port), "the server's --port in the image");
});

test('every option and ROLLOUT_ variable the container uses is one rollout-server has', () => {
  assert.equal(container.command, undefined, "keeps the image's entrypoint (rollout-server)");
  for (const option of optionsOf(container.args)) {
    assert.ok(help.options.has(option), `rollout-server has no option ${option}`);
  }
  for (const { name } of container.env) {
    assert.ok(help.envs.has(name), `rollout-server reads no ${name}`);
  }
});

test('the database URI and the token come from the Secret, which holds placeholders only', () => {
  const args = container.args ?? [];
  assert.ok(!args.includes('--token') && !args.includes('--db'), 'no secret on the command line');
  for (const e of container.env) {
    assert.ok(!('value' in e) || !hasInlinePassword(String(e.value)), `${e.name} holds a password`);
    const ref = e.valueFrom?.secretKeyRef;
    if (ref) {
      assert.ok(ref.name === secret.metadata.name && secretKeys.has(ref.key), `${e.name}: ${ref.name}/${ref.key}`);
    }
  }
  const tokenEnv = container.env.find((e) => e.name === 'ROLLOUT_TOKEN');
  assert.ok(tokenEnv?.valueFrom?.secretKeyRef, 'ROLLOUT_TOKEN from the Secret');
  assert.ok(!container.env.some((e) => e.name === 'ROLLOUT_DB'), 'the URI is not in the environment');
  // --db-file names a file of the Secret's volume.
  const dbFile = argValue('--db-file');
  const mount = container.volumeMounts.find((m) => dbFile?.startsWith(`${m.mountPath}/`));
  assert.ok(mount, `--db-file ${dbFile} is in a mounted volume`);
  const volume = pod.volumes.find((v) => v.name === mount.name);
  assert.equal(volume.secret?.secretName, secret.metadata.name);
  const file = dbFile.slice(mount.mountPath.length + 1);
  const item = (volume.secret.items ?? [{ key: file, path: file }]).find((i) => i.path === file);
  assert.ok(item && secretKeys.has(item.key), `the Secret has the key of ${file}`);
  for (const [key, value] of Object.entries(secret.stringData)) {
    assert.match(value, /CHANGE-ME/, `secret.example.yaml: ${key} is a placeholder`);
  }
});

test("replica id from the pod's name; the image's user, volume and resources", () => {
  const replica = container.env.find((e) => e.name === 'ROLLOUT_REPLICA_ID');
  assert.equal(replica?.valueFrom?.fieldRef?.fieldPath, 'metadata.name');
  assert.equal(image.user, image.userName, 'USER is the user useradd makes');
  assert.equal(pod.securityContext.runAsNonRoot, true);
  assert.ok(image.uid > 0, 'the Dockerfile fixes a non-root uid');
  assert.equal(pod.securityContext.runAsUser, image.uid);
  assert.equal(pod.securityContext.runAsGroup, image.gid);
  for (const v of image.volumes) {
    assert.ok(container.volumeMounts.some((m) => m.mountPath === v), `mounts the image's volume ${v}`);
  }
  for (const kind of ['requests', 'limits']) {
    assert.ok(container.resources[kind]?.cpu && container.resources[kind]?.memory, kind);
  }
});

test('probes: readiness on /api/health, liveness on a route that does not need the database', () => {
  assert.equal(container.readinessProbe.httpGet.path, '/api/health');
  assert.notEqual(container.livenessProbe.httpGet.path, '/api/health',
    'a liveness probe on /api/health would restart every replica while the database is down');
  for (const kind of ['readinessProbe', 'livenessProbe', 'startupProbe']) {
    assert.equal(containerPort(container[kind].httpGet.port), image.port, kind);
  }
});

test('rollout-server starts with the container spec and answers every probe as the kubelet asks', async () => {
  const env = Object.fromEntries(container.env.map((e) => {
    if (e.valueFrom?.fieldRef) {
      assert.equal(e.valueFrom.fieldRef.fieldPath, 'metadata.name', `${e.name}: which field`);
      return [e.name, podName];
    }
    if (e.valueFrom?.secretKeyRef) return [e.name, token];
    return [e.name, e.value];
  }));
  const running = await startLikeContainer({
    args: container.args, env, files: { [argValue('--db-file')]: 'DATABASE' },
  });
  try {
    for (const kind of ['readinessProbe', 'livenessProbe', 'startupProbe']) {
      const probe = container[kind].httpGet;
      const headers = Object.fromEntries((probe.httpHeaders ?? []).map((h) => [h.name, h.value]));
      const answer = await request(running.port, { path: probe.path, headers: { Host: podHost, ...headers } });
      assert.equal(answer.status, 200, `${kind} ${probe.path}: ${answer.text}`);
    }
    const health = JSON.parse((await request(running.port, { path: '/api/health' })).text);
    assert.equal(health.replica, podName);
    // Through the Service, by its name: the viewer, and the token in force for changes.
    const host = `${service.metadata.name}:${service.spec.ports[0].port}`;
    const viewer = await request(running.port, { path: '/', headers: { Host: host } });
    assert.equal(viewer.status, 200, `GET / with Host ${host}: ${viewer.text}`);
    const unauthorized = await request(running.port, {
      method: 'POST', path: '/api/runs', headers: { Host: host, 'Content-Type': 'application/json' }, body: '{}',
    });
    assert.equal(unauthorized.status, 401, 'the token is in force');
    const foreign = await request(running.port, { path: '/api/health', headers: { Host: 'other.example' } });
    assert.equal(foreign.status, 421, 'names not listed are refused');
  } finally {
    await running.stop();
  }
});

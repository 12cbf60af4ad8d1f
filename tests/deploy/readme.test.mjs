// README.md's "Running on many machines" against rollout-server and the files it describes: the
// options and variables it names exist, its links lead to headings, its files exist.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { repo, serverHelp } from './support.mjs';

const help = serverHelp();
const readme = fs.readFileSync(path.join(repo, 'README.md'), 'utf8');
const section = (readme.split(/^## Running on many machines$/m)[1] ?? '').split(/^## /m)[0];
// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
const anchors = new Set([...readme.matchAll(/^#+ (.*)$/gm)].map((m) =>
  m[1].toLowerCase().replace(/[^a-z0-9 -]/g, '').replace(/ /g, '-')));

test('the section exists and its links lead to headings of the README', () => {
  assert.ok(section.length > 500, 'README.md has a section "Running on many machines"');
  const links = [...section.matchAll(/\]\(#([^)]+)\)/g)].map((m) => m[1]);
  assert.ok(links.includes('postgresql'), 'it links to the PostgreSQL section');
  for (const link of links) assert.ok(anchors.has(link), `#${link}`);
});

test("every ROLLOUT_ variable and the table's options are rollout-server's", () => {
  for (const [name] of section.matchAll(/ROLLOUT_[A-Z0-9_]+/g)) {
    assert.ok(help.envs.has(name), `rollout-server reads no ${name}`);
  }
  const rows = section.split('\n').filter((l) => l.startsWith('| `--'));
  assert.ok(rows.length >= 4, 'the table of options');
  for (const row of rows) {
    for (const [option] of row.split('|')[1].matchAll(/--[a-z0-9-]+/g)) {
      assert.ok(help.options.has(option), `rollout-server has no option ${option}`);
    }
  }
});

test('the files it names exist', () => {
  for (const [file] of section.matchAll(/deploy\/[\w./-]*\w/g)) {
    assert.ok(fs.existsSync(path.join(repo, file)) || file === 'deploy/.env', file);
  }
});

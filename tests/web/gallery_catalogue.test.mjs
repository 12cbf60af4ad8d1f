// The gallery catalogue's fields without a server (the names each scenario has are checked by
// tests/gallery against the real server): what the Gallery page and the CI test both rely on.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { catalogueProblems } from '../gallery/catalogue_shape.mjs';

const catalogue = JSON.parse(fs.readFileSync(new URL('../../api/figures.json', import.meta.url), 'utf8'));

test('api/figures.json is well formed: ids, papers, one request, plots, checks', () => {
  assert.deepEqual(catalogueProblems(catalogue, null), []);
});

test('the catalogue covers every figure group of issue 12', () => {
  const figures = catalogue.figures.map((e) => `${e.paper} ${e.figures}`);
  for (const f of ['ball_plate Figs. 4-6', 'ball_plate Figs. 8-14', 'ball_plate Figs. 18-27', 'ball_plate Figs. 28-33',
    'tbg Fig. 2', 'tbg Fig. 3', 'tbg Fig. 9', 'tbg Figs. 12-13', 'tbg Figs. 14-15', 'tbg Fig. 18', 'tbg Fig. 19', 'tbg Fig. 17 (comparison)']) {
    assert.ok(figures.includes(f), `an entry for ${f}`);
  }
  assert.ok(catalogue.figures.some((e) => e.figures === 'none (ours)' && /robustness/.test(e.id)));
  assert.ok(catalogue.figures.some((e) => /radius/.test(e.id) && e.run));
});

test('the shape check finds a malformed entry', () => {
  const broken = structuredClone(catalogue);
  broken.figures.push({ ...broken.figures[0], checks: [{ text: 't', of: 'x', lt: 1, eq: 2 }], paper: 'other' });
  const problems = catalogueProblems(broken, null).join('\n');
  assert.match(problems, /duplicate id/);
  assert.match(problems, /paper must be/);
  assert.match(problems, /checks\[0\]/);
});

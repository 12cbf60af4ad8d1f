// Viewer benchmark, paired (not a test; BENCHMARKS.md, "Viewer"): this tree's viewer against
// another tree's (e.g. main's, exported with `git archive`), each served by its own server from the
// same binary, opened in one browser, one open of each in turn (the order swapped every round), so
// both see the same load on a shared machine.
//   node tests/e2e/bench_viewer_pair.mjs PATH/TO/rollout-server OTHER_TREE [scenario] [rounds]
// Prints click-to-plotted (ms, as bench_viewer.mjs measures it: from setting the page's hash to
// the run until the summary is ready and two animation frames have passed) of every open, after
// one uncounted first open each, their medians, and the median of the paired differences.
import path from 'node:path';
import { startServer, launchBrowser, until } from './harness.mjs';

const binary = path.resolve(process.argv[2] || process.env.ROLLOUT_SERVER);
const otherTree = path.resolve(process.argv[3]);
const scenario = process.argv[4] || 'unicycle.straight';
const rounds = Number(process.argv[5] || 15);
const { startServer: startOther } = await import(path.join(otherTree, 'tests/e2e/harness.mjs'));

const servers = { other: await startOther(binary), this: await startServer(binary) };
const browser = await launchBrowser();
try {
  const pages = {};
  for (const [k, s] of Object.entries(servers)) {
    const res = await fetch(`${s.base}/api/runs`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ scenario, params: { duration: 30, output_dt: 0.001 } }) });
    const { id } = await res.json();
    await until(async () => ['succeeded', 'failed', 'cancelled'].includes((await (await fetch(`${s.base}/api/runs/${id}`)).json()).status), { timeout: 120000, message: 'batch run done' });
    const page = await browser.context.newPage();
    await page.goto(`${s.base}/#/new`);
    await page.waitForSelector('.param-row');
    pages[k] = { page, id };
  }
  const open = async ({ page, id }) => {
    await page.bringToFront();
    await page.evaluate(() => { location.hash = '#/new'; });
    await page.waitForSelector('.param-row');
    return page.evaluate((rid) => new Promise((resolve) => {
      const t0 = performance.now();
      location.hash = `#/runs/${rid}`;
      const poll = () => {
        if (document.querySelector('[data-testid=summary][data-ready=true]')) requestAnimationFrame(() => requestAnimationFrame(() => resolve(performance.now() - t0)));
        else setTimeout(poll, 2);
      };
      poll();
    }), id);
  };
  const first = { other: Math.round(await open(pages.other)), this: Math.round(await open(pages.this)) };
  const runs = { other: [], this: [] };
  for (let i = 0; i < rounds; i++) {
    for (const k of i % 2 ? ['this', 'other'] : ['other', 'this']) runs[k].push(Math.round(await open(pages[k])));
  }
  const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
  const diffs = runs.other.map((v, i) => v - runs.this[i]);
  console.log(JSON.stringify({
    scenario, other_tree: otherTree, first_open: first,
    click_to_plotted_median: { other: median(runs.other), this: median(runs.this) },
    paired_other_minus_this_median: median(diffs), this_faster_in: `${diffs.filter((d) => d > 0).length} of ${rounds}`, runs,
  }, null, 1));
} finally {
  await browser.close();
  await servers.other.stop();
  await servers.this.stop();
}

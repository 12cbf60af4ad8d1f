// uPlot charts kept between pages. A new chart builds its DOM (axes, legend, cursor) and a canvas
// whose first draw allocates its backing store; on a software rasterizer that allocation and the
// canvas's first hand-over to the compositor cost more than drawing the plot (BENCHMARKS.md,
// Viewer). A run page that opens after another one of the same system shows the same plots, so the
// charts a page leaves are kept, detached, and the next page with a plot of the same layout (key)
// takes one and gives it new data.

// How many charts are kept: a run page has up to ~8 plots; a kept chart holds ~1 MB of canvas.
const KEPT_MAX = 12;

const kept = [];   // [{key, plot}], oldest first

// A kept plot whose key is `key` (taken out of the pool), or null.
export function takePlot(key) {
  const i = kept.findIndex((k) => k.key === key);
  if (i < 0) return null;
  return kept.splice(i, 1)[0].plot;
}

// Keeps plot (its `u` is the chart, its `box` the element holding it, already detached) for a
// later takePlot(key); the oldest kept chart is destroyed when the pool is full.
export function keepPlot(key, plot) {
  kept.push({ key, plot });
  while (kept.length > KEPT_MAX) kept.shift().plot.u.destroy();
}

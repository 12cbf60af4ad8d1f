// User Timing entries for the viewer benchmark (tests/e2e/bench_viewer.mjs), recorded only when
// it sets globalThis.__rolloutPerf, so a long live session does not fill the timeline.
export function measure(name, start) {
  if (globalThis.__rolloutPerf) performance.measure(name, { start, end: performance.now() });
}

// uPlot draws in a microtask queued by setData/redraw; a microtask queued after it ends the
// measure once those draws are done, so the figure includes the plots.
export function measureWithPlots(name, start) {
  if (globalThis.__rolloutPerf) queueMicrotask(() => measure(name, start));
}

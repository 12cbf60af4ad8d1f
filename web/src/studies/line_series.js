// The line of a one-axis study: a summary figure against the varied value, the median over the
// members at each value (noise seeds) with their min and max as a band. Pure.
import { axisLevels, levelIndex } from './study_axes.js';
import { quantile } from './stats.js';

// {levels, x, median, min, max, n}: one entry per level of the axis; a level whose members have
// no finite value gets null (uPlot leaves a gap).
export function lineSeries(rows, axis, figure) {
  const levels = axisLevels(rows, axis);
  const at = levelIndex(rows, axis, levels);
  const groups = levels.map(() => []);
  rows.forEach((r, k) => {
    const v = r[figure];
    if (at[k] >= 0 && typeof v === 'number' && Number.isFinite(v)) groups[at[k]].push(v);
  });
  const out = { levels, x: levels.map((l) => l.value), median: [], min: [], max: [], n: [] };
  for (const g of groups) {
    const s = Float64Array.from(g).sort();
    out.n.push(s.length);
    out.median.push(s.length ? quantile(s, 0.5) : null);
    out.min.push(s.length ? s[0] : null);
    out.max.push(s.length ? s[s.length - 1] : null);
  }
  return out;
}

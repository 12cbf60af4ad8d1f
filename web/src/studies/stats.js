// The distribution views of a study (random samples, noise seeds): the finite values of one
// summary figure over the members, equal-width histogram bins and the empirical CDF. Pure.

// The finite values of column `name` over rows, sorted ascending (failed members carry none).
export function finiteSorted(rows, name) {
  const out = [];
  for (const r of rows) {
    const v = r[name];
    if (typeof v === 'number' && Number.isFinite(v)) out.push(v);
  }
  return Float64Array.from(out).sort();
}

// Sturges' rule, k = ceil(log2 n) + 1, capped: enough bins to show a shape for a few hundred
// members without leaving most bins empty for a handful.
export function binCount(n, max = 40) {
  if (n <= 1) return 1;
  return Math.min(max, Math.ceil(Math.log2(n)) + 1);
}

// Equal-width bins over [min, max] of sorted values: {edges (k + 1), counts (k)}. Bin j holds
// edges[j] <= v < edges[j + 1]; the last bin also holds max. Equal values get one bin of width 1
// centred on them, so the bar is visible.
export function histogram(sorted, bins = binCount(sorted.length)) {
  const n = sorted.length;
  if (!n) return { edges: [], counts: [] };
  let lo = sorted[0];
  let hi = sorted[n - 1];
  if (lo === hi) {
    lo -= 0.5;
    hi += 0.5;
    bins = 1;
  }
  const width = (hi - lo) / bins;
  const edges = Array.from({ length: bins + 1 }, (_, j) => (j === bins ? hi : lo + j * width));
  const counts = new Array(bins).fill(0);
  for (let k = 0; k < n; k++) {
    const j = Math.min(bins - 1, Math.floor((sorted[k] - lo) / width));
    counts[j]++;
  }
  return { edges, counts };
}

// The empirical CDF F(x) = #{v <= x} / n of sorted values, at each distinct value: {x, p}.
// Drawn as a step that rises at each x (ties rise once, by their multiplicity).
export function ecdf(sorted) {
  const n = sorted.length;
  const x = [];
  const p = [];
  for (let k = 0; k < n; k++) {
    if (k + 1 < n && sorted[k + 1] === sorted[k]) continue;
    x.push(sorted[k]);
    p.push((k + 1) / n);
  }
  return { x, p };
}

// Linear-interpolated quantile (the "type 7" definition: position q (n - 1)) of sorted values.
export function quantile(sorted, q) {
  const n = sorted.length;
  if (!n) return NaN;
  const pos = q * (n - 1);
  const i = Math.floor(pos);
  const f = pos - i;
  return i + 1 < n ? sorted[i] + f * (sorted[i + 1] - sorted[i]) : sorted[i];
}

// Colour for a number: the sequential scale of the heat map and the overlay (viridis, which
// stays ordered in lightness and readable to colour-blind eyes), its legend ticks, and a grey for
// a member without a value (failed, or a figure it does not have). Pure.

// viridis at t = 0, 1/8, ..., 1 (matplotlib's table); linear in sRGB between the stops.
const STOPS = ['#440154', '#482878', '#3e4989', '#31688e', '#26828e', '#1f9e89', '#35b779', '#6ece58', '#fde725']
  .map((hex) => [1, 3, 5].map((k) => parseInt(hex.slice(k, k + 2), 16)));

export const NO_VALUE = '#adb5bd';

// t in [0, 1] (clamped) -> "rgb(r, g, b)".
export function viridis(t) {
  const u = Math.min(1, Math.max(0, t)) * (STOPS.length - 1);
  const i = Math.min(STOPS.length - 2, Math.floor(u));
  const f = u - i;
  const [a, b] = [STOPS[i], STOPS[i + 1]];
  const c = [0, 1, 2].map((k) => Math.round(a[k] + f * (b[k] - a[k])));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

// A scale over [min, max]; log spaces colours by log10 (all values must then be > 0).
// color(v) is NO_VALUE for a non-finite v; a constant (min = max) maps to the middle colour.
export function colorScale(min, max, { log = false } = {}) {
  const f = log ? Math.log10 : (v) => v;
  const a = f(min);
  const b = f(max);
  const t = (v) => (b === a ? 0.5 : (f(v) - a) / (b - a));
  return {
    min, max, log, t,
    color: (v) => (typeof v === 'number' && Number.isFinite(v) && (!log || v > 0) ? viridis(t(v)) : NO_VALUE),
  };
}

// The smallest [min, max] over the finite values of a list (null when there is none).
export function extent(values) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (typeof v !== 'number' || !Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return lo <= hi ? [lo, hi] : null;
}

// Round tick values in [min, max], about `target` of them, at a step of 1, 2 or 5 x 10^k.
export function niceTicks(min, max, target = 5) {
  if (!(Number.isFinite(min) && Number.isFinite(max))) return [];
  if (min === max) return [min];
  const raw = (max - min) / target;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw * (1 - 1e-9));
  // decimals of the step, so 3 x 0.1 prints as 0.3
  const digits = Math.max(0, -Math.floor(Math.log10(step)));
  const out = [];
  const first = Math.ceil(min / step - 1e-9);
  for (let k = first; k * step <= max + step * 1e-9; k++) out.push(Number((k * step).toFixed(digits)));
  return out;
}

// Min/max-preserving decimation for display (never for downloads): each bucket of consecutive
// samples becomes two points, at the bucket's first and last time, carrying the bucket's extreme
// values in the order they occurred. Peaks, spikes and disturbance jumps therefore stay visible
// however far a 30 s, 1 kHz run is zoomed out. Pure: no DOM.

// columns: [x, y1, y2, ...], each an array or typed array of the same length; x non-decreasing.
// maxPoints: the most points to return per column (>= 4). Optional range [start, end) of indices.
// Returns new plain arrays [x, y1, ...]; non-finite values are skipped, a bucket with no finite
// value gives null (a gap in uPlot).
export function decimateMinMax(columns, maxPoints, start = 0, end = undefined) {
  const x = columns[0];
  const stop = end === undefined ? x.length : Math.min(end, x.length);
  const n = Math.max(0, stop - start);
  if (n <= maxPoints) {
    return columns.map((c) => Array.from(sliceOf(c, start, stop), finiteOrNull));
  }
  const buckets = Math.max(2, Math.floor(maxPoints / 2));
  const out = columns.map(() => new Array(buckets * 2));
  for (let b = 0; b < buckets; b++) {
    const i0 = start + Math.floor((b * n) / buckets);
    const i1 = start + Math.floor(((b + 1) * n) / buckets);  // exclusive, > i0 since n > buckets
    out[0][2 * b] = x[i0];
    out[0][2 * b + 1] = x[i1 - 1];
    for (let c = 1; c < columns.length; c++) {
      const y = columns[c];
      let iMin = -1;
      let iMax = -1;
      for (let i = i0; i < i1; i++) {
        const v = y[i];
        if (v === null || !Number.isFinite(v)) continue;
        if (iMin < 0 || v < y[iMin]) iMin = i;
        if (iMax < 0 || v > y[iMax]) iMax = i;
      }
      if (iMin < 0) {
        out[c][2 * b] = null;
        out[c][2 * b + 1] = null;
      } else {
        const first = Math.min(iMin, iMax);
        const second = Math.max(iMin, iMax);
        out[c][2 * b] = y[first];
        out[c][2 * b + 1] = y[second];
      }
    }
  }
  return out;
}

// Every k-th index of [start, end) plus the last one, so a drawn path ends at the current sample.
// Used for 2-D trajectories, where min/max per axis has no meaning.
export function strideIndices(start, end, maxPoints) {
  const n = end - start;
  if (n <= 0) return [];
  const k = Math.max(1, Math.ceil(n / Math.max(2, maxPoints)));
  const idx = [];
  for (let i = start; i < end; i += k) idx.push(i);
  if (idx[idx.length - 1] !== end - 1) idx.push(end - 1);
  return idx;
}

function sliceOf(c, a, b) {
  return typeof c.subarray === 'function' ? c.subarray(a, b) : c.slice(a, b);
}

function finiteOrNull(v) {
  return v === null || v === undefined || !Number.isFinite(v) ? null : v;
}

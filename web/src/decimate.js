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

// Min/max decimation over fixed time buckets, kept up to date as rows arrive. Bucket k holds the
// rows with floor((t - t0) / w) = k, where t0 is the first row's time and w = width * 2^j; j is the
// smallest that leaves at most maxBuckets non-empty buckets. When a new row would make one bucket
// too many, neighbouring buckets merge pairwise (2k and 2k+1 into k) and w doubles: the grid of w is
// a refinement of the grid of 2w, and (t - t0) / (2w) is (t - t0) / w halved exactly in binary
// floating point, so a merged bucket holds exactly the rows a bucket of width 2w would. Each bucket
// keeps row indices (first, last, and per column the first row of the minimum and of the maximum),
// so appending costs O(new rows), a merge O(buckets), and the output O(buckets): a live plot never
// re-reads the rows it has seen. update() followed by output() equals decimateTimeBuckets() of the
// same rows (tests/web/decimate.test.mjs).
export class TimeBucketDecimator {
  // nColumns: the y columns (x excluded). width: the finest bucket width in the x unit (> 0).
  constructor(nColumns, { width, maxBuckets }) {
    if (!(width > 0) || !Number.isFinite(width)) throw new RangeError(`width must be a positive number, got ${width}`);
    if (!(maxBuckets >= 1)) throw new RangeError(`maxBuckets must be >= 1, got ${maxBuckets}`);
    this.nColumns = nColumns;
    this.width = width;
    this.maxBuckets = Math.floor(maxBuckets);
    this.t0 = null;
    this.rows = 0;             // rows consumed
    this.rowsVisited = 0;      // rows read by update(), for the constant-cost test
    this.count = 0;            // buckets in use
    const cap = this.maxBuckets + 1;
    this.key = new Float64Array(cap);   // bucket number k at the current width
    this.first = new Int32Array(cap);
    this.last = new Int32Array(cap);
    this.iMin = Array.from({ length: nColumns }, () => new Int32Array(cap));
    this.iMax = Array.from({ length: nColumns }, () => new Int32Array(cap));
  }

  // columns: [x, y1, ...] (the same arrays or newer, longer views of them); x non-decreasing.
  // Reads only the rows after the ones already consumed.
  update(columns) {
    const x = columns[0];
    const n = x.length;
    if (n <= this.rows) return;
    if (this.t0 === null) this.t0 = x[0];
    for (let i = this.rows; i < n; i++) {
      const k = Math.floor((x[i] - this.t0) / this.width);
      let b = this.count - 1;
      if (b < 0 || this.key[b] !== k) {
        if (this.count === this.maxBuckets) {
          this.mergePairs(columns);
          i--;          // the row is placed again at the doubled width
          continue;
        }
        b = this.count++;
        this.key[b] = k;
        this.first[b] = i;
        for (let c = 0; c < this.nColumns; c++) {
          this.iMin[c][b] = -1;
          this.iMax[c][b] = -1;
        }
      }
      this.last[b] = i;
      for (let c = 0; c < this.nColumns; c++) {
        const y = columns[c + 1];
        const v = y[i];
        if (v === null || !Number.isFinite(v)) continue;
        const lo = this.iMin[c][b];
        const hi = this.iMax[c][b];
        if (lo < 0 || v < y[lo]) this.iMin[c][b] = i;
        if (hi < 0 || v > y[hi]) this.iMax[c][b] = i;
      }
    }
    this.rowsVisited += n - this.rows;
    this.rows = n;
  }

  // Doubles the width: bucket k becomes k >> 1; two neighbours that land together merge, the
  // earlier one winning ties (as a single pass over their rows would).
  mergePairs(columns) {
    this.width *= 2;
    let out = -1;
    for (let b = 0; b < this.count; b++) {
      const k = Math.floor(this.key[b] / 2);
      if (out >= 0 && this.key[out] === k) {
        this.last[out] = this.last[b];
        for (let c = 0; c < this.nColumns; c++) {
          const y = columns[c + 1];
          const lo = this.iMin[c][b];
          const hi = this.iMax[c][b];
          if (lo >= 0 && (this.iMin[c][out] < 0 || y[lo] < y[this.iMin[c][out]])) this.iMin[c][out] = lo;
          if (hi >= 0 && (this.iMax[c][out] < 0 || y[hi] > y[this.iMax[c][out]])) this.iMax[c][out] = hi;
        }
      } else {
        out++;
        this.key[out] = k;
        this.first[out] = this.first[b];
        this.last[out] = this.last[b];
        for (let c = 0; c < this.nColumns; c++) {
          this.iMin[c][out] = this.iMin[c][b];
          this.iMax[c][out] = this.iMax[c][b];
        }
      }
    }
    this.count = out + 1;
  }

  // uPlot data [x, y1, ...] of the rows consumed so far (see bucketsToColumns). pick: which y
  // columns (indices from 0), all when omitted. The buckets depend on x alone, so the columns
  // picked are decimated exactly as a decimator of only those would decimate them.
  output(columns, pick = null) {
    if (!pick) return bucketsToColumns(columns, this.count, this.first, this.last, this.iMin, this.iMax);
    return bucketsToColumns([columns[0], ...pick.map((c) => columns[c + 1])], this.count, this.first, this.last, pick.map((c) => this.iMin[c]), pick.map((c) => this.iMax[c]));
  }
}

// The same buckets as TimeBucketDecimator, computed from all rows in one pass (the reference the
// incremental one is tested against, and the form for data that do not grow).
export function decimateTimeBuckets(columns, { width, maxBuckets }) {
  const x = columns[0];
  const n = x.length;
  const nc = columns.length - 1;
  if (n === 0) return columns.map(() => []);
  const t0 = x[0];
  let w = width;
  const distinct = (wd) => {
    let m = 0;
    let prev = NaN;
    for (let i = 0; i < n; i++) {
      const k = Math.floor((x[i] - t0) / wd);
      if (k !== prev) { m++; prev = k; }
    }
    return m;
  };
  while (distinct(w) > maxBuckets) w *= 2;
  const first = [];
  const last = [];
  const iMin = Array.from({ length: nc }, () => []);
  const iMax = Array.from({ length: nc }, () => []);
  let prev = NaN;
  for (let i = 0; i < n; i++) {
    const k = Math.floor((x[i] - t0) / w);
    if (k !== prev) {
      prev = k;
      first.push(i);
      last.push(i);
      for (let c = 0; c < nc; c++) { iMin[c].push(-1); iMax[c].push(-1); }
    }
    const b = first.length - 1;
    last[b] = i;
    for (let c = 0; c < nc; c++) {
      const y = columns[c + 1];
      const v = y[i];
      if (v === null || !Number.isFinite(v)) continue;
      if (iMin[c][b] < 0 || v < y[iMin[c][b]]) iMin[c][b] = i;
      if (iMax[c][b] < 0 || v > y[iMax[c][b]]) iMax[c][b] = i;
    }
  }
  return bucketsToColumns(columns, first.length, first, last, iMin, iMax);
}

// A bucket of one row is one point; a longer bucket is two, at its first and last time, carrying
// the column's minimum and maximum in the order they occurred (null where it has no finite value,
// a gap in uPlot), as decimateMinMax draws them.
function bucketsToColumns(columns, count, first, last, iMin, iMax) {
  const x = columns[0];
  let points = 0;
  for (let b = 0; b < count; b++) points += first[b] === last[b] ? 1 : 2;
  const out = columns.map(() => new Array(points));
  let p = 0;
  for (let b = 0; b < count; b++) {
    const single = first[b] === last[b];
    out[0][p] = x[first[b]];
    if (!single) out[0][p + 1] = x[last[b]];
    for (let c = 1; c < columns.length; c++) {
      const y = columns[c];
      const lo = iMin[c - 1][b];
      const hi = iMax[c - 1][b];
      if (lo < 0) {
        out[c][p] = null;
        if (!single) out[c][p + 1] = null;
      } else if (single) {
        out[c][p] = y[lo];
      } else {
        out[c][p] = y[Math.min(lo, hi)];
        out[c][p + 1] = y[Math.max(lo, hi)];
      }
    }
    p += single ? 1 : 2;
  }
  return out;
}

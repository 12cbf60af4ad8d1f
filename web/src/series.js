// A growable column store for a run's samples: channels[0] is "t", every row [t, c1, c2, ...].
// Live frames append into doubling Float64Arrays, so a 30 s, 1 kHz run costs a few copies, not
// 30 000 arrays. Pure: no DOM.

export class SeriesStore {
  constructor(channels) {
    this.channels = channels.map((c) => (typeof c === 'string' ? { name: c, unit: '', description: '' } : c));
    this.index = new Map(this.channels.map((c, i) => [c.name, i]));
    this.length = 0;
    this.capacity = 0;
    this.data = this.channels.map(() => new Float64Array(0));
  }

  static fromRows(channels, rows) {
    const s = new SeriesStore(channels);
    s.append(rows);
    return s;
  }

  static fromColumns(channels, columns) {
    const s = new SeriesStore(channels);
    const n = columns.length ? columns[0].length : 0;
    s.reserve(n);
    columns.forEach((col, c) => {
      for (let i = 0; i < n; i++) s.data[c][i] = col[i] === null ? NaN : col[i];
    });
    s.length = n;
    return s;
  }

  // Adopts Float64Arrays of equal length as the columns, without a copy (a decoded binary
  // response: NaN already stands for a non-finite value). A later append copies them into growable
  // arrays as it does for any store.
  static fromFloat64Columns(channels, columns) {
    const s = new SeriesStore(channels);
    const n = columns.length ? columns[0].length : 0;
    if (columns.length !== s.channels.length) throw new Error(`samples: ${columns.length} columns for ${s.channels.length} channels`);
    columns.forEach((col, c) => {
      if (!(col instanceof Float64Array) || col.length !== n) throw new Error(`samples: column ${s.channels[c].name} is not ${n} float64 values`);
    });
    s.data = columns;
    s.length = n;
    s.capacity = n;
    return s;
  }

  reserve(n) {
    if (n <= this.capacity) return;
    let cap = Math.max(1024, this.capacity);
    while (cap < n) cap *= 2;
    this.data = this.data.map((old) => {
      const next = new Float64Array(cap);
      next.set(old.subarray(0, this.length));
      return next;
    });
    this.capacity = cap;
  }

  // rows: arrays [t, ...] in channel order; null (a non-finite value on the wire) becomes NaN.
  append(rows) {
    this.reserve(this.length + rows.length);
    const m = this.channels.length;
    for (const row of rows) {
      const i = this.length++;
      for (let c = 0; c < m; c++) {
        const v = row[c];
        this.data[c][i] = v === null || v === undefined ? NaN : v;
      }
    }
  }

  has(name) {
    return this.index.has(name);
  }

  // A view (no copy) of one channel's samples, by name or index.
  column(nameOrIndex) {
    const c = typeof nameOrIndex === 'number' ? nameOrIndex : this.index.get(nameOrIndex);
    if (c === undefined) return null;
    return this.data[c].subarray(0, this.length);
  }

  value(name, i) {
    const c = this.index.get(name);
    return c === undefined || i < 0 || i >= this.length ? undefined : this.data[c][i];
  }

  get t() {
    return this.column(0);
  }

  get tEnd() {
    return this.length ? this.data[0][this.length - 1] : 0;
  }

  // The last sample index with t_i <= t (0 before the first, length-1 after the last).
  indexAtTime(t) {
    return indexAtTime(this.t, t);
  }
}

export function indexAtTime(ts, t) {
  if (ts.length === 0) return -1;
  if (t <= ts[0]) return 0;
  let lo = 0;
  let hi = ts.length - 1;
  if (t >= ts[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

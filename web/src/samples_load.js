// Loading a stored run's samples: the binary Arrow IPC stream (GET .../samples?format=arrow) for
// the viewer's plots and replay, JSON for what reads one value here and there. The Arrow form is a
// schema (one float64 field per channel, with its unit and description in the field metadata) and
// record batches whose value buffers are the columns' bytes: decoding is one copy of them, where
// the JSON form of a 25 001 x 23 run is 10 MB of text to parse. Pure but for fetch.
import { SeriesStore } from './series.js';

export const ARROW_MEDIA_TYPE = 'application/vnd.apache.arrow.stream';

// apache-arrow is 140 ES modules in the browser (index.html's import map): loaded on first use,
// once, not with the app's start.
let arrowModule = null;
export function loadArrow() {
  arrowModule ||= import('apache-arrow');
  return arrowModule;
}

// The unread bytes of a body, as the chunks it arrived in; read front to back.
class ByteQueue {
  constructor() {
    this.chunks = [];
    this.head = 0;   // read position in chunks[0]
    this.size = 0;   // unread bytes
  }

  push(chunk) {
    if (!chunk.byteLength) return;
    this.chunks.push(chunk);
    this.size += chunk.byteLength;
  }

  // Copies len bytes, starting `skip` bytes past the read position, into dst (a Uint8Array of
  // at least len bytes); consumes nothing.
  copyOut(skip, len, dst) {
    if (len === 0) return;
    let k = 0;
    let at = this.head + skip;
    while (at >= this.chunks[k].byteLength) at -= this.chunks[k++].byteLength;
    for (let done = 0; done < len; k++, at = 0) {
      const c = this.chunks[k];
      const n = Math.min(len - done, c.byteLength - at);
      dst.set(c.subarray(at, at + n), done);
      done += n;
    }
  }

  int32(skip) {
    const b = new Uint8Array(4);
    this.copyOut(skip, 4, b);
    return new DataView(b.buffer).getInt32(0, true);
  }

  // The next len bytes as one array (a view if they lie in one chunk, else a copy), consumed.
  take(len) {
    let out;
    if (len === 0) out = new Uint8Array(0);
    else if (this.head + len <= this.chunks[0].byteLength) out = this.chunks[0].subarray(this.head, this.head + len);
    else this.copyOut(0, len, (out = new Uint8Array(len)));
    this.skip(len);
    return out;
  }

  skip(len) {
    this.size -= len;
    this.head += len;
    while (this.chunks.length && this.head >= this.chunks[0].byteLength) this.head -= this.chunks.shift().byteLength;
  }
}

// An Arrow IPC stream of non-null float64 fields read into one Float64Array per field as its
// bytes arrive (push), without holding the whole body: each record batch, once its bytes are in,
// is copied from the received chunks straight to its rows of the columns. The body is therefore
// copied once, and mostly while the rest of it is still on its way, where joining it first and
// then joining the batches' column pieces touches every byte twice after the last one arrived
// (fresh memory is what costs here: a page fault per 4 KiB on first write). The messages'
// metadata (flatbuffers) are decoded by apache-arrow's Message. expectedRows: the rows the run's
// document counts, when known (a number or a function giving it or undefined): the columns are
// made that long at once rather than grown; a wrong count only costs a copy.
export class ArrowColumnsReader {
  constructor(Message, { expectedRows } = {}) {
    this.Message = Message;
    this.expectedRows = expectedRows;
    this.q = new ByteQueue();
    this.message = null;   // a message whose metadata is read and whose body is still arriving
    this.ended = false;    // the end-of-stream marker was read
    this.channels = null;
    this.columns = null;
    this.rows = 0;
    this.capacity = 0;
  }

  push(chunk) {
    if (this.ended) {
      if (chunk.byteLength) throw new Error('samples: bytes after the end of the Arrow stream');
      return;
    }
    this.q.push(chunk);
    const { q } = this;
    for (;;) {
      if (!this.message) {
        // a message: 0xFFFFFFFF and the metadata's length (before Arrow 0.15: the length alone),
        // the metadata, then its body; a length of 0 ends the stream
        if (q.size < 4) return;
        let prefix = 4;
        let metaLength = q.int32(0);
        if (metaLength === -1) {
          if (q.size < 8) return;
          metaLength = q.int32(4);
          prefix = 8;
        }
        if (metaLength < 0) throw new Error(`samples: an Arrow message of length ${metaLength}`);
        if (metaLength === 0) {
          q.skip(prefix);
          this.ended = true;
          if (q.size) throw new Error('samples: bytes after the end of the Arrow stream');
          return;
        }
        if (q.size < prefix + metaLength) return;
        q.skip(prefix);
        this.message = this.Message.decode(q.take(metaLength));
      }
      const m = this.message;
      if (q.size < m.bodyLength) return;
      if (m.isSchema()) this.schema(m.header());
      else if (m.isRecordBatch()) this.batch(m.header());
      else throw new Error(`samples: an Arrow message of type ${m.headerType}, not a schema or record batch`);
      q.skip(m.bodyLength);
      this.message = null;
    }
  }

  schema(schema) {
    if (this.channels) throw new Error('samples: a second Arrow schema');
    const fields = schema.fields;
    if (!fields.length) throw new Error('samples: the Arrow schema has no fields');
    for (const f of fields) {
      if (f.typeId !== 3 /* Type.Float */ || f.type.precision !== 2 /* Precision.DOUBLE */) throw new Error(`samples: field ${f.name} is ${f.type}, not float64`);
    }
    this.fields = fields;
    this.channels = fields.map((f) => {
      const meta = f.metadata || new Map();
      return { name: f.name, unit: meta.get('unit') || '', description: meta.get('description') || '' };
    });
    this.columns = fields.map(() => new Float64Array(0));
  }

  // A record batch's metadata; its body is the q's next bytes. A float64 field has one node and
  // two buffers, validity (empty without nulls) and values, at offsets into the body.
  batch(b) {
    if (!this.channels) throw new Error('samples: an Arrow record batch before the schema');
    if (b.compression) throw new Error('samples: compressed Arrow record batches are not read');
    const n = b.length;
    const nf = this.fields.length;
    if (b.nodes.length !== nf || b.buffers.length !== 2 * nf) throw new Error(`samples: a record batch of ${b.nodes.length} nodes and ${b.buffers.length} buffers for ${nf} float64 fields`);
    this.reserve(this.rows + n);
    for (let c = 0; c < nf; c++) {
      const node = b.nodes[c];
      const values = b.buffers[2 * c + 1];
      if (node.nullCount) throw new Error(`samples: field ${this.fields[c].name} has ${node.nullCount} null values`);
      if (node.length !== n || values.length < 8 * n) throw new Error(`samples: field ${this.fields[c].name} has ${values.length} bytes for ${n} rows`);
      const col = this.columns[c];
      this.q.copyOut(values.offset, 8 * n, new Uint8Array(col.buffer, col.byteOffset + 8 * this.rows, 8 * n));
    }
    this.rows += n;
  }

  reserve(rows) {
    if (rows <= this.capacity) return;
    const hint = typeof this.expectedRows === 'function' ? this.expectedRows() : this.expectedRows;
    const cap = Number.isInteger(hint) && hint >= rows ? hint : Math.max(rows, 2 * this.capacity);
    this.columns = this.columns.map((old) => {
      const next = new Float64Array(cap);
      next.set(old.subarray(0, this.rows));
      return next;
    });
    this.capacity = cap;
  }

  // The column store of the rows read; throws if the stream stopped inside a message.
  finish() {
    if (this.message || this.q.size) throw new Error('samples: the Arrow stream ends inside a message');
    if (!this.channels) throw new Error('samples: the Arrow stream has no schema');
    return SeriesStore.fromFloat64Columns(this.channels, this.columns.map((c) => c.subarray(0, this.rows)));
  }
}

// A response's Arrow body read into the column store as it arrives (ArrowColumnsReader).
export async function readArrowSamples(res, { expectedRows } = {}) {
  const { Message } = await loadArrow();
  const reader = new ArrowColumnsReader(Message, { expectedRows });
  if (!res.body) {
    reader.push(new Uint8Array(await res.arrayBuffer()));
    return reader.finish();
  }
  const body = res.body.getReader();
  try {
    for (;;) {
      const { done, value } = await body.read();
      if (done) break;
      reader.push(value);
    }
  } catch (e) {
    body.cancel().catch(() => {});
    throw e;
  }
  return reader.finish();
}

// bytes: an ArrayBuffer or Uint8Array of an Arrow IPC stream.
export async function parseArrowSamples(bytes) {
  const { Message } = await loadArrow();
  const reader = new ArrowColumnsReader(Message);
  reader.push(bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes));
  return reader.finish();
}

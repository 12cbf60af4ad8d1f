// Loading a stored run's samples: the binary Arrow IPC stream (GET .../samples?format=arrow) for
// the viewer's plots and replay, JSON for what reads one value here and there. The Arrow form is a
// schema (one float64 field per channel, with its unit and description in the field metadata) and
// record batches whose value buffers are the columns' bytes: decoding is a copy of each column at
// most, where the JSON form of a 25 001 x 23 run is 10 MB of text to parse. Pure but for fetch.
import { SeriesStore } from './series.js';

export const ARROW_MEDIA_TYPE = 'application/vnd.apache.arrow.stream';

// apache-arrow is 140 ES modules in the browser (index.html's import map): loaded on first use,
// once, not with the app's start.
let arrowModule = null;
export function loadArrow() {
  arrowModule ||= import('apache-arrow');
  return arrowModule;
}

// An Arrow Table of float64 columns -> SeriesStore. A column in one record batch is a view of the
// response's bytes (no copy); one spread over several batches is joined into one Float64Array.
export function storeFromArrowTable(table) {
  const fields = table.schema.fields;
  if (!fields.length) throw new Error('samples: the Arrow schema has no fields');
  const channels = fields.map((f) => {
    const meta = f.metadata || new Map();
    return { name: f.name, unit: meta.get('unit') || '', description: meta.get('description') || '' };
  });
  const columns = fields.map((f, c) => {
    if (f.typeId !== 3 /* Type.Float */ || f.type.precision !== 2 /* Precision.DOUBLE */) {
      throw new Error(`samples: field ${f.name} is ${f.type}, not float64`);
    }
    const col = table.getChildAt(c);
    if (col.nullCount) throw new Error(`samples: field ${f.name} has ${col.nullCount} null values`);
    return col.toArray();
  });
  return SeriesStore.fromFloat64Columns(channels, columns);
}

// A response's body as one Uint8Array, read as a stream: Chromium hands over a body of a few MB
// read this way a few ms after its last byte, and 60-100 ms after it through arrayBuffer()
// (BENCHMARKS.md, Viewer). The chunks are joined with one copy into a fresh buffer, so the Arrow
// columns viewed in it are 8-byte aligned.
export async function readBytes(res) {
  if (!res.body) return new Uint8Array(await res.arrayBuffer());
  const chunks = [];
  let size = 0;
  const reader = res.body.getReader();
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    size += value.byteLength;
  }
  if (chunks.length === 1 && chunks[0].byteOffset % 8 === 0) return chunks[0];
  const bytes = new Uint8Array(size);
  let at = 0;
  for (const c of chunks) {
    bytes.set(c, at);
    at += c.byteLength;
  }
  return bytes;
}

// bytes: an ArrayBuffer or Uint8Array of an Arrow IPC stream.
export async function parseArrowSamples(bytes) {
  const { tableFromIPC } = await loadArrow();
  return storeFromArrowTable(tableFromIPC(bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes)));
}

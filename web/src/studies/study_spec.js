// The study form's model -> the POST /api/studies body, and the server's JSON pointers -> the
// form field they name. Like the run form, only what cannot be sent as the right JSON type is
// checked here; bounds, lengths, duplicates and the member cap are the server's (its messages
// name them). Pure.

// One value list as typed: "1, 2, 3" (numbers), "[0, 10, 1.57] [10, 0, 0]" (a vector parameter:
// one bracketed list per value), "exact, approx" (a parameter with choices).
// Returns {values} or {error, index} (index of the offending value).
export function parseValueList(spec, text) {
  const s = String(text ?? '').trim();
  if (s === '') return { error: 'give at least one value' };
  if (spec.type === 'array') {
    const vectors = [...s.matchAll(/\[([^[\]]*)\]/g)].map((m) => m[1]);
    if (!vectors.length || s.replace(/\[[^[\]]*\]/g, '').replace(/[\s,;]/g, '') !== '') {
      return { error: 'write each value as a bracketed list, e.g. [1, 2, 3] [4, 5, 6]' };
    }
    const values = [];
    for (const [k, inner] of vectors.entries()) {
      const parts = inner.split(/[\s,;]+/).filter(Boolean);
      const nums = parts.map(Number);
      const bad = nums.findIndex((v) => !Number.isFinite(v));
      if (!parts.length || bad >= 0) return { error: parts.length ? `"${parts[bad]}" is not a number` : 'an empty vector', index: k };
      values.push(nums);
    }
    return { values };
  }
  const parts = s.split(/[\s,;]+/).filter(Boolean);
  if (spec.type !== 'number' && spec.type !== 'integer') return { values: parts };
  const values = parts.map(Number);
  const bad = values.findIndex((v) => !Number.isFinite(v) || (spec.type === 'integer' && !Number.isInteger(v)));
  if (bad >= 0) return { error: `"${parts[bad]}" is not ${spec.type === 'integer' ? 'an integer' : 'a number'}`, index: bad };
  return { values };
}

function number(text) {
  const s = String(text ?? '').trim();
  const v = Number(s);
  return s === '' || !Number.isFinite(v) ? null : v;
}

// model: {scenario, params, kind: 'grid'|'zip'|'random', rows, samples, seed, seeds, keep, label}
// rows (grid, zip): {param, source: 'values'|'range', values, from, to, steps, log};
// rows (random): {param, dist: 'uniform'|'normal'|'loguniform', a, b}. Text fields are strings.
// specs: the scenario's parameters by name. Returns {body, errors: {pointer: [message]}}.
export function buildStudy(model, specs) {
  const errors = {};
  const fail = (pointer, message) => (errors[pointer] ||= []).push(message);
  const body = { scenario: model.scenario };
  if (model.params && Object.keys(model.params).length) body.params = model.params;
  const rows = model.rows || [];
  if (!rows.length) fail(`/vary/${model.kind}`, 'pick at least one parameter to vary');
  if (model.kind === 'random') {
    const dists = {};
    for (const r of rows) {
      const at = `/vary/random/dists/${r.param}`;
      const a = number(r.a);
      const b = number(r.b);
      if (a === null) fail(`${at}/${r.dist}/0`, 'must be a number');
      if (b === null) fail(`${at}/${r.dist}/1`, 'must be a number');
      dists[r.param] = { [r.dist]: [a, b] };
    }
    const samples = number(model.samples);
    const seed = number(model.seed);
    if (samples === null) fail('/vary/random/samples', 'must be a number');
    if (String(model.seed ?? '').trim() !== '' && seed === null) fail('/vary/random/seed', 'must be an integer');
    body.vary = { random: { samples, ...(seed !== null ? { seed } : {}), dists } };
  } else {
    body.vary = {
      [model.kind]: rows.map((r, i) => {
        const at = `/vary/${model.kind}/${i}`;
        if (r.source === 'range') {
          const range = { from: number(r.from), to: number(r.to), steps: number(r.steps), log: !!r.log };
          for (const k of ['from', 'to', 'steps']) if (range[k] === null) fail(`${at}/range/${k}`, 'must be a number');
          return { param: r.param, range };
        }
        const spec = specs.get(r.param) || { type: 'number' };
        const parsed = parseValueList(spec, r.values);
        if (parsed.error) fail(parsed.index === undefined ? `${at}/values` : `${at}/values/${parsed.index}`, parsed.error);
        return { param: r.param, values: parsed.values || [] };
      }),
    };
  }
  const seedsText = String(model.seeds ?? '').trim();
  if (seedsText !== '') {
    const k = number(seedsText);
    if (k === null) fail('/seeds', 'must be a number');
    else body.seeds = k;
  }
  if (model.keep) body.keep = model.keep;
  if (String(model.label ?? '').trim()) body.label = String(model.label).trim();
  return { body, errors };
}

// The field a pointer names among the form's slots (pointers themselves: "/vary/grid/0/values",
// "/seeds", "/params/t_f", ...): the longest slot that is the pointer or a parent of it. rest is
// what is below the slot ("3" for the fourth value). null when no slot holds it.
export function slotForPointer(pointer, slotKeys) {
  let best = null;
  for (const key of slotKeys) {
    if ((pointer === key || pointer.startsWith(`${key}/`)) && (!best || key.length > best.length)) best = key;
  }
  return best === null ? null : { key: best, rest: pointer.slice(best.length + 1) };
}

// The two numbers of each distribution, as the form labels them.
export const DIST_ARGS = { uniform: ['low', 'high'], loguniform: ['low', 'high'], normal: ['mean', 'std'] };

// The words put before a message from below its slot: "value 4", "value 4, element 2", "normal std".
export function restLabel(rest) {
  if (!rest) return '';
  const t = rest.split('/');
  if (/^\d+$/.test(t[0])) return `value ${Number(t[0]) + 1}${t[1] !== undefined ? `, element ${Number(t[1]) + 1}` : ''}`;
  const names = DIST_ARGS[t[0]];
  if (names && t.length === 2) return `${t[0]} ${names[Number(t[1])] ?? t[1]}`;
  return t.join(' ');
}

// Groups [{pointer, message}] by slot: {slotKey: [message]}; "" for those no slot holds.
export function errorsBySlot(fieldErrors, slotKeys) {
  const out = {};
  for (const { pointer, message } of fieldErrors) {
    const slot = slotForPointer(pointer, slotKeys);
    const key = slot ? slot.key : '';
    const label = slot ? restLabel(slot.rest) : pointer;
    (out[key] ||= []).push(label ? `${label}: ${message}` : message);
  }
  return out;
}

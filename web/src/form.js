// The run form generated from a scenario's parameter schema (GET /api/scenarios): one field per
// parameter with its unit, bounds, default and description; the server's problem+json errors
// shown beside the field their JSON pointer names. The parse/format helpers are pure; only
// renderParamForm touches the DOM.
import { fieldForPointer } from './api.js';

// Text shown in a field for a value of the schema ("1, 2, 3" for arrays).
export function formatValue(spec, value) {
  if (value === null || value === undefined) return '';
  if (spec.type === 'array') return Array.isArray(value) ? value.map((v) => String(v)).join(', ') : String(value);
  return String(value);
}

// Parses a field's text by the schema's type. Returns {value} or {error}. Range checks are the
// server's (its messages name the bounds); here only what cannot be sent as the right JSON type.
export function parseValue(spec, text) {
  const s = String(text ?? '').trim();
  switch (spec.type) {
    case 'number':
    case 'integer': {
      if (s === '') return { error: 'required' };
      const v = Number(s);
      if (!Number.isFinite(v)) return { error: 'must be a number' };
      if (spec.type === 'integer' && !Number.isInteger(v)) return { error: 'must be an integer' };
      return { value: v };
    }
    case 'array': {
      const inner = s.replace(/^\[/, '').replace(/\]$/, '').trim();
      if (inner === '') return { value: [] };
      const parts = inner.split(/[\s,;]+/).filter(Boolean);
      const vals = parts.map(Number);
      const bad = vals.findIndex((v) => !Number.isFinite(v));
      if (bad >= 0) return { error: `element ${bad + 1} ("${parts[bad]}") is not a number` };
      return { value: vals };
    }
    default:
      return { value: s };
  }
}

// "in (0, 100] s" from min/max/exclusive flags, unless the server already wrote it.
export function boundsText(spec) {
  if (spec.bounds) return spec.bounds;
  const hasMin = spec.min !== null && spec.min !== undefined;
  const hasMax = spec.max !== null && spec.max !== undefined;
  if (!hasMin && !hasMax) return '';
  const lo = hasMin ? `${spec.min_exclusive ? '(' : '['}${spec.min}` : '(-inf';
  const hi = hasMax ? `${spec.max}${spec.max_exclusive ? ')' : ']'}` : 'inf)';
  return `in ${lo}, ${hi}`;
}

// Does a value equal the default (so the request may leave it out)?
export function isDefault(spec, value) {
  const d = spec.default;
  if (Array.isArray(d) || Array.isArray(value)) {
    return Array.isArray(d) && Array.isArray(value) && d.length === value.length && d.every((x, i) => x === value[i]);
  }
  return d === value;
}

// Reads every field's text against the schema: {params, errors: {name: message}}. Only values
// that differ from their default are put in params (the run stores the fully resolved set).
export function collectParams(specs, texts) {
  const params = {};
  const errors = {};
  for (const spec of specs) {
    const r = parseValue(spec, texts[spec.name]);
    if (r.error) errors[spec.name] = r.error;
    else if (!isDefault(spec, r.value)) params[spec.name] = r.value;
  }
  return { params, errors };
}

// Groups problem+json errors by form field: {"params.rho_n": ["must be > 0"], "speed": [...]}.
// Errors without a field (the whole request) are listed under "".
export function errorsByField(fieldErrors) {
  const out = {};
  for (const { pointer, message } of fieldErrors) {
    const f = fieldForPointer(pointer) ?? '';
    const tokens = pointer.split('/');
    const elem = f.startsWith('params.') && tokens.length > 3 ? `element ${Number(tokens[3]) + 1}: ` : '';
    (out[f] ||= []).push(elem + message);
  }
  return out;
}

// ---- DOM ----
function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c) e.append(c);
  return e;
}

// Builds one labelled field per parameter inside `container`. Returns
// {read() -> {params, errors}, showErrors({field: [msg]}), clear(), reset()}.
export function renderParamForm(container, scenario) {
  container.replaceChildren();
  const inputs = new Map();
  const errorSlots = new Map();
  for (const spec of scenario.params || []) {
    const id = `param-${spec.name}`;
    const unit = spec.unit && spec.unit !== '1' ? spec.unit : spec.unit === '1' ? '(dimensionless)' : '';
    const label = el('label', { for: id, class: 'param-name' }, el('code', { text: spec.name }));
    let input;
    if (spec.choices && spec.choices.length) {
      input = el('select', { id, name: spec.name });
      for (const c of spec.choices) input.append(el('option', { value: c, text: c, selected: c === spec.default }));
    } else {
      input = el('input', {
        id, name: spec.name, type: 'text', autocomplete: 'off', spellcheck: 'false',
        inputmode: spec.type === 'array' ? 'text' : 'decimal',
        value: formatValue(spec, spec.default),
      });
    }
    const descId = `${id}-desc`;
    const errId = `${id}-error`;
    input.setAttribute('aria-describedby', `${descId} ${errId}`);
    const bounds = boundsText(spec);
    const lengthNote = spec.type === 'array' && spec.min_length !== undefined
      ? ` length ${spec.min_length === spec.max_length ? spec.min_length : `${spec.min_length}..${spec.max_length}`}` : '';
    const meta = [spec.unit === '1' ? unit : '', bounds, lengthNote.trim(), `default ${formatValue(spec, spec.default)}`].filter(Boolean).join(' · ');
    const desc = el('div', { id: descId, class: 'param-desc' }, el('span', { class: 'param-meta', text: meta }), spec.description ? el('span', { text: ` — ${spec.description}` }) : null);
    const err = el('div', { id: errId, class: 'field-error', role: 'alert', 'data-field': `params.${spec.name}` });
    const row = el('div', { class: 'param-row', 'data-param': spec.name }, label, el('div', { class: 'param-input' }, input, unit && spec.unit !== '1' ? el('span', { class: 'unit', text: spec.unit }) : null), desc, err);
    container.append(row);
    inputs.set(spec.name, { spec, input, row });
    errorSlots.set(`params.${spec.name}`, { err, input, row });
  }
  return {
    read() {
      const texts = {};
      for (const [name, { input }] of inputs) texts[name] = input.value;
      return collectParams(scenario.params || [], texts);
    },
    errorSlots,
    reset() {
      for (const { spec, input } of inputs.values()) input.value = formatValue(spec, spec.default);
    },
    setValues(values) {
      for (const [name, v] of Object.entries(values || {})) {
        const f = inputs.get(name);
        if (f) f.input.value = formatValue(f.spec, v);
      }
    },
  };
}

// Shows field errors in their slots (a Map field -> {err, input}); returns the messages that had
// no slot, for a banner. Focuses the first offending field.
export function showFieldErrors(slots, byField) {
  for (const { err, input, row } of slots.values()) {
    err.textContent = '';
    input.removeAttribute('aria-invalid');
    row && row.classList.remove('invalid');
  }
  const unplaced = [];
  let first = null;
  for (const [field, messages] of Object.entries(byField)) {
    const slot = slots.get(field);
    if (!slot) {
      unplaced.push(...messages.map((m) => (field ? `${field}: ${m}` : m)));
      continue;
    }
    slot.err.textContent = messages.join('; ');
    slot.input.setAttribute('aria-invalid', 'true');
    slot.row && slot.row.classList.add('invalid');
    first ||= slot.input;
  }
  if (first) first.focus();
  return unplaced;
}

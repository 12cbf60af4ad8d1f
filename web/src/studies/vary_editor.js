// The "what to vary" part of the study form: a grid, zipped lists or random samples; one row per
// varied parameter (a list of values or, in a grid, a range; or a distribution), each input with
// its own error slot keyed by the JSON pointer the server uses for it (study_spec.js).
import { h, fill } from '../dom.js';
import { DIST_ARGS } from './study_spec.js';

const KINDS = [
  ['grid', 'Grid (every combination)'],
  ['zip', 'Zip (lists varied together)'],
  ['random', 'Random samples'],
];

const isNumeric = (spec) => spec.type === 'number' || spec.type === 'integer';

function newRow(kind, spec) {
  if (kind === 'random') return { param: spec.name, dist: 'uniform', a: String(spec.min ?? 0), b: String(spec.max ?? 1) };
  return { param: spec.name, source: 'values', values: String(spec.default ?? ''), from: '', to: '', steps: '5', log: false };
}

export class VaryEditor {
  constructor(scenario, onChange) {
    this.specs = new Map((scenario.params || []).map((p) => [p.name, p]));
    this.onChange = onChange;
    this.kind = 'grid';
    this.rows = [];
    this.samples = '100';
    this.seed = '';
    this.el = h('fieldset', { class: 'vary-editor' }, h('legend', { text: 'Vary' }));
    this.build();
  }

  candidates() {
    const all = [...this.specs.values()];
    return this.kind === 'random' ? all.filter(isNumeric) : all;
  }

  model() {
    return { kind: this.kind, rows: this.rows.map((r) => ({ ...r })), samples: this.samples, seed: this.seed };
  }

  changed() {
    this.onChange();
  }

  build() {
    this.slots = new Map();
    const kindBox = h('div', { class: 'vary-kind', role: 'radiogroup', 'aria-label': 'How to vary' }, KINDS.map(([k, text]) => {
      const input = h('input', { type: 'radio', name: 'vary-kind', value: k, id: `vary-kind-${k}`, checked: k === this.kind });
      input.addEventListener('change', () => {
        this.kind = k;
        this.rows = [];
        this.build();
        this.changed();
      });
      return h('label', { for: `vary-kind-${k}` }, input, ` ${text}`);
    }));
    const rowsBox = h('div', { class: 'vary-rows', 'data-testid': 'vary-rows' }, this.rows.map((r, i) => this.rowEl(r, i)));
    const generic = this.errorSlot(`/vary/${this.kind}`, rowsBox, null);
    const free = this.candidates().filter((s) => !this.rows.some((r) => r.param === s.name));
    const pick = h('select', { id: 'vary-add-param', 'aria-label': 'Parameter to vary' }, free.map((s) => h('option', { value: s.name, text: `${s.name}${s.unit && s.unit !== '1' ? ` [${s.unit}]` : ''}` })));
    const add = h('button', { type: 'button', class: 'btn small', 'data-action': 'add-vary', text: 'Vary this parameter', disabled: !free.length, onclick: () => {
      this.rows.push(newRow(this.kind, this.specs.get(pick.value)));
      this.build();
      this.changed();
    } });
    fill(this.el, h('legend', { text: 'Vary' }), kindBox, rowsBox, generic,
      h('div', { class: 'vary-add' }, pick, add),
      this.kind === 'random' ? this.randomOptions() : null);
  }

  // An error line under `anchor`'s row, registered for `pointer`; input is what gets aria-invalid.
  errorSlot(pointer, input, row) {
    const err = h('div', { class: 'field-error', role: 'alert', 'data-pointer': pointer });
    this.slots.set(pointer, { err, input: input || err, row });
    return err;
  }

  field(pointer, label, value, set, attrs = {}) {
    const input = h('input', { type: 'text', value, autocomplete: 'off', spellcheck: 'false', 'aria-label': label, 'data-pointer': pointer, ...attrs });
    input.addEventListener('input', () => {
      set(input.value);
      this.changed();
    });
    const wrap = h('label', { class: 'vary-field' }, h('span', { class: 'small muted', text: label }), input);
    return [wrap, this.errorSlot(pointer, input, null)];
  }

  rowEl(r, i) {
    const spec = this.specs.get(r.param) || { name: r.param, type: 'number' };
    const unit = spec.unit && spec.unit !== '1' ? ` [${spec.unit}]` : '';
    const bounds = spec.bounds || '';
    const remove = h('button', { type: 'button', class: 'btn small', text: 'Remove', 'aria-label': `Stop varying ${r.param}`, onclick: () => {
      this.rows.splice(i, 1);
      this.build();
      this.changed();
    } });
    const head = h('div', { class: 'vary-row-head' }, h('code', { text: r.param }), h('span', { class: 'muted small', text: `${unit} ${bounds}`.trim() }), remove);
    const row = h('div', { class: 'vary-row card-inner', 'data-vary-param': r.param });
    if (this.kind === 'random') {
      const at = `/vary/random/dists/${r.param}`;
      const dist = h('select', { 'aria-label': `Distribution of ${r.param}` }, Object.keys(DIST_ARGS).map((d) => h('option', { value: d, text: d, selected: d === r.dist })));
      const [nameA, nameB] = DIST_ARGS[r.dist];
      dist.addEventListener('change', () => {
        r.dist = dist.value;
        this.build();
        this.changed();
      });
      fill(row, head, h('div', { class: 'vary-inputs' }, dist,
        ...this.field(`${at}/${r.dist}/0`, nameA, r.a, (v) => (r.a = v)),
        ...this.field(`${at}/${r.dist}/1`, nameB, r.b, (v) => (r.b = v))),
      this.errorSlot(at, dist, row));
      return row;
    }
    const at = `/vary/${this.kind}/${i}`;
    const inputs = [];
    if (this.kind === 'grid' && isNumeric(spec)) {
      const source = h('select', { 'aria-label': `Values of ${r.param} as` },
        h('option', { value: 'values', text: 'list', selected: r.source === 'values' }),
        h('option', { value: 'range', text: 'range', selected: r.source === 'range' }));
      source.addEventListener('change', () => {
        r.source = source.value;
        this.build();
        this.changed();
      });
      inputs.push(source);
    }
    if (r.source === 'range' && this.kind === 'grid') {
      inputs.push(...this.field(`${at}/range/from`, 'from', r.from, (v) => (r.from = v), { size: '8' }),
        ...this.field(`${at}/range/to`, 'to', r.to, (v) => (r.to = v), { size: '8' }),
        ...this.field(`${at}/range/steps`, 'steps', r.steps, (v) => (r.steps = v), { size: '4', inputmode: 'numeric' }));
      const log = h('input', { type: 'checkbox', checked: r.log, 'aria-label': `Geometric range of ${r.param}` });
      log.addEventListener('change', () => {
        r.log = log.checked;
        this.changed();
      });
      inputs.push(h('label', { class: 'vary-field inline' }, log, ' log'), this.errorSlot(`${at}/range`, log, null));
    } else {
      const hint = spec.type === 'array' ? 'values, e.g. [1, 2, 3] [4, 5, 6]' : 'values, e.g. 1, 2, 3';
      inputs.push(...this.field(`${at}/values`, hint, r.values, (v) => (r.values = v), { class: 'values-input' }));
    }
    fill(row, head, h('div', { class: 'vary-inputs' }, inputs), this.errorSlot(at, row, row));
    return row;
  }

  randomOptions() {
    return h('div', { class: 'vary-inputs' },
      ...this.field('/vary/random/samples', 'samples', this.samples, (v) => (this.samples = v), { size: '6', inputmode: 'numeric', id: 'vary-samples' }),
      ...this.field('/vary/random/seed', 'seed (optional)', this.seed, (v) => (this.seed = v), { size: '10', inputmode: 'numeric' }));
  }
}

// Defining a study: a scenario, its fixed parameters (the run form's fields), what to vary, noise
// seeds, what to keep, a label. Every change asks the server for a dry run, so the member count
// (or the server's objection, beside the field it names) is shown before anything is submitted.
import { renderParamForm, showFieldErrors } from '../form.js';
import { studiesApi } from './studies_api.js';
import { buildStudy, errorsBySlot } from './study_spec.js';
import { VaryEditor } from './vary_editor.js';
import { h, fill } from '../dom.js';

const KEEP = [
  ['decimated', 'decimated samples (default: paths for the overlay)'],
  ['summary', 'summary only (no samples stored)'],
  ['full', 'full samples'],
];

export class NewStudyPage {
  constructor(root, { scenarios = [], navigate, query = {} } = {}) {
    this.root = root;
    this.scenarios = scenarios;
    this.navigate = navigate;
    this.select = h('select', { id: 'study-scenario', 'aria-label': 'Scenario' }, scenarios.map((s) => h('option', { value: s.id, text: `${s.title} — ${s.id}` })));
    this.select.addEventListener('change', () => this.pick(this.select.value));
    this.paramsBox = h('div', { class: 'params' });
    this.varyBox = h('div');
    const opt = (id, label, input) => h('div', { class: 'opt-row' }, h('label', { for: id, text: label }), input, h('div', { class: 'field-error', 'data-pointer': `/${id.replace('study-', '')}` }));
    this.seeds = h('input', { id: 'study-seeds', type: 'text', inputmode: 'numeric', size: '6', placeholder: '1' });
    this.keep = h('select', { id: 'study-keep' }, KEEP.map(([v, t]) => h('option', { value: v, text: t })));
    this.label = h('input', { id: 'study-label', type: 'text', size: '18', placeholder: 'optional' });
    for (const el of [this.seeds, this.label]) el.addEventListener('input', () => this.changed());
    this.keep.addEventListener('change', () => this.changed());
    this.count = h('p', { class: 'member-count', 'data-testid': 'member-count', 'aria-live': 'polite' });
    this.banner = h('div', { class: 'form-banner', role: 'alert', hidden: true });
    this.submit = h('button', { type: 'submit', class: 'btn primary', text: 'Start study' });
    this.form = h('form', { class: 'study-form', novalidate: true, 'aria-label': 'New study' },
      h('div', { class: 'card' }, h('label', { for: 'study-scenario', class: 'big-label', text: 'Scenario' }), this.select, h('div', { class: 'field-error', 'data-pointer': '/scenario' })),
      h('div', { class: 'card' }, this.varyBox,
        h('fieldset', { class: 'run-options' }, h('legend', { text: 'Members' }),
          opt('study-seeds', 'Noise seeds per point', this.seeds),
          opt('study-keep', 'Keep', this.keep),
          opt('study-label', 'Label', this.label)),
        this.count, this.banner, this.submit),
      h('details', { class: 'card' }, h('summary', { text: 'Fixed parameters (the scenario\'s defaults unless changed)' }), this.paramsBox));
    this.form.addEventListener('input', (ev) => { if (this.paramsBox.contains(ev.target)) this.changed(); });
    this.form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      this.send();
    });
    fill(root, h('div', { class: 'page-head' }, h('h2', { text: 'New study' }), h('a', { href: '#/studies', text: 'All studies' })), this.form);
    if (!scenarios.length) {
      fill(this.count, h('span', { class: 'error-text', text: 'The server lists no scenarios.' }));
      this.submit.disabled = true;
      return;
    }
    const start = scenarios.some((s) => s.id === query.scenario) ? query.scenario : scenarios[0].id;
    this.select.value = start;
    this.pick(start);
  }

  pick(id) {
    this.scenario = this.scenarios.find((s) => s.id === id);
    this.params = renderParamForm(this.paramsBox, this.scenario);
    this.vary = new VaryEditor(this.scenario, () => this.changed());
    fill(this.varyBox, this.vary.el);
    this.changed();
  }

  // Every error slot by pointer: the vary editor's, the options', the fixed parameters'.
  slots() {
    const m = new Map(this.vary.slots);
    for (const err of this.form.querySelectorAll('.opt-row > .field-error, .card > .field-error')) {
      const input = err.parentElement.querySelector('input, select');
      m.set(err.dataset.pointer, { err, input, row: err.parentElement });
    }
    for (const [field, slot] of this.params.errorSlots) m.set(`/params/${field.slice('params.'.length)}`, slot);
    return m;
  }

  body() {
    const { params, errors: paramErrors } = this.params.read();
    const specs = new Map((this.scenario.params || []).map((p) => [p.name, p]));
    const { body, errors } = buildStudy({ scenario: this.scenario.id, params, ...this.vary.model(), seeds: this.seeds.value, keep: this.keep.value, label: this.label.value }, specs);
    for (const [k, m] of Object.entries(paramErrors)) errors[`/params/${k}`] = [m];
    return { body, errors };
  }

  show(fieldErrors, headline) {
    const slots = this.slots();
    const by = errorsBySlot(fieldErrors, [...slots.keys()]);
    const active = document.activeElement;
    const unplaced = showFieldErrors(slots, by);
    // the dry run follows typing: keep the caret where the person is typing
    if (active && active !== document.activeElement && this.form.contains(active)) active.focus();
    this.banner.hidden = !headline && !unplaced.length;
    fill(this.banner, headline ? h('strong', { text: headline }) : null, unplaced.length ? h('ul', {}, unplaced.map((m) => h('li', { text: m }))) : null);
  }

  localErrors(errors) {
    return Object.entries(errors).flatMap(([pointer, msgs]) => msgs.map((message) => ({ pointer, message })));
  }

  // Debounced dry run: the member count, or why the server would refuse the study.
  changed() {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.dryRun(), 250);
  }

  async dryRun() {
    const { body, errors } = this.body();
    const seq = (this.seq = (this.seq || 0) + 1);
    if (!this.vary.rows.length) {
      // nothing chosen yet is not an error to shout about; submitting says it
      this.count.dataset.members = '';
      this.count.textContent = 'Members: — (pick a parameter to vary)';
      this.show([]);
      return;
    }
    if (Object.keys(errors).length) {
      this.count.dataset.members = '';
      this.count.textContent = 'Members: — (fix the fields marked)';
      this.show(this.localErrors(errors));
      return;
    }
    this.count.textContent = 'Members: counting…';
    try {
      const r = await studiesApi.dryRun(body);
      if (seq !== this.seq) return;
      this.count.dataset.members = String(r.members);
      this.count.textContent = `Members: ${r.members} run${r.members === 1 ? '' : 's'}`;
      this.show([]);
    } catch (e) {
      if (seq !== this.seq) return;
      this.count.dataset.members = '';
      this.count.textContent = 'Members: — (the server would refuse this study)';
      this.show(e.fieldErrors || [], e.fieldErrors && e.fieldErrors.length ? '' : e.message);
    }
  }

  async send() {
    clearTimeout(this.timer);
    this.seq = (this.seq || 0) + 1;
    const { body, errors } = this.body();
    if (Object.keys(errors).length) {
      this.show(this.localErrors(errors), 'Please fix the fields marked.');
      return;
    }
    this.submit.disabled = true;
    this.submit.textContent = 'Starting…';
    try {
      const study = await studiesApi.submit(body);
      this.navigate(`#/studies/${encodeURIComponent(study.id)}`);
    } catch (e) {
      this.show(e.fieldErrors || [], e.problem ? `${e.problem.title || 'Rejected'}${e.problem.detail ? `: ${e.problem.detail}` : ''}` : e.message);
    } finally {
      this.submit.disabled = false;
      this.submit.textContent = 'Start study';
    }
  }

  destroy() {
    clearTimeout(this.timer);
  }
}

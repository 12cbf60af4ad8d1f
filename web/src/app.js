// The viewer's entry: a hash router over the pages — new run (scenario picker and generated
// form), one run (live or replay), history, compare, studies (list, new, one study), gallery.
import { parseHash, replaceOwnHash } from './hash.js';
import { api } from './api.js';
import { requestRunOpen } from './run_open.js';
import { renderParamForm, errorsByField, showFieldErrors } from './form.js';
import { HistoryPage } from './history.js';
import { StudiesPage } from './studies/list_page.js';
import { NewStudyPage } from './studies/new_page.js';
import { GalleryPage } from './gallery/gallery_page.js';
import { h, fill, toast } from './dom.js';
import { installTokenDialog } from './token_dialog.js';

const SYSTEM_TITLES = { ball_plate: 'Ball between two plates', arm: 'Redundant planar arm', unicycle: 'Unicycle' };

const main = document.getElementById('main');
let scenarios = [];
let scenariosRead = null;  // the promise of the list, read once at start
let page = null;
let routed = 0;
// Runs this tab has just submitted: their page opens while they run, so it asks for the document
// alone. The early samples of a running run would be thrown away, and the first of them loads
// apache-arrow's modules (about a second here) while the live stream starts.
const justSubmitted = new Set();

// The run and compare pages draw the ball in 3-D (three.js, about 2 MB of modules to compile),
// they and a study's page plot with uPlot: loaded when one is first opened, so the other pages,
// the first one included, do not wait for them.
// Once loaded, the run page's module is used as it is: a second import() resolves only in a task
// of its own, which waits behind the responses that the run page's requests (already sent) queue.
let runPageLoaded = null;
const runPageModule = async () => (runPageLoaded ||= await import('./run_view.js'));
const comparePageModule = () => import('./compare.js');
const studyPageModule = () => import('./studies/study_page.js');

function navigate(hash) {
  if (location.hash === hash) route();
  else location.hash = hash;
}

async function route() {
  if (page && page.destroy) page.destroy();
  page = null;
  const { parts, query } = parseHash(location.hash);
  const root = h('div', { class: 'page' });
  fill(main, root);
  for (const a of document.querySelectorAll('nav a')) a.setAttribute('aria-current', a.dataset.page === parts[0] ? 'page' : 'false');
  document.title = 'rollout viewer';
  root.dataset.page = parts[0] || 'new';
  // a page module still loading when the person moves on is not shown
  const seq = ++routed;
  // a run page's requests leave now, not after the scenario list and the page's module
  // (run_open.js); the page takes them over, or they are aborted
  let early = parts[0] === 'runs' && parts[1] && !justSubmitted.delete(parts[1]) ? requestRunOpen(parts[1]) : null;
  const abandon = () => { if (early) early.abort(); };
  // every page but the gallery works with the scenario list; the gallery opens while it is read
  if (parts[0] !== 'gallery') {
    try {
      await scenariosRead;
    } catch (e) {
      abandon();
      fill(main, h('div', { class: 'card error-text', role: 'alert', text: `The server did not answer /api/scenarios: ${e.message}` }));
      return;
    }
    if (seq !== routed) return abandon();
  }
  switch (parts[0]) {
    case 'runs':
      if (parts[1]) {
        const { RunPage } = await runPageModule();
        if (seq !== routed) return abandon();
        page = new RunPage(root, parts[1], { scenarios, navigate, early });
        early = null;
        document.title = `${parts[1]} · rollout viewer`;
        break;
      }
    // fall through: #/runs is the history
    case 'history':
      page = new HistoryPage(root, { scenarios, navigate, query });
      break;
    case 'compare': {
      const { ComparePage } = await comparePageModule();
      if (seq !== routed) return;
      page = new ComparePage(root, { ids: (query.ids || '').split(',').filter(Boolean), navigate });
      break;
    }
    case 'studies':
      if (parts[1] === 'new') page = new NewStudyPage(root, { scenarios, navigate, query });
      else if (parts[1]) {
        const { StudyPage } = await studyPageModule();
        if (seq !== routed) return;
        page = new StudyPage(root, parts[1], { navigate });
      } else page = new StudiesPage(root, { navigate });
      break;
    case 'gallery':
      page = new GalleryPage(root, { figure: query.figure });
      document.title = 'Gallery · rollout viewer';
      break;
    default:
      page = new NewRunPage(root, query);
  }
}

class NewRunPage {
  constructor(root, query) {
    this.root = root;
    const bySystem = new Map();
    for (const s of scenarios) {
      if (!bySystem.has(s.system)) bySystem.set(s.system, []);
      bySystem.get(s.system).push(s);
    }
    this.select = h('select', { id: 'scenario', name: 'scenario', 'aria-describedby': 'scenario-error' },
      [...bySystem].map(([sys, list]) => h('optgroup', { label: SYSTEM_TITLES[sys] || sys },
        list.map((s) => h('option', { value: s.id, text: `${s.title} — ${s.id}` })))));
    this.details = h('div', { class: 'scenario-details', 'data-testid': 'scenario-details' });
    this.paramsBox = h('div', { class: 'params' });
    this.banner = h('div', { class: 'form-banner', role: 'alert', hidden: true });
    const opt = (name, field) => h('div', { class: 'field-error', id: `${name}-error`, 'data-field': field || name });
    this.modeBatch = h('input', { type: 'radio', name: 'mode', value: 'batch', id: 'mode-batch', checked: true });
    this.modeLive = h('input', { type: 'radio', name: 'mode', value: 'live', id: 'mode-live' });
    this.speed = h('input', { id: 'speed', name: 'speed', type: 'text', inputmode: 'decimal', value: '1', size: '5', 'aria-describedby': 'speed-error' });
    this.seed = h('input', { id: 'seed', name: 'seed', type: 'text', inputmode: 'numeric', placeholder: 'scenario default', size: '12', 'aria-describedby': 'seed-error' });
    this.label = h('input', { id: 'label', name: 'label', type: 'text', placeholder: 'optional', size: '18', 'aria-describedby': 'label-error' });
    this.submit = h('button', { type: 'submit', class: 'btn primary', text: 'Start run' });
    const runOptions = h('fieldset', { class: 'run-options' },
      h('legend', { text: 'Run' }),
      h('div', { class: 'mode', role: 'radiogroup', 'aria-label': 'Mode' },
        h('label', { for: 'mode-batch' }, this.modeBatch, ' batch (as fast as possible)'),
        h('label', { for: 'mode-live' }, this.modeLive, ' live (paced, interactive)')),
      h('div', { class: 'opt-row' }, h('label', { for: 'speed', text: 'Speed (× real time, live)' }), this.speed, opt('speed')),
      h('div', { class: 'opt-row' }, h('label', { for: 'seed', text: 'Seed' }), this.seed, opt('seed')),
      h('div', { class: 'opt-row' }, h('label', { for: 'label', text: 'Label' }), this.label, opt('label')),
      opt('mode'));
    this.form = h('form', { class: 'run-form', novalidate: true, 'aria-label': 'New run' },
      h('div', { class: 'card' },
        h('label', { for: 'scenario', class: 'big-label', text: 'Scenario' }), this.select, opt('scenario'), this.details),
      h('div', { class: 'card' }, h('h3', { text: 'Parameters' }), h('p', { class: 'muted small', text: 'Defaults are the papers\' verified presets; the server checks bounds.' }),
        h('div', { class: 'param-actions' }, h('button', { type: 'button', class: 'btn small', text: 'Reset to defaults', onclick: () => this.form_ && this.form_.reset() })),
        this.paramsBox),
      h('div', { class: 'card submit-card' }, runOptions, this.banner, this.submit));
    // the first page a newcomer sees: the gallery shows what rollout does, and checks it
    const galleryHint = h('p', { class: 'gallery-hint', 'data-testid': 'gallery-hint' }, 'New here? The ', h('a', { href: '#/gallery', text: 'Gallery' }),
      ' reproduces the papers\' figures, each with its claim checked against our result; one click runs one.');
    fill(root, h('div', { class: 'page-head' }, h('h2', { text: 'New run' })), galleryHint, this.form);
    this.select.addEventListener('change', () => this.pick(this.select.value));
    this.form.addEventListener('submit', (ev) => { ev.preventDefault(); this.send(); });
    const toggleSpeed = () => (this.speed.disabled = !this.modeLive.checked);
    this.modeBatch.addEventListener('change', toggleSpeed);
    this.modeLive.addEventListener('change', toggleSpeed);
    toggleSpeed();
    if (!scenarios.length) {
      fill(this.details, h('p', { class: 'error-text', text: 'The server lists no scenarios.' }));
      this.submit.disabled = true;
      return;
    }
    const start = query.scenario && scenarios.some((s) => s.id === query.scenario) ? query.scenario : scenarios[0].id;
    this.select.value = start;
    this.pick(start);
    if (query.from) this.prefill(query.from);
  }

  async prefill(runId) {
    try {
      const run = await api.run(runId);
      this.select.value = run.scenario;
      this.pick(run.scenario);
      this.form_.setValues(run.params);
      if (run.seed !== undefined && run.seed !== null) this.seed.value = String(run.seed);
      if (run.mode === 'live') { this.modeLive.checked = true; this.speed.disabled = false; }
      if (run.speed) this.speed.value = String(run.speed);
      if (run.label) this.label.value = run.label;
    } catch (e) {
      toast(`Could not load run ${runId}: ${e.message}`, 'error');
    }
  }

  pick(id) {
    const s = scenarios.find((x) => x.id === id);
    this.scenario = s;
    replaceOwnHash('new', `#/new?scenario=${encodeURIComponent(id)}`);
    fill(this.details, 
      h('h3', { text: s.title }),
      h('p', { class: 'muted' }, h('code', { text: s.id }), ` · ${s.controller || ''}`, s.figures ? ` · reproduces ${s.figures}` : ''),
      s.description ? h('p', { text: s.description }) : null);
    this.form_ = renderParamForm(this.paramsBox, s);
    this.slots = new Map(this.form_.errorSlots);
    for (const [field, input] of [['speed', this.speed], ['seed', this.seed], ['label', this.label], ['scenario', this.select], ['mode', this.modeLive]]) {
      this.slots.set(field, { err: this.form.querySelector(`[data-field="${field}"]`), input, row: input.closest('.opt-row') });
    }
    this.banner.hidden = true;
    showFieldErrors(this.slots, {});
  }

  async send() {
    const { params, errors } = this.form_.read();
    const local = {};
    for (const [k, m] of Object.entries(errors)) local[`params.${k}`] = [m];
    const body = { scenario: this.scenario.id, params, mode: this.modeLive.checked ? 'live' : 'batch' };
    if (this.modeLive.checked) {
      const sp = Number(this.speed.value.trim());
      if (!Number.isFinite(sp) || this.speed.value.trim() === '') local.speed = ['must be a number'];
      else body.speed = sp;
    }
    const seedText = this.seed.value.trim();
    if (seedText) {
      const sd = Number(seedText);
      if (!Number.isInteger(sd)) local.seed = ['must be an integer'];
      else body.seed = sd;
    }
    if (this.label.value.trim()) body.label = this.label.value.trim();
    if (Object.keys(local).length) {
      this.showErrors(local, 'Please fix the fields marked below.');
      return;
    }
    this.submit.disabled = true;
    this.submit.textContent = 'Starting…';
    try {
      const run = await api.submitRun(body);
      justSubmitted.add(run.id);
      navigate(`#/runs/${encodeURIComponent(run.id)}`);
    } catch (e) {
      const by = errorsByField(e.fieldErrors || []);
      this.showErrors(by, e.problem ? `${e.problem.title || 'Rejected'}${e.problem.detail ? `: ${e.problem.detail}` : ''}` : e.message);
    } finally {
      this.submit.disabled = false;
      this.submit.textContent = 'Start run';
    }
  }

  showErrors(byField, headline) {
    const unplaced = showFieldErrors(this.slots, byField);
    this.banner.hidden = false;
    fill(this.banner, h('strong', { text: headline }), unplaced.length ? h('ul', {}, unplaced.map((m) => h('li', { text: m }))) : null);
  }
}

async function start() {
  installTokenDialog();
  scenariosRead = api.scenarios().then((list) => { scenarios = list; });
  // a failure is shown by each page that needs the list (route)
  scenariosRead.catch(() => {});
  // the version line is decoration: the page does not wait for it
  api.health().then((health) => {
    const v = document.getElementById('server-version');
    if (v && health) v.textContent = health.version ? `server ${health.version}` : 'server ok';
  }).catch(() => {});
  window.addEventListener('hashchange', route);
  route();
}

start();

// One catalogue entry on the Gallery page: its paper and figure numbers, caption, claim and note;
// the pass/fail mark of its latest stored result with each check's detail; its plots, drawn once
// the card comes near the screen; Run (submits the entry, the card updates when it ends) and a
// link to the stored run or study.
import { loadResult, plotModels, waitDone } from './entry_result.js';
import { submitEntry, kindOf } from './gallery_api.js';
import { SvgFigure } from './svg_figure.js';
import { h, fill, toast } from '../dom.js';

export const PAPERS = {
  ball_plate: 'Ball-plate manipulation (Date et al. 2004)',
  tbg: 'Time base generator (Tsuji et al.)',
};

// state: loading | not-run | queued | running | pass | fail | error
const MARKS = {
  loading: ['…', 'reading'],
  'not-run': ['○', 'not run yet'],
  queued: ['⏳', 'queued'],
  running: ['⏳', 'running'],
  pass: ['✓', 'pass'],
  fail: ['✗', 'fail'],
  error: ['!', 'error'],
};

// "2026-12-23 19:07" in local time: the first Intl date format of a page costs tens of ms (its
// locale data), more than the rest of a card.
export function shortTime(iso) {
  const d = new Date(iso);
  if (!iso || Number.isNaN(d.getTime())) return '—';
  const p = (n) => String(n).padStart(2, '0');
  return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())} ${p(d.getHours())}:${p(d.getMinutes())}`;
}

// Links to the runs of a failed check's failing members (a study's rows carry run_id).
function failingLinks(rows) {
  const withRun = (rows || []).filter((r) => r.run_id);
  if (!withRun.length) return null;
  return h('span', { class: 'check-detail small' }, 'open: ',
    withRun.flatMap((r, k) => [k ? ', ' : '', h('a', { href: `#/runs/${encodeURIComponent(r.run_id)}`, text: `member ${r.member}` })]));
}

export class FigureCard {
  constructor(entry, { onChange = () => {} } = {}) {
    this.entry = entry;
    this.kind = kindOf(entry);
    this.onChange = onChange;
    this.figures = [];
    this.visible = false;
    this.drawnFor = null;
    this.build();
    this.setState('loading');
  }

  build() {
    const e = this.entry;
    // the page's tally line is the live region; eighteen marks announcing each change would not be
    this.mark = h('span', { class: 'figure-mark', 'data-testid': 'figure-mark' });
    this.plots = h('div', { class: 'figure-plots', 'data-testid': 'figure-plots' });
    this.checks = h('ul', { class: 'figure-checks', 'data-testid': 'figure-checks', 'aria-label': 'Checks' });
    this.resultLine = h('p', { class: 'small muted figure-result' });
    this.runButton = h('button', { type: 'button', class: 'btn small primary', 'data-action': 'run-figure', text: 'Run', 'aria-label': `Run ${e.title}`, onclick: () => this.run() });
    this.openLink = h('a', { class: 'btn small', 'data-action': 'open-result', text: 'Open result', 'aria-label': `Open the latest result of ${e.title}`, hidden: true });
    this.el = h('article', { class: 'card figure-card', 'data-figure': e.id, id: `figure-${e.id}`, 'aria-labelledby': `figure-${e.id}-title` },
      h('header', { class: 'figure-head' },
        h('h3', { id: `figure-${e.id}-title`, text: e.title }),
        this.mark),
      h('p', { class: 'small muted figure-meta' }, `${PAPERS[e.paper] || e.paper} · ${e.figures} · `,
        h('a', { href: `#/gallery?figure=${encodeURIComponent(e.id)}`, class: 'figure-link', title: 'Link to this figure' }, h('code', { text: e.id }))),
      h('div', { class: 'figure-body' },
        this.plots,
        h('div', { class: 'figure-text' },
          h('p', { class: 'figure-caption', text: e.caption }),
          h('p', { class: 'figure-claim' }, h('strong', { text: 'Claim: ' }), e.claim),
          this.checks,
          e.note ? h('p', { class: 'figure-note small' }, h('strong', { text: 'Note: ' }), e.note) : null,
          h('div', { class: 'figure-actions' }, this.runButton, this.openLink),
          this.resultLine)));
    this.showChecks(null);
  }

  setState(state, detail = '') {
    this.state = state;
    this.el.dataset.state = state;
    const [sym, word] = MARKS[state];
    fill(this.mark, h('span', { class: 'mark-sym', 'aria-hidden': 'true', text: sym }), ` ${word}${detail ? ` ${detail}` : ''}`);
    this.mark.className = `figure-mark mark-${state}`;
    this.runButton.disabled = state === 'queued' || state === 'running' || state === 'loading';
    this.onChange(this);
  }

  // Reads the latest stored result (or takes `record`, one just finished) and shows its mark.
  async load(record = null) {
    try {
      const result = await loadResult(this.entry, record);
      this.result = result;
      if (!result) {
        this.setState('not-run');
        fill(this.plots, h('p', { class: 'muted figure-empty', text: 'Not run yet: Run draws the plots.' }));
        this.showChecks(null);
        return;
      }
      this.showRecord(result.record);
      if (result.running) {
        this.follow(result.record);
        return;
      }
      this.showChecks(result.evaluation);
      this.setState(result.evaluation.passed ? 'pass' : 'fail');
      this.drawnFor = null;
      // not awaited: the page's next mark is read while this card's samples load and draw
      if (this.visible) this.draw();
      else if (!this.figures.length) fill(this.plots, h('p', { class: 'muted figure-empty', text: 'The plots are drawn when the card comes on screen.' }));
    } catch (e) {
      this.setState('error');
      this.resultLine.textContent = e.message;
    }
  }

  showRecord(rec) {
    const href = this.kind === 'run' ? `#/runs/${encodeURIComponent(rec.id)}` : `#/studies/${encodeURIComponent(rec.id)}`;
    this.openLink.href = href;
    this.openLink.hidden = false;
    this.el.dataset.result = rec.id;
    const members = this.kind === 'study' && rec.members ? ` of ${rec.members} members` : '';
    this.resultLine.textContent = `Latest: ${this.kind} ${rec.id}${members} · ${rec.status} · ${shortTime(rec.finished_at || rec.created_at)}`;
  }

  showChecks(evaluation) {
    const checks = this.entry.checks || [];
    fill(this.checks, checks.map((c, k) => {
      const r = evaluation && evaluation.checks[k];
      const cls = r ? (r.passed ? 'check-pass' : 'check-fail') : 'check-none';
      return h('li', { class: cls, 'data-passed': r ? String(r.passed) : '' },
        h('span', { class: 'check-sym', 'aria-hidden': 'true', text: r ? (r.passed ? '✓' : '✗') : '·' }),
        h('span', { class: 'check-text', text: c.text }),
        r ? h('span', { class: 'check-detail small', text: r.detail }) : null,
        r && !r.passed ? failingLinks(r.failing) : null);
    }));
  }

  // The card came near the screen (or left it): draw its plots once it has a result.
  setVisible(visible) {
    this.visible = visible;
    if (visible && this.result && !this.result.running) this.draw().catch(() => {});
  }

  async draw() {
    const res = this.result;
    if (this.drawnFor === res) return this.drawing;
    this.drawnFor = res;
    this.drawing = (async () => {
      try {
        const models = await plotModels(this.entry, res);
        if (this.result !== res) return;
        for (const f of this.figures) f.destroy();
        fill(this.plots);
        this.figures = models.map((m) => new SvgFigure(this.plots, m, this.entry.id));
        await Promise.all(this.figures.map((f) => f.drawn));
        this.el.dataset.plotted = 'true';
      } catch (e) {
        fill(this.plots, h('p', { class: 'error-text small', text: `Could not draw the plots: ${e.message}` }));
        this.el.dataset.plotted = 'error';
      }
      this.onChange(this);
    })();
    return this.drawing;
  }

  // Submits the entry and follows it to its end. opts: {stop} from the page (left it).
  async run(opts = {}) {
    const rec = await this.submit(opts);
    if (rec) await this.follow(rec, opts);
  }

  // The accepted record, once a full queue is waited out; null when busy already or refused.
  async submit(opts = {}) {
    if (this.state === 'queued' || this.state === 'running') return null;
    this.setState('queued');
    try {
      const rec = await submitEntry(this.entry, { ...opts, onWait: (ms) => this.setState('queued', `(server queue full, retrying in ${Math.round(ms / 1000)} s)`) });
      this.showRecord(rec);
      return rec;
    } catch (e) {
      toast(`${this.entry.id}: ${e.message}`, 'error');
      this.setState('error');
      this.resultLine.textContent = e.message;
      return null;
    }
  }

  // Polls the submitted (or still running) record to its end, then shows it.
  async follow(rec, { stop = () => false } = {}) {
    this.setState(rec.status === 'queued' ? 'queued' : 'running');
    try {
      const done = await waitDone(this.kind, rec.id, {
        stop: () => stop() || this.destroyed,
        onProgress: (r) => {
          const pct = typeof r.progress === 'number' ? `${Math.round(r.progress * 100)} %` : '';
          this.setState(r.status === 'queued' ? 'queued' : 'running', r.status === 'queued' ? '' : pct);
        },
      });
      if (done) await this.load(done);
    } catch (e) {
      this.setState('error');
      this.resultLine.textContent = `Lost track of ${rec.id}: ${e.message}`;
    }
  }

  destroy() {
    this.destroyed = true;
    for (const f of this.figures) f.destroy();
  }
}

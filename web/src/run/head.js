// The run page's header: title, status badge, run facts, progress bar, sample count and the
// download / compare / run-again links.
import { api, isFinished } from '../api.js';
import { h, fill, statusBadge, formatTime } from '../dom.js';

export class RunHead {
  constructor(scenarios) {
    this.scenarios = scenarios;
    this.el = h('div', { class: 'run-head' });
  }

  render(r, sampleCount) {
    const sc = this.scenarios.find((s) => s.id === r.scenario);
    const progress = Math.max(0, Math.min(1, Number(r.progress) || (isFinished(r.status) ? 1 : 0)));
    fill(this.el,
      h('div', { class: 'run-title' },
        h('h2', {}, sc ? sc.title : r.scenario),
        h('div', { class: 'run-meta' },
          statusBadge(r.status),
          h('code', { text: r.id, title: 'run id' }),
          h('span', { text: `${r.scenario}` }),
          h('span', { text: `${r.mode || 'batch'}${r.mode === 'live' ? ` ×${r.speed ?? 1}` : ''}` }),
          r.seed !== undefined && r.seed !== null ? h('span', { text: `seed ${r.seed}` }) : null,
          r.label ? h('span', { class: 'label-tag', text: r.label }) : null,
          r.study ? h('a', { href: `#/studies/${encodeURIComponent(r.study)}`, 'data-testid': 'run-study', text: `member ${r.member ?? '?'} of study ${r.study}` }) : null,
          h('span', { class: 'muted', text: formatTime(r.created_at) }))),
      h('div', { class: 'run-actions' },
        h('progress', { max: '1', value: String(progress), 'aria-label': 'Progress', 'data-testid': 'progress' }),
        h('span', { class: 'sample-count', 'data-testid': 'sample-count', text: `${sampleCount} samples` }),
        h('a', { class: 'btn', href: api.csvUrl(r.id), download: `${r.id}.csv`, text: 'Download CSV' }),
        h('a', { class: 'btn', href: `#/compare?ids=${encodeURIComponent(r.id)}`, text: 'Compare…' }),
        h('a', { class: 'btn', href: `#/new?from=${encodeURIComponent(r.id)}`, text: 'Run again…' })),
    );
    this.el.dataset.status = r.status;
  }

  // Status messages arrive many times a second: touch only the badge and the progress bar.
  setProgress(r) {
    const bar = this.el.querySelector('progress');
    if (bar) bar.value = Math.max(0, Math.min(1, Number(r.progress) || 0));
    const badge = this.el.querySelector('.badge');
    if (badge && badge.textContent !== r.status) {
      badge.textContent = r.status;
      badge.className = `badge status-${r.status}`;
    }
    this.el.dataset.status = r.status;
  }

  setCount(n) {
    const c = this.el.querySelector('.sample-count');
    if (c) c.textContent = `${n} samples`;
  }
}

// A study's progress: a bar (0..1) and the member counts by status in words.
import { h } from '../dom.js';

const ORDER = ['succeeded', 'failed', 'cancelled', 'running', 'queued'];

// "12 succeeded · 1 failed · 3 running" (zero counts left out; statuses the server adds follow).
export function countsText(counts) {
  const keys = [...ORDER, ...Object.keys(counts || {}).filter((k) => !ORDER.includes(k))];
  return keys.filter((k) => counts && counts[k] > 0).map((k) => `${counts[k]} ${k}`).join(' · ');
}

export function progressBar(progress, counts, { small = false } = {}) {
  const pct = Math.round(Math.min(1, Math.max(0, progress || 0)) * 100);
  return h('div', { class: `study-progress${small ? ' small' : ''}`, 'data-testid': 'study-progress', 'data-progress': String(progress || 0) },
    h('progress', { max: '100', value: String(pct), 'aria-label': `Study progress ${pct} %` }),
    h('span', { class: 'pct', text: `${pct} %` }),
    small ? null : h('span', { class: 'muted counts', 'data-testid': 'study-counts', text: countsText(counts) }));
}

// A labelled <select> of a study view (which summary figure, which axis), and the label of a
// figure with its unit.
import { h } from '../dom.js';

export function picker(label, options, value, onChange, testid) {
  const select = h('select', { 'aria-label': label, 'data-testid': testid }, options.map((o) => h('option', { value: o.value, text: o.text, selected: o.value === value })));
  select.addEventListener('change', () => onChange(select.value));
  return h('label', { class: 'view-picker' }, h('span', { class: 'small muted', text: label }), select);
}

// "arrival_error [m]" from a column {name, unit}.
export function figureTitle(col) {
  return col ? `${col.name}${col.unit && col.unit !== '1' ? ` [${col.unit}]` : ''}` : '';
}

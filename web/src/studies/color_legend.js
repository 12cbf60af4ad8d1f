// Legends of the study views: a colour bar with round ticks and the figure's unit for the
// continuous scale, a list of swatches for a few categories.
import { h } from '../dom.js';
import { viridis, niceTicks, NO_VALUE } from './color_scale.js';
import { formatNumber } from '../channels.js';

// The ticks of a colour bar, [{v, label}]: round values, powers of ten on a log scale. Pure.
export function barTicks(scale) {
  let ticks = scale.log
    ? niceTicks(Math.log10(scale.min), Math.log10(scale.max)).filter(Number.isInteger).map((e) => 10 ** e)
    : niceTicks(scale.min, scale.max);
  // a log range inside one decade has no power of ten to mark: its ends instead
  if (ticks.length < 2) ticks = [scale.min, scale.max];
  return ticks.map((v) => ({ v, label: formatNumber(v) }));
}

// scale: colorScale(...); title: "arrival_error [m]".
export function colorBar(scale, title) {
  const stops = Array.from({ length: 9 }, (_, k) => `${viridis(k / 8)} ${k * 12.5}%`).join(', ');
  const ticks = barTicks(scale).map((t) => t.v);
  return h('div', { class: 'color-bar', 'data-testid': 'color-bar', 'data-min': String(scale.min), 'data-max': String(scale.max) },
    h('div', { class: 'color-bar-title small', text: title }),
    h('div', { class: 'color-bar-ramp', style: `background: linear-gradient(to right, ${stops})` }),
    h('div', { class: 'color-bar-ticks' }, ticks.map((v) => h('span', { style: `left: ${(scale.t(v) * 100).toFixed(2)}%`, text: formatNumber(v) }))),
    h('div', { class: 'small muted' }, h('span', { class: 'swatch', style: `background:${NO_VALUE}` }), ' no value (failed member)'));
}

// entries: [{label, color}]
export function swatchList(entries, title) {
  return h('div', { class: 'swatch-legend', 'data-testid': 'swatch-legend' }, h('div', { class: 'small', text: title }),
    h('ul', {}, entries.map((e) => h('li', {}, h('span', { class: 'swatch', style: `background:${e.color}` }), e.label))));
}

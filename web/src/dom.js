// Small DOM helpers shared by the page modules.
export function h(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k === 'html') e.innerHTML = v;
    else if (k.startsWith('on') && typeof v === 'function') e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

export function statusBadge(status) {
  return h('span', { class: `badge status-${status}`, text: status || '—' });
}

let toastTimer = null;
export function toast(message, kind = 'info') {
  const box = document.getElementById('toast');
  if (!box) return;
  box.textContent = message;
  box.className = `toast show ${kind}`;
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => (box.className = 'toast'), 4000);
}

// One formatter for every call: toLocaleString with options builds a new one each time, a few
// milliseconds apiece (a page of runs, a gallery of cards).
let timeFormat = null;

export function formatTime(iso) {
  if (!iso) return '—';
  const d = new Date(typeof iso === 'number' ? iso : String(iso));
  if (Number.isNaN(d.getTime())) return String(iso);
  timeFormat ||= new Intl.DateTimeFormat(undefined, { year: 'numeric', month: '2-digit', day: '2-digit', hour: '2-digit', minute: '2-digit', second: '2-digit' });
  return timeFormat.format(d);
}

// replaceChildren that skips null/false children (conditional parts of a layout).
export function fill(el, ...children) {
  el.replaceChildren(...children.flat().filter((c) => c !== null && c !== undefined && c !== false));
  return el;
}

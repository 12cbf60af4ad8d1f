// The address bar's hash: the page it names (the router reads it here), and a page's own state (the chosen scenario, the history filters),
// rewritten without a new history entry. A page may do that a moment after it was routed to, and
// by then the person (or a script) may have moved on: the new hash is set but its hashchange is
// still queued. Rewriting then would send that hashchange back to this page, so the hash is only
// rewritten while it still names this page.

// '#/runs/r_1?x=1' -> {parts: ['runs', 'r_1'], query: {x: '1'}}; an empty hash is '#/new'.
export function parseHash(hash) {
  const raw = hash.replace(/^#/, '') || '/new';
  const [path, qs] = raw.split('?');
  return { parts: path.split('/').filter(Boolean).map(decodeURIComponent), query: Object.fromEntries(new URLSearchParams(qs || '')) };
}

export function pageOfHash(hash) {
  return parseHash(hash).parts[0] || 'new';
}

export function replaceOwnHash(page, hash) {
  if (pageOfHash(location.hash) !== page) return;
  history.replaceState(null, '', hash);
}

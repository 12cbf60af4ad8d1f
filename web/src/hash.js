// The address bar's hash as a page's own state (the chosen scenario, the history filters),
// rewritten without a new history entry. A page may do that a moment after it was routed to, and
// by then the person (or a script) may have moved on: the new hash is set but its hashchange is
// still queued. Rewriting then would send that hashchange back to this page, so the hash is only
// rewritten while it still names this page.
export function pageOfHash(hash) {
  return hash.replace(/^#\/?/, '').split(/[/?]/)[0] || 'new';
}

export function replaceOwnHash(page, hash) {
  if (pageOfHash(location.hash) !== page) return;
  history.replaceState(null, '', hash);
}

// The bearer token of a server started with --token (server/net/access.h): POST/DELETE need
// "Authorization: Bearer <token>", and a WebSocket's commands need ?token=<token> on the upgrade
// URL (browsers cannot set headers on a WebSocket). The token lives in sessionStorage, so it
// lasts for this tab's session and is never written to disk by the viewer. No DOM: whoever asks
// the person for a token registers itself with setTokenPrompt.
const KEY = 'rollout.token';
let memory = null;   // when sessionStorage is unavailable (node tests, locked-down browsers)
let prompt = null;
let asking = null;

function storage() {
  try {
    return globalThis.sessionStorage || null;
  } catch {
    return null;
  }
}

export function getToken() {
  const s = storage();
  return (s ? s.getItem(KEY) : memory) || '';
}

export function setToken(token) {
  const s = storage();
  const v = String(token || '').trim();
  if (s) {
    if (v) s.setItem(KEY, v);
    else s.removeItem(KEY);
  } else {
    memory = v || null;
  }
}

// Methods the server checks the token for (access.h: ChangesState).
export function changesState(method) {
  return ['POST', 'PUT', 'PATCH', 'DELETE'].includes(String(method).toUpperCase());
}

// fetch init headers for a request: Authorization only where the server asks for it, so GETs
// never carry the secret.
export function authHeaders(method, token = getToken()) {
  return token && changesState(method) ? { Authorization: `Bearer ${token}` } : {};
}

// A WebSocket path with ?token= added when a token is known.
export function withTokenQuery(path, token = getToken()) {
  if (!token) return path;
  return `${path}${path.includes('?') ? '&' : '?'}token=${encodeURIComponent(token)}`;
}

// fn({rejected}) -> Promise<string|null>: asks the person for a token (rejected: the token just
// tried was refused). null means they declined.
export function setTokenPrompt(fn) {
  prompt = fn;
}

// Asks once even if several requests hit a 401 together; resolves to the new token or null.
export function requestToken({ rejected = false } = {}) {
  if (!prompt) return Promise.resolve(null);
  if (!asking) {
    asking = Promise.resolve(prompt({ rejected }))
      .then((t) => {
        const v = String(t || '').trim();
        if (v) setToken(v);
        return v || null;
      })
      .finally(() => { asking = null; });
  }
  return asking;
}

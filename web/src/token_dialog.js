// The modal that asks for the server's bearer token. A native <dialog> opened with showModal():
// the browser moves focus into it, keeps Tab inside it and closes it on Escape, so it is usable
// from the keyboard alone; focus returns to where it was when the dialog closes.
import { h } from './dom.js';
import { getToken, setToken, setTokenPrompt } from './token.js';

export function installTokenDialog() {
  const input = h('input', { id: 'token-input', type: 'password', name: 'token', autocomplete: 'off', spellcheck: 'false', required: true, size: '28', 'aria-describedby': 'token-help token-error' });
  const error = h('p', { id: 'token-error', class: 'field-error', role: 'alert' });
  const help = h('p', { id: 'token-help', class: 'muted', text: 'This server was started with --token: starting, cancelling or deleting runs and live controls need its bearer token. It is kept for this browser tab only.' });
  const form = h('form', { method: 'dialog' },
    h('h2', { id: 'token-title', text: 'Access token required' }),
    help,
    h('label', { for: 'token-input', text: 'Bearer token' }), input, error,
    h('div', { class: 'dialog-actions' },
      h('button', { type: 'submit', class: 'btn primary', value: 'ok', text: 'Use token' }),
      h('button', { type: 'button', class: 'btn', 'data-action': 'token-cancel', text: 'Cancel' }),
      h('button', { type: 'button', class: 'btn danger', 'data-action': 'token-forget', text: 'Forget token' })));
  const dialog = h('dialog', { class: 'token-dialog', 'aria-labelledby': 'token-title', 'data-testid': 'token-dialog' }, form);
  document.body.append(dialog);
  const forget = form.querySelector('[data-action=token-forget]');
  form.querySelector('[data-action=token-cancel]').addEventListener('click', () => dialog.close(''));
  forget.addEventListener('click', () => { setToken(''); dialog.close(''); });

  const button = document.getElementById('token-button');
  const showButton = () => {
    if (!button) return;
    button.hidden = false;
    button.textContent = getToken() ? 'Token set' : 'Token…';
  };
  if (getToken()) showButton();

  const ask = ({ rejected = false } = {}) => new Promise((resolve) => {
    error.textContent = rejected ? 'The server refused that token.' : '';
    input.value = '';
    input.setAttribute('aria-invalid', rejected ? 'true' : 'false');
    forget.hidden = !getToken();
    dialog.addEventListener('close', () => {
      const ok = dialog.returnValue === 'ok' && input.value.trim() !== '';
      showButton();
      resolve(ok ? input.value.trim() : null);
    }, { once: true });
    dialog.returnValue = '';
    dialog.showModal();
    input.focus();
  });
  setTokenPrompt(ask);

  // The header button changes or forgets the token before the server has to ask.
  if (button) {
    button.addEventListener('click', async () => {
      const t = await ask();
      if (t) setToken(t);
      showButton();
    });
  }
}

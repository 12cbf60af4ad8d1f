// The controls of a running run: pause/resume, simulation speed, cancel, and the disturbance form
// (set a settable state to a value now). The commands go to the callbacks; setState shows what
// the server reports back.
import { h, fill, toast } from '../dom.js';

const PACE_SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10, 20];

export class LiveControls {
  // commands: {pace(speed), pause(), resume(), cancel(), disturb(set)}
  constructor(commands) {
    this.commands = commands;
    this.paused = false;
    this.el = h('div', { class: 'live-controls card', hidden: true, role: 'group', 'aria-label': 'Live run controls' });
  }

  show(run, settable = []) {
    // A second meta (the stream reopened with the token) keeps the controls, and the focus.
    if (this.pauseBtn && this.el.contains(this.pauseBtn)) {
      this.el.hidden = false;
      return;
    }
    const speedSel = h('select', { id: 'live-speed', 'aria-label': 'Simulation speed' },
      PACE_SPEEDS.map((s) => h('option', { value: String(s), selected: Number(run.speed ?? 1) === s, text: `${s}× real time` })));
    speedSel.addEventListener('change', () => this.commands.pace(Number(speedSel.value)));
    const pauseBtn = h('button', { type: 'button', class: 'btn', 'data-action': 'pause', text: 'Pause' });
    pauseBtn.addEventListener('click', () => {
      if (this.paused) this.commands.resume(); else this.commands.pause();
    });
    const cancelBtn = h('button', { type: 'button', class: 'btn danger', 'data-action': 'cancel', text: 'Cancel run' });
    cancelBtn.addEventListener('click', () => this.commands.cancel());
    this.pauseBtn = pauseBtn;
    fill(this.el,
      h('div', { class: 'live-row' }, pauseBtn, h('label', { for: 'live-speed', text: 'Speed' }), speedSel, cancelBtn,
        h('span', { class: 'live-state', 'data-testid': 'live-state', text: 'running' })),
      settable.length && run.mode === 'live' ? this.disturbForm(settable) : null,
    );
    this.el.hidden = false;
    if (run.mode !== 'live') {
      pauseBtn.hidden = true;
      speedSel.disabled = true;
    }
  }

  disturbForm(settable) {
    const stateSel = h('select', { id: 'disturb-state', 'aria-label': 'State to set' }, settable.map((n) => h('option', { value: n, text: n })));
    const valueIn = h('input', { id: 'disturb-value', type: 'text', inputmode: 'decimal', size: '8', 'aria-label': 'New value', placeholder: 'value' });
    const form = h('form', { class: 'disturb', 'aria-label': 'Disturbance' },
      h('span', { text: 'Set' }), stateSel, h('span', { text: 'to' }), valueIn,
      h('button', { type: 'submit', class: 'btn', text: 'now' }),
      h('span', { class: 'field-error', 'data-field': 'disturb' }));
    form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      const v = Number(valueIn.value.trim());
      const err = form.querySelector('.field-error');
      if (valueIn.value.trim() === '' || !Number.isFinite(v)) {
        err.textContent = 'must be a number';
        valueIn.setAttribute('aria-invalid', 'true');
        return;
      }
      err.textContent = '';
      valueIn.removeAttribute('aria-invalid');
      this.commands.disturb({ [stateSel.value]: v });
      toast(`Set ${stateSel.value} to ${v}`);
    });
    return form;
  }

  hide() {
    this.el.hidden = true;
  }

  // st: the stream state (paused, status, speed).
  setState(st) {
    this.paused = st.paused;
    if (this.pauseBtn) {
      this.pauseBtn.textContent = st.paused ? 'Resume' : 'Pause';
      this.pauseBtn.dataset.action = st.paused ? 'resume' : 'pause';
    }
    const ls = this.el.querySelector('[data-testid=live-state]');
    if (ls) ls.textContent = `${st.paused ? 'paused' : st.status || 'running'}${st.speed ? ` · ${st.speed}×` : ''}`;
    const sel = this.el.querySelector('#live-speed');
    if (sel && st.speed && document.activeElement !== sel) sel.value = String(st.speed);
  }
}

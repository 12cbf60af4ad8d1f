// The animation of the run's system (ball and plates, arm, unicycle: views/), or a note when the
// viewer has none for it.
import { createSystemView } from '../views/index.js';
import { h, fill } from '../dom.js';

export class SystemPanel {
  constructor() {
    this.el = h('div', { class: 'anim card', 'data-testid': 'animation' });
    this.view = null;
    this.system = null;
  }

  setData(system, run, store) {
    if (!this.view || this.system !== system) {
      if (this.view) this.view.destroy();
      this.system = system;
      this.view = createSystemView(system, this.el);
      if (!this.view) fill(this.el, h('p', { class: 'muted', text: `No animation for system "${system}".` }));
    }
    if (this.view) this.view.setData(run, store);
  }

  render(i) {
    if (this.view) this.view.render(i);
  }

  destroy() {
    if (this.view) this.view.destroy();
  }
}

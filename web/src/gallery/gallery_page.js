// The Gallery (#/gallery): the papers' figures reproduced, a card per catalogue entry with our
// plots and the claim checked against the latest stored result, in the catalogue's order. Every
// card's mark is read when the page opens (a few requests at a time); plots are drawn only for
// cards near the screen, so the page opens fast whatever the catalogue's size.
import { figures } from './gallery_api.js';
import { FigureCard } from './figure_card.js';
import { mapPool } from '../studies/fetch_pool.js';
import { measure } from '../perf.js';
import { h, fill } from '../dom.js';

const READS_IN_FLIGHT = 6;
// Cards this far below the screen are drawn already, so scrolling rarely meets an empty card.
const DRAW_AHEAD = '300px';

export class GalleryPage {
  // figure: an entry id to scroll to (#/gallery?figure=<id>, a link to one figure).
  constructor(root, { figure = null } = {}) {
    this.root = root;
    this.figure = figure;
    this.cards = [];
    this.openedAt = performance.now();
    this.tally = h('p', { class: 'gallery-tally', 'data-testid': 'gallery-tally', 'aria-live': 'polite' });
    this.runAllButton = h('button', { type: 'button', class: 'btn primary', 'data-action': 'run-all', text: 'Run all', onclick: () => this.runAll() });
    this.list = h('div', { class: 'gallery-list', 'data-testid': 'gallery-list' });
    fill(root,
      h('div', { class: 'page-head' }, h('h2', { text: 'Gallery' }), h('span', { class: 'spacer' }), this.runAllButton),
      h('p', { class: 'muted gallery-intro', text: 'The simulation figures of both papers, reproduced by rollout: each card shows our plot, the claim the figure makes and whether our latest stored result bears it out. Run an entry to reproduce it yourself.' }),
      this.tally,
      this.list);
    this.load().catch((e) => fill(this.list, h('div', { class: 'card error-text', role: 'alert', text: `Could not read the catalogue (/api/figures): ${e.message}` })));
  }

  async load() {
    const entries = await figures();
    measure('rollout:gallery-catalogue', this.openedAt);
    if (this.destroyed) return;
    this.cards = entries.map((e) => new FigureCard(e, { onChange: () => this.update() }));
    fill(this.list, this.cards.map((c) => c.el));
    if (!entries.length) this.list.append(h('p', { class: 'muted', text: 'The server lists no figures.' }));
    // an empty catalogue has nothing to observe
    this.observed = !this.cards.length;
    this.observer = new IntersectionObserver((seen) => {
      for (const s of seen) this.cardOf(s.target).setVisible(s.isIntersecting);
      this.observed = true;
      this.update();
    }, { rootMargin: `${DRAW_AHEAD} 0px` });
    for (const c of this.cards) this.observer.observe(c.el);
    this.scrollToFigure();
    this.root.dataset.figures = String(entries.length);
    await mapPool(this.cards, READS_IN_FLIGHT, (c) => c.load());
    measure('rollout:gallery-marks', this.openedAt);
    this.loaded = true;
    this.update();
  }

  scrollToFigure() {
    const target = this.cards.find((c) => c.entry.id === this.figure);
    if (target) target.el.scrollIntoView({ block: 'start' });
  }

  cardOf(el) {
    return this.cards.find((c) => c.el === el);
  }

  // The tally line, and data-ready once every mark is read and every card near the screen has
  // its plots (what the load-time test waits for).
  update() {
    const n = (s) => this.cards.filter((c) => c.state === s).length;
    const busy = n('queued') + n('running');
    this.tally.textContent = `${this.cards.length} figures: ${n('pass')} pass, ${n('fail')} fail, ${n('not-run')} not run yet${busy ? `, ${busy} running` : ''}${n('error') ? `, ${n('error')} unreadable` : ''}.`;
    // the first intersection report says which cards are near the screen
    const read = this.loaded && this.observed && this.cards.every((c) => c.state !== 'loading');
    const drawn = this.cards.every((c) => !c.visible || !c.result || c.result.running || c.el.dataset.plotted);
    if (read && drawn && !this.root.dataset.ready) {
      this.root.dataset.ready = 'true';
      this.root.dataset.openMs = String(Math.round(performance.now() - this.openedAt));
      // since the browser began loading the page: the whole wait when the gallery is opened first
      this.root.dataset.readyAt = String(Math.round(performance.now()));
      measure('rollout:gallery-ready', this.openedAt);
      // again: the cards above it have grown since, with their marks and plots
      this.scrollToFigure();
    }
  }

  // Runs every entry, one submission at a time: each card waits out a full queue (429) before
  // the next is sent, so the server's queue bounds what is in flight.
  async runAll() {
    this.runAllButton.disabled = true;
    const stop = () => this.destroyed;
    const follows = [];
    for (const c of this.cards) {
      if (stop()) break;
      if (c.state === 'queued' || c.state === 'running') continue;
      // the next entry is sent once this one is accepted (or refused for good)
      const rec = await c.submit({ stop });
      if (rec) follows.push(c.follow(rec, { stop }));
    }
    await Promise.all(follows);
    this.runAllButton.disabled = false;
  }

  destroy() {
    this.destroyed = true;
    if (this.observer) this.observer.disconnect();
    for (const c of this.cards) c.destroy();
  }
}

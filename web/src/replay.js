// Replay of a stored run: a time slider, play/pause and a playback speed. The controller owns a
// cursor time and calls onSeek(t) whenever it moves; while a run is still live it follows the
// newest sample until the user takes the slider.
const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 5, 10];

export class Timeline {
  constructor(container, onSeek) {
    this.onSeek = onSeek;
    this.t0 = 0;
    this.t1 = 0;
    this.t = 0;
    this.playing = false;
    this.follow = true;
    this.speed = 1;
    this.root = document.createElement('div');
    this.root.className = 'timeline';
    this.root.innerHTML = `
      <button type="button" class="btn play" aria-label="Play replay" data-action="play">▶ Play</button>
      <label class="visually-hidden" for="replay-slider">Replay time</label>
      <input id="replay-slider" class="slider" type="range" min="0" max="1000" step="1" value="0" aria-valuetext="t = 0 s">
      <output class="time" for="replay-slider">0.000 s</output>
      <label class="speed-label">Replay speed
        <select class="speed" aria-label="Replay speed">${SPEEDS.map((s) => `<option value="${s}"${s === 1 ? ' selected' : ''}>${s}×</option>`).join('')}</select>
      </label>
      <label class="follow-label"><input type="checkbox" class="follow" checked> follow live</label>`;
    container.append(this.root);
    this.btn = this.root.querySelector('.play');
    this.slider = this.root.querySelector('.slider');
    this.out = this.root.querySelector('.time');
    this.speedSel = this.root.querySelector('.speed');
    this.followBox = this.root.querySelector('.follow');
    this.btn.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    this.slider.addEventListener('input', () => {
      this.setFollow(false);
      this.seek(this.t0 + (this.t1 - this.t0) * (Number(this.slider.value) / 1000));
    });
    this.speedSel.addEventListener('change', () => (this.speed = Number(this.speedSel.value)));
    this.followBox.addEventListener('change', () => {
      this.setFollow(this.followBox.checked);
      if (this.follow) this.seek(this.t1);
    });
    this.setLive(false);
  }

  // Live runs show "follow live"; stored runs hide it.
  setLive(live) {
    this.live = live;
    this.root.querySelector('.follow-label').hidden = !live;
    if (!live) this.setFollow(false);
  }

  setFollow(f) {
    this.follow = f;
    this.followBox.checked = f;
  }

  // The data now span [t0, t1]; a following timeline jumps to the end.
  setRange(t0, t1) {
    this.t0 = t0;
    this.t1 = Math.max(t0, t1);
    if (this.follow) this.seek(this.t1, true);
    else this.updateSlider();
  }

  seek(t, quiet = false) {
    this.t = Math.max(this.t0, Math.min(this.t1, t));
    this.updateSlider();
    if (this.onSeek) this.onSeek(this.t, quiet);
  }

  updateSlider() {
    const f = this.t1 > this.t0 ? (this.t - this.t0) / (this.t1 - this.t0) : 0;
    this.slider.value = String(Math.round(f * 1000));
    this.out.textContent = `${this.t.toFixed(3)} s`;
    this.slider.setAttribute('aria-valuetext', `t = ${this.t.toFixed(3)} s`);
  }

  play() {
    if (this.t >= this.t1) this.seek(this.t0);
    this.setFollow(false);
    this.playing = true;
    this.btn.textContent = '❚❚ Pause';
    this.btn.setAttribute('aria-label', 'Pause replay');
    let last = performance.now();
    const step = (now) => {
      if (!this.playing) return;
      const dt = (now - last) / 1000;
      last = now;
      this.seek(this.t + dt * this.speed);
      if (this.t >= this.t1) {
        this.pause();
        return;
      }
      this.raf = requestAnimationFrame(step);
    };
    this.raf = requestAnimationFrame(step);
  }

  pause() {
    this.playing = false;
    cancelAnimationFrame(this.raf);
    this.btn.textContent = '▶ Play';
    this.btn.setAttribute('aria-label', 'Play replay');
  }

  destroy() {
    this.pause();
    this.root.remove();
  }
}

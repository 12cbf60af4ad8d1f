// Ball-plate animation (ball-plate.md sections 1, 2, 13): a top view of the lower plate with the
// ball (xb, yb), the upper plate's outline about its centre (xp, yp) turned by phi, the virtual
// centre (cx, cy) when the run has it, and the trajectories; beside it the ball in 3-D, its
// marked surface oriented by R = G(psi) E(u,v)^T so orientation control can be watched.
import { WorldCanvas, drawPath, drawCross, drawGrid, drawTimeLabel, GrowingBounds } from './canvas.js';
import { fitTransform, padBounds, rot2 } from '../transforms.js';
import { createBallView } from './ball3d.js';
import { overlayBounds, mergeBounds, drawOverlayPaths } from './path_view.js';

function paramNumber(run, names, fallback) {
  const p = (run && run.params) || {};
  for (const n of names) if (typeof p[n] === 'number' && p[n] > 0) return p[n];
  return fallback;
}

export class BallPlateView {
  constructor(container) {
    this.root = document.createElement('div');
    this.root.className = 'view-pair';
    container.append(this.root);
    const top = document.createElement('div');
    top.className = 'view-cell';
    const ball = document.createElement('div');
    ball.className = 'view-cell';
    this.root.append(top, ball);
    this.top = new WorldCanvas(top, { label: 'Top view of the lower plate: ball, upper plate and trajectories', keep: true });
    this.top.onResize = () => this.render(this.index);
    this.ball = createBallView(ball);
    this.bounds = new GrowingBounds();
    this.overlays = [];
    this.overlayBox = overlayBounds([], 'xb', 'yb');
    this.index = -1;
  }

  setData(run, store) {
    this.run = run;
    this.store = store;
    this.rho = paramNumber(run, ['rho_true', 'rho', 'rho_n'], 0.05);
    this.bounds.reset();
  }

  setOverlays(overlays) {
    this.overlays = overlays || [];
    this.overlayBox = overlayBounds(this.overlays, 'xb', 'yb');
  }

  render(index) {
    const s = this.store;
    if (!s || s.length === 0) return;
    const i = Math.max(0, Math.min(index, s.length - 1));
    this.index = i;
    const col = (n) => s.column(n);
    const xb = col('xb'), yb = col('yb'), xp = col('xp'), yp = col('yp'), phi = col('phi');
    const cx = col('cx'), cy = col('cy');
    const plateHalf = 3 * this.rho;  // the upper plate drawn as a 6 rho square about its centre
    const b = this.bounds.update(s, [[xb, yb], [xp, yp], [cx, cy]], s.length - 1, [[0, 0]]);
    const ob = mergeBounds(b, this.overlayBox);
    const grown = { xmin: ob.xmin - plateHalf, xmax: ob.xmax + plateHalf, ymin: ob.ymin - plateHalf, ymax: ob.ymax + plateHalf };
    const { width, height } = this.top;
    const T = fitTransform(padBounds(grown, 0.04, 4 * this.rho), width, height, 8);
    const ctx = this.top.begin();
    ctx.fillStyle = '#f4f1ea';
    ctx.fillRect(0, 0, width, height);
    drawGrid(ctx, T, width, height);
    // target: ball at the origin
    const [tx, ty] = T.toScreen(0, 0);
    drawCross(ctx, tx, ty, 6, '#2b8a3e');
    drawOverlayPaths(ctx, T, this.overlays, 'xb', 'yb', s.t[i]);
    drawPath(ctx, T, xp, yp, i, { color: '#e8590c', width: 1.2, dash: [4, 3], alpha: 0.8 });
    if (cx && cy) drawPath(ctx, T, cx, cy, i, { color: '#ae3ec9', width: 1, alpha: 0.6 });
    drawPath(ctx, T, xb, yb, i, { color: '#1c7ed6', width: 2 });
    // upper plate outline, turned by phi about (xp, yp)
    if (xp && yp) {
      const a = phi ? phi[i] : 0;
      ctx.save();
      ctx.strokeStyle = '#e8590c';
      ctx.fillStyle = 'rgba(232,89,12,0.07)';
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      [[1, 1], [-1, 1], [-1, -1], [1, -1]].forEach(([sx, sy], k) => {
        const [dx, dy] = rot2(a, sx * plateHalf, sy * plateHalf);
        const [px, py] = T.toScreen(xp[i] + dx, yp[i] + dy);
        if (k === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
      });
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
      // the plate's own x axis shows its rotation
      const [ax, ay] = rot2(a, plateHalf, 0);
      const [p0x, p0y] = T.toScreen(xp[i], yp[i]);
      const [p1x, p1y] = T.toScreen(xp[i] + ax, yp[i] + ay);
      ctx.beginPath();
      ctx.moveTo(p0x, p0y);
      ctx.lineTo(p1x, p1y);
      ctx.stroke();
      ctx.fillStyle = '#e8590c';
      ctx.beginPath();
      ctx.arc(p0x, p0y, 3.5, 0, 2 * Math.PI);
      ctx.fill();
      ctx.restore();
    }
    if (cx && cy && Number.isFinite(cx[i])) {
      const [vx, vy] = T.toScreen(cx[i], cy[i]);
      drawCross(ctx, vx, vy, 5, '#ae3ec9');
    }
    if (xb && yb) {
      const [bx, by] = T.toScreen(xb[i], yb[i]);
      ctx.save();
      ctx.fillStyle = 'rgba(28,126,214,0.85)';
      ctx.strokeStyle = '#0b4f8a';
      ctx.beginPath();
      ctx.arc(bx, by, Math.max(4, this.rho * T.scale), 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
      ctx.restore();
    }
    drawTimeLabel(ctx, s.t[i], width);
    legend(ctx, [['#1c7ed6', 'ball'], ['#e8590c', 'upper plate'], ...(cx ? [['#ae3ec9', 'virtual centre']] : []), ['#2b8a3e', 'target']]);
    const u = col('u'), v = col('v'), psi = col('psi');
    if (u && v && psi) this.ball.setAttitude(u[i], v[i], psi[i], s.t[i]);
  }

  destroy() {
    this.top.destroy();
    this.ball.destroy();
    this.root.remove();
  }
}

export function legend(ctx, items) {
  ctx.save();
  ctx.font = '11px system-ui, sans-serif';
  let y = 16;
  for (const [color, label] of items) {
    ctx.fillStyle = color;
    ctx.fillRect(10, y - 8, 10, 3);
    ctx.fillStyle = '#333';
    ctx.fillText(label, 26, y - 4);
    y += 14;
  }
  ctx.restore();
}

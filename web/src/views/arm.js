// Planar arm animation (tbg-arm-unicycle.md section 4.1): the links as a stick figure from the
// relative joint angles q1..qn and the link lengths (run.params.l, or fitted to ee_x, ee_y), the
// EE path so far, the target x* and, for the polar task, the pole P.
import { drawPath, drawCross, drawTimeLabel } from './canvas.js';
import { PathView } from './path_view.js';
import { padBounds, armPoints, inferLinkLengths } from '../transforms.js';
import { naturalCompare } from '../channels.js';
import { legend } from './ball_plate.js';

function vec2(p, names) {
  for (const n of names) {
    const v = p[n];
    if (Array.isArray(v) && v.length === 2 && v.every(Number.isFinite)) return v;
  }
  return null;
}

// Link lengths: a length-n `l` (or l1..ln) parameter, else a least-squares fit to the samples.
export function linkLengths(params, store, qNames) {
  const n = qNames.length;
  const p = params || {};
  if (Array.isArray(p.l) && p.l.length === n) return p.l;
  if (typeof p.l === 'number' && p.l > 0) return new Array(n).fill(p.l);
  const li = qNames.map((_, i) => p[`l${i + 1}`]);
  if (li.every((v) => typeof v === 'number' && v > 0)) return li;
  if (!store || !store.has('ee_x') || store.length < n) return null;
  const samples = [];
  const step = Math.max(1, Math.floor(store.length / 40));
  for (let i = 0; i < store.length; i += step) {
    samples.push({ q: qNames.map((q) => store.value(q, i)), ee: [store.value('ee_x', i), store.value('ee_y', i)] });
  }
  return inferLinkLengths(samples);
}

// The Cartesian target: x_target/x_star/target as a point, or the polar task's (phi*, d*) about P.
export function armTarget(params) {
  const p = params || {};
  const pole = vec2(p, ['P', 'pole']);
  const x = vec2(p, ['x_target', 'x_star', 'target', 'x_d', 'xd']);
  if (pole && x) return { pole, point: [pole[0] + x[1] * Math.cos(x[0]), pole[1] + x[1] * Math.sin(x[0])] };
  return { pole, point: x };
}

export class ArmView extends PathView {
  constructor(container) {
    super(container, { label: 'Arm stick figure, end-effector path and target', pathChannels: ['ee_x', 'ee_y'] });
  }

  setData(run, store) {
    super.setData(run, store);
    this.qNames = store.channels.map((c) => c.name).filter((n) => /^q\d+$/.test(n)).sort(naturalCompare);
    this.lengths = null;
    this.target = armTarget(run && run.params);
  }

  draw(i) {
    const s = this.store;
    if (!this.lengths || this.lengthsFrom < Math.min(s.length, 200)) {
      this.lengths = linkLengths(this.run && this.run.params, s, this.qNames);
      this.lengthsFrom = s.length;
    }
    const ex = s.column('ee_x'), ey = s.column('ee_y');
    const q = this.qNames.map((n) => s.value(n, i));
    const pts = this.lengths && q.every(Number.isFinite) ? armPoints(q, this.lengths) : null;
    const reach = this.lengths ? this.lengths.reduce((a, b) => a + b, 0) : 0;
    const extra = [[0, 0]];
    if (this.target.point) extra.push(this.target.point);
    if (this.target.pole) extra.push(this.target.pole);
    if (pts) extra.push(...pts);
    const b = this.bounds.update(s, [[ex, ey]], s.length - 1, extra);
    const { ctx, T, width } = this.frame(i, b, (bb) => padBounds(bb, 0.12, Math.max(0.2, reach * 0.3)));
    drawPath(ctx, T, ex, ey, i, { color: '#1c7ed6', width: 2 });
    if (this.target.pole) {
      const [px, py] = T.toScreen(...this.target.pole);
      ctx.fillStyle = '#ae3ec9';
      ctx.beginPath(); ctx.arc(px, py, 3.5, 0, 2 * Math.PI); ctx.fill();
    }
    if (this.target.point) {
      const [tx, ty] = T.toScreen(...this.target.point);
      drawCross(ctx, tx, ty, 7, '#2b8a3e', 2.5);
    }
    if (pts) {
      ctx.save();
      ctx.lineCap = 'round';
      ctx.lineJoin = 'round';
      ctx.strokeStyle = '#343a40';
      ctx.lineWidth = 7;
      ctx.beginPath();
      pts.forEach(([x, y], k) => {
        const [sx, sy] = T.toScreen(x, y);
        if (k === 0) ctx.moveTo(sx, sy); else ctx.lineTo(sx, sy);
      });
      ctx.stroke();
      ctx.fillStyle = '#fff';
      ctx.strokeStyle = '#343a40';
      ctx.lineWidth = 2;
      pts.forEach(([x, y], k) => {
        const [sx, sy] = T.toScreen(x, y);
        ctx.beginPath();
        ctx.arc(sx, sy, k === 0 ? 7 : 4.5, 0, 2 * Math.PI);
        ctx.fill();
        ctx.stroke();
      });
      const [bx, by] = T.toScreen(0, 0);
      ctx.fillStyle = '#495057';
      ctx.fillRect(bx - 14, by + 7, 28, 5);
      ctx.restore();
    } else if (ex) {
      const [sx, sy] = T.toScreen(ex[i], ey[i]);
      ctx.fillStyle = '#343a40';
      ctx.beginPath(); ctx.arc(sx, sy, 5, 0, 2 * Math.PI); ctx.fill();
    }
    drawTimeLabel(ctx, s.t[i], width);
    legend(ctx, [['#343a40', `${this.qNames.length}-link arm`], ['#1c7ed6', 'EE path'], ['#2b8a3e', 'target x*'], ...(this.target.pole ? [['#ae3ec9', 'pole P']] : [])]);
  }
}

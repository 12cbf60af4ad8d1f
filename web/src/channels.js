// Channel selection and grouping: which channels share a plot, in the spirit of the papers'
// figures (ball-plate.md section 13, tbg-arm-unicycle.md section 7). Channels this table does not
// know are grouped by unit, so a new controller is plotted with no code here. Pure: no DOM.

// One entry per plot: a title and the channels it may show (absent ones are skipped); a regular
// expression matches indexed families such as q1..qn.
const GROUPS = {
  ball_plate: [
    { id: 'ball', title: 'Ball position (xb, yb)', names: ['xb', 'yb'] },
    { id: 'plate', title: 'Upper plate (xp, yp)', names: ['xp', 'yp'] },
    { id: 'phi', title: 'Plate rotation phi', names: ['phi'] },
    { id: 'attitude', title: 'Ball attitude (u, v, psi)', names: ['u', 'v', 'psi'] },
    { id: 'att_err', title: 'Attitude error', names: ['att_err'] },
    { id: 'inputs', title: 'Inputs (plate velocity)', names: ['xp_dot', 'yp_dot'] },
    { id: 'phi_dot', title: 'Input phi_dot', names: ['phi_dot'] },
    { id: 'time_state', title: 'Time state (tau, tau_ref, eta)', names: ['tau', 'tau_ref', 'eta'] },
    { id: 'errors', title: 'Errors (e_c, e_u, e_phys)', names: ['e_c', 'e_u', 'e_phys'] },
    { id: 'coord', title: 'Coordinate angle A', names: ['coord_angle'] },
    { id: 'centre', title: 'Virtual centre (cx, cy)', names: ['cx', 'cy'] },
    { id: 'phase', title: 'Phase', names: ['phase'] },
  ],
  arm: [
    { id: 'ee', title: 'End effector (ee_x, ee_y)', names: ['ee_x', 'ee_y'] },
    { id: 'task', title: 'Task coordinates', names: ['task1', 'task2'] },
    { id: 'q', title: 'Joint angles q', match: /^q\d+$/ },
    { id: 'dq', title: 'Joint rates dq', match: /^dq\d+$/ },
    { id: 'tau', title: 'Joint torques tau', match: /^tau\d+$/ },
    { id: 'speed', title: 'EE speed', names: ['ee_speed'] },
    { id: 'qdot_sq', title: 'Sum of squared joint rates', names: ['qdot_sq'] },
    { id: 'subtask', title: 'Subtask potentials (Q2, Q3)', names: ['Q2', 'Q3'] },
    { id: 'tbg', title: 'Time base generator xi', names: ['xi', 'xi_dot'] },
    { id: 'tbg_a', title: 'TBG gain a, s', names: ['a', 's'] },
    { id: 'phase', title: 'Phase', names: ['phase'] },
  ],
  unicycle: [
    { id: 'pose', title: 'Position (x, y)', names: ['x', 'y'] },
    { id: 'theta', title: 'Heading theta', names: ['theta'] },
    { id: 'v', title: 'Linear velocity v', names: ['v'] },
    { id: 'w', title: 'Angular velocity w', names: ['w'] },
    { id: 'polar', title: 'Polar coordinates (r, alpha)', names: ['r', 'alpha'] },
    { id: 'b1', title: 'b1', names: ['b1'] },
    { id: 'tbg', title: 'Time base generator xi', names: ['xi', 'xi_dot'] },
    { id: 'tbg_a', title: 'TBG gain a, s', names: ['a', 's'] },
    { id: 'phase', title: 'Phase', names: ['phase'] },
  ],
};

// The plots shown first for each system (the rest are a click away).
const DEFAULT_VISIBLE = {
  ball_plate: ['ball', 'plate', 'attitude', 'inputs', 'time_state', 'errors'],
  arm: ['ee', 'q', 'speed', 'qdot_sq', 'subtask', 'tbg'],
  unicycle: ['pose', 'theta', 'v', 'w', 'polar', 'tbg'],
};

// "ball_plate.position" -> "ball_plate"; "arm3.manipulability" -> "arm"; falls back to the
// run's own `system` field when given.
export function systemOf(scenarioOrRun) {
  if (scenarioOrRun && typeof scenarioOrRun === 'object') {
    if (scenarioOrRun.system) return normalizeSystem(scenarioOrRun.system);
    return systemOf(scenarioOrRun.scenario || scenarioOrRun.id || '');
  }
  const head = String(scenarioOrRun || '').split('.')[0];
  return normalizeSystem(head);
}

function normalizeSystem(s) {
  const v = String(s).toLowerCase();
  if (v.startsWith('ball')) return 'ball_plate';
  if (v.startsWith('arm')) return 'arm';
  if (v.startsWith('unicycle')) return 'unicycle';
  return v;
}

// channels: [{name, unit}] including "t". Returns [{id, title, names, unit, visible}] covering
// every channel except t exactly once.
export function groupChannels(system, channels) {
  const present = channels.map((c) => c.name).filter((n) => n !== 't');
  const unitOf = new Map(channels.map((c) => [c.name, c.unit || '']));
  const used = new Set();
  const groups = [];
  const visible = new Set(DEFAULT_VISIBLE[normalizeSystem(system)] || []);
  for (const g of GROUPS[normalizeSystem(system)] || []) {
    const names = g.match
      ? present.filter((n) => g.match.test(n) && !used.has(n)).sort(naturalCompare)
      : g.names.filter((n) => present.includes(n) && !used.has(n));
    if (!names.length) continue;
    names.forEach((n) => used.add(n));
    groups.push({ id: g.id, title: g.title, names, unit: commonUnit(names, unitOf), visible: visible.has(g.id) });
  }
  // Anything else: one plot per unit, in channel order.
  const byUnit = new Map();
  for (const n of present) {
    if (used.has(n)) continue;
    const u = unitOf.get(n);
    if (!byUnit.has(u)) byUnit.set(u, []);
    byUnit.get(u).push(n);
  }
  for (const [u, names] of byUnit) {
    groups.push({ id: `unit:${u}`, title: `${names.join(', ')}${u ? ` [${u}]` : ''}`, names, unit: u, visible: groups.length < 4 });
  }
  if (!groups.some((g) => g.visible)) groups.slice(0, 4).forEach((g) => (g.visible = true));
  return groups;
}

function commonUnit(names, unitOf) {
  const units = [...new Set(names.map((n) => unitOf.get(n)))];
  return units.length === 1 ? units[0] : units.join(', ');
}

export function naturalCompare(a, b) {
  return a.localeCompare(b, 'en', { numeric: true });
}

// Channels present in every store (compare view): names in the first store's order.
export function commonChannels(channelLists) {
  if (!channelLists.length) return [];
  const rest = channelLists.slice(1).map((l) => new Set(l.map((c) => c.name)));
  return channelLists[0].filter((c) => rest.every((s) => s.has(c.name)));
}

// The 2-D path of a system, for the animation and the comparison overlay.
export function pathChannels(system) {
  switch (normalizeSystem(system)) {
    case 'ball_plate': return ['xb', 'yb'];
    case 'arm': return ['ee_x', 'ee_y'];
    case 'unicycle': return ['x', 'y'];
    default: return null;
  }
}

// Event types the plots mark, with a colour each.
export const EVENT_STYLE = {
  reversal: { color: '#d9480f', label: 'reversal' },
  coordinate_change: { color: '#7048e8', label: 'coord. change' },
  disturbance: { color: '#c2255c', label: 'disturbance' },
  terminal_hold: { color: '#2b8a3e', label: 'terminal hold' },
  t_f_reached: { color: '#1971c2', label: 't_f' },
  stop: { color: '#495057', label: 'stop' },
  numerical_failure: { color: '#e03131', label: 'failure' },
};

export function eventStyle(type) {
  return EVENT_STYLE[type] || { color: '#868e96', label: type };
}

// Summary keys are snake_case figures of merit; show them as words with the number formatted.
export function formatNumber(v, digits = 4) {
  if (v === null || v === undefined) return '—';
  if (typeof v !== 'number') return String(v);
  if (!Number.isFinite(v)) return String(v);
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(digits - 1).replace(/\.?0+e/, 'e');
  return Number(v.toPrecision(digits)).toString();
}

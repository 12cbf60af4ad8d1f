// One broken variant per gallery entry: a parameter change under which the entry's claim must
// NOT hold. The CI test runs each and asserts that its checks fail, so a check that would also
// pass for a mistuned or wrong controller is caught. Every entry needs one (the shape test says
// so). `why` is what changes, from the model notes.
export const MUTANTS = {
  'ball_plate.position': { params: { L: 3 }, why: 'a 3 rad stroke instead of 5 contracts less per cycle (ball-plate.md section 4): no stop at 20 s' },
  'ball_plate.orientation': { params: { alpha: 0 }, why: 'no prescribed degree of stability: slower per cycle, the timeline stretches' },
  'ball_plate.simultaneous': { params: { alpha: 0 }, why: 'pure LQ is slow in simultaneous control (section 10: 1.1e-3 at 35 s)' },
  'ball_plate.radius_error': { params: { rho_true: 0.15 }, why: 'a ball three times the nominal radius instead of 1.5 times' },
  'ball_plate.perturbed': { params: { Ts: 0.01 }, why: 'a 10 ms control period raises the noise floor (section 9: up to 6e-2)' },
  'ball_plate.robustness_map': { params: { Ts: 0.01 }, why: 'a 10 ms control period moves the boundary to lower noise' },
  'tbg.tbg.convergence_time': { params: { gamma_mode: 'paper' }, why: "gamma from eq. (8) ignores eps: xi reaches 0 early (tbg-arm-unicycle.md 2.2)" },
  'tbg.tbg.power': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): early arrival, 5.4 % for beta = 0.75' },
  'tbg.arm3.no_subtask': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): the bell peaks at 1.93 s with 1.545 m/s (section 4.5)' },
  'tbg.arm3.joint1_target': { params: { k_c: 0 }, why: 'no subtask weight: Q2 is not descended' },
  'tbg.arm3.manipulability': { params: { k_c: 0 }, why: 'no subtask weight: the manipulability is not raised' },
  'tbg.arm4.polar_circle': { params: { k_c: 0 }, why: 'no subtask weight: manipulability ends at 0.181, minimum 0.1158 (section 4.5)' },
  'tbg.unicycle.straight': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): peak 26.22 m/s at 0.446 s for t_f = 1 (section 5.5)' },
  'tbg.unicycle.circle_starts': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): every speed scaled by 1.057' },
  'tbg.unicycle.beta_family': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): earlier, higher peaks' },
  'tbg.unicycle.p_family': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): earlier, higher peaks' },
  'tbg.unicycle.canudas_de_wit': { params: { k1: 6.48 }, why: 'k1 10 % lower: a_arc(1 s) and v(0) change' },
  'tbg.unicycle.disturbance': { params: { gamma_mode: 'paper' }, why: 'gamma from eq. (8): a different state at the jump' },
};

// The entry with the mutant's parameters merged into its request (run or study fixed params).
export function mutate(entry, mutant) {
  const e = structuredClone(entry);
  const body = e.run || e.study;
  body.params = { ...(body.params || {}), ...mutant.params };
  return e;
}

// The per-system animation for a run (ARCHITECTURE.md: the viewer draws a system from its
// channel layout plus a small drawing module per system).
import { BallPlateView } from './ball_plate.js';
import { ArmView } from './arm.js';
import { UnicycleView } from './unicycle.js';

const VIEWS = { ball_plate: BallPlateView, arm: ArmView, unicycle: UnicycleView };

export function createSystemView(system, container) {
  const View = VIEWS[system];
  return View ? new View(container) : null;
}

// Whether the system's view may be made before the run's rows are in (View.buildsBeforeData).
export function viewBuildsBeforeData(system) {
  return !!(VIEWS[system] && VIEWS[system].buildsBeforeData);
}

// The per-system animation for a run (ARCHITECTURE.md: the viewer draws a system from its
// channel layout plus a small drawing module per system).
import { BallPlateView } from './ball_plate.js';
import { ArmView } from './arm.js';
import { UnicycleView } from './unicycle.js';

export function createSystemView(system, container) {
  switch (system) {
    case 'ball_plate': return new BallPlateView(container);
    case 'arm': return new ArmView(container);
    case 'unicycle': return new UnicycleView(container);
    default: return null;
  }
}

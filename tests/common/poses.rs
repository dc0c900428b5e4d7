//! Every agent's pose at every recorded step, read from the run as
//! trajectory.csv has it, for tests that judge motion from positions.

use vigil::sim::StepView;
use vigil::sim::run::Observer;

/// One agent's pose: x, y (m), θ (rad).
pub type Pose = (f64, f64, f64);

/// Every recorded step's time (s) and poses, by agent.
#[derive(Default)]
pub struct Poses(pub Vec<(f64, Vec<Pose>)>);

impl Observer for Poses {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        let poses = (0..view.x.len()).map(|i| (view.x[i], view.y[i], view.heading.angle(i))).collect();
        self.0.push((view.time, poses));
        Ok(())
    }
}

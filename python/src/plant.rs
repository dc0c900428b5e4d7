//! The plant a `Simulation` or one copy of a `VectorSimulation` steps:
//! either of the core's plants behind one interface (the kinematic plant
//! with its probe, which counts overlaps as contacts as the physics plant
//! counts touches).

use vigil::control::{Controller, TeamView};
use vigil::formation::{AgentState, Controls, LeaderState, PointState};
use vigil::sim::run::{check_controller, kinematic_plant_with, physics_plant_with};
use vigil::sim::{KinematicPlant, KinematicProbe, PhysicsPlant, PlantKind, StepSink, StepView};
use vigil::world::Scenario;

/// The last step's coverage and contacts, for rewards.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct LastStep {
    /// Whether some footprint held the target after it (None: no target
    /// or no sensor).
    pub covered: Option<bool>,
    /// Contacts that started in it.
    pub contacts: u64,
}

impl StepSink for LastStep {
    fn record(&mut self, v: &StepView<'_>) {
        self.covered = v.covered();
        self.contacts = v.contacts_started;
    }
}

pub(crate) enum Plant {
    Physics { plant: Box<PhysicsPlant> },
    Kinematic { plant: Box<KinematicPlant>, probe: Box<KinematicProbe>, dt: f64 },
}

impl Plant {
    /// `scenario`'s plant of `kind`, driven by `controller` when given.
    pub(crate) fn build(
        scenario: &Scenario,
        kind: PlantKind,
        controller: Option<Box<dyn Controller>>,
    ) -> Result<Self, String> {
        Ok(match kind {
            PlantKind::Physics => Plant::Physics {
                plant: Box::new(
                    physics_plant_with(scenario, controller).map_err(|e| format!("cannot build the plant: {e}"))?,
                ),
            },
            PlantKind::Kinematic => {
                check_controller(scenario, controller.is_some()).map_err(|e| format!("cannot build the plant: {e}"))?;
                let (plant, probe) = kinematic_plant_with(scenario, controller);
                Plant::Kinematic { plant: Box::new(plant), probe: Box::new(probe), dt: scenario.dt }
            }
        })
    }

    /// One step: the plant's controller (`None`) or `controls`, then the
    /// state reached recorded into `sink`.
    pub(crate) fn step(&mut self, controls: Option<&[Controls]>, sink: &mut impl StepSink) {
        match self {
            Plant::Physics { plant } => {
                match controls {
                    None => plant.step(),
                    Some(c) => plant.step_with_controls(c),
                }
                plant.record(sink);
            }
            Plant::Kinematic { plant, probe, dt } => {
                match controls {
                    None => plant.step(*dt),
                    Some(c) => plant.step_with_controls(*dt, c),
                }
                probe.record(plant, sink);
            }
        }
    }

    /// Records the state now into `sink` without a step (t = 0, or the last
    /// state of a run stopped between recorded steps): the kinematic
    /// probe's contact bookkeeping is left as it was.
    pub(crate) fn record_now(&mut self, sink: &mut impl StepSink) {
        match self {
            Plant::Physics { plant } => plant.record(sink),
            Plant::Kinematic { plant, probe, .. } => (**probe).clone().record(plant, sink),
        }
    }

    pub(crate) fn len(&self) -> usize {
        match self {
            Plant::Physics { plant } => plant.len(),
            Plant::Kinematic { plant, .. } => plant.len(),
        }
    }

    /// s
    pub(crate) fn time(&self) -> f64 {
        match self {
            Plant::Physics { plant } => plant.time(),
            Plant::Kinematic { plant, .. } => plant.time(),
        }
    }

    pub(crate) fn steps(&self) -> u64 {
        match self {
            Plant::Physics { plant } => plant.steps(),
            Plant::Kinematic { plant, dt, .. } => (plant.time() / *dt).round() as u64,
        }
    }

    /// The paper's law for every agent now, before the limits.
    pub(crate) fn law_controls(&self) -> Vec<Controls> {
        match self {
            Plant::Physics { plant } => plant.law_commands(),
            Plant::Kinematic { plant, .. } => plant.law_commands(),
        }
    }

    /// The team's view now from the truth, agents seeing `sensing_range` m.
    pub(crate) fn team_view<R>(&self, sensing_range: f64, f: impl FnOnce(&TeamView<'_>) -> R) -> R {
        match self {
            Plant::Physics { plant } => plant.team_view(sensing_range, f),
            Plant::Kinematic { plant, dt, .. } => plant.team_view(sensing_range, *dt, f),
        }
    }

    /// Agent `i`'s state and turn rate ω (rad/s) now.
    pub(crate) fn agent(&self, i: usize) -> (AgentState, f64) {
        match self {
            Plant::Physics { plant } => (plant.agent(i), plant.turn_rate(i)),
            Plant::Kinematic { plant, .. } => (plant.agent(i), plant.turn_rate(i)),
        }
    }

    /// Which agents are alive now.
    pub(crate) fn alive(&self) -> Vec<bool> {
        let ring = match self {
            Plant::Physics { plant } => plant.ring(),
            Plant::Kinematic { plant, .. } => plant.ring(),
        };
        (0..self.len()).map(|i| ring.lives(i)).collect()
    }

    /// The target's true state now (None without a target).
    pub(crate) fn target_state(&self) -> Option<PointState> {
        match self {
            Plant::Physics { plant } => plant.target_state(),
            Plant::Kinematic { plant, .. } => plant.target_state(),
        }
    }

    pub(crate) fn leader_state(&self) -> LeaderState {
        match self {
            Plant::Physics { plant } => plant.leader_state(),
            Plant::Kinematic { plant, .. } => plant.leader_state(),
        }
    }
}

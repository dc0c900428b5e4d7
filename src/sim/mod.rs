//! The plants (exact kinematic RK4 and Rapier physics), the step loop and metrics.
//!
//! | module | holds |
//! | --- | --- |
//! | `agent_view` | what the law and a controller read of a plant's agents |
//! | [`pipeline`] | the one control pipeline both plants run: events → sensing → law → period and latency → safety → limits → actuators |
//! | [`kinematic`] | eq. (1) integrated exactly (RK4), the ground truth |
//! | [`physics`] | agents as Rapier bodies with actuators, no-slip, footprints and proximity |
//! | [`drive`] | the drive train both plants share: unicycle or differential, its force, torque and wheel bounds |
//! | [`evader`] | an evading target's decisions, steered into its shared path each step |
//! | [`rate_loop`] | the turn-rate loop both plants share: bounded dω/dt, exact heading |
//! | `own_controller` | a controller of the user's own at stage 4: the team's view gathered at a tick, its commands held |
//! | `law_plan` | the law's commands and errors for the whole team, planned in one pass |
//! | [`parallel`] | per-agent passes on every core, with one thread's bits |
//! | [`noise`] | Gaussian errors on what each agent's law reads of itself, one stream per agent |
//! | [`obstacle_shape`] | an obstacle as parry's shapes: the physics plant's colliders, what sight is cast against |
//! | [`sight`] | line of sight: obstacles and robots between a sensor and the target |
//! | [`sensing`] | detections of the target and the team's estimate, with `[tracking]` |
//! | [`team_estimates`] | each agent's own estimate, fused with its neighbours' over the radio (`fusion` "local" or "ci") |
//! | [`timing`] | the controller's period and latency: commands held and delayed |
//! | [`metrics`] | the summary metrics, accumulated step by step |
//! | [`safety`] | the safety filter between the controller and the actuators, with `[safety]` |
//! | [`ring`] | the live ring under events: failures, blind sensors, joins, respacing |
//! | [`coast`] | a failed agent's command: braking by rolling resistance |
//! | [`constants`] | physical constants the plants and the ring share |
//! | [`run`] | a scenario run on either plant, with an observer for outputs |

mod agent_view;
pub mod coast;
pub mod constants;
pub mod drive;
pub mod evader;
pub mod kinematic;
mod law_plan;
pub mod metrics;
pub mod noise;
pub mod obstacle_shape;
mod own_controller;
pub mod parallel;
pub mod physics;
pub mod pipeline;
pub mod rate_loop;
pub mod ring;
pub mod run;
pub mod safety;
pub mod sensing;
pub mod sight;
pub mod team_estimates;
pub mod timing;

pub use kinematic::KinematicPlant;
pub use metrics::{Headings, KinematicProbe, MetricsRecorder, StepSink, StepView, Summary};
pub use physics::PhysicsPlant;
pub use run::{Observer, PlantKind, RunError};

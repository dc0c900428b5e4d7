//! Navigation tasks: each agent to its own goal, the task the safety
//! filter is measured on against ORCA (issue 25), beside the formation.
//!
//! | module | holds |
//! | --- | --- |
//! | [`goal_law`] | the built-in go-to-goal unicycle law (`[navigation] law = "goal"`) |
//! | [`scenario`] | generated tasks: the antipodal swap, two groups crossing; seeded start jitter |
//!
//! A world with `[navigation]` (or `[scenario]`) has no formation. Inside,
//! its goals are held as fixed slots around a fixed pair of leaders (the
//! slot point of agent i *is* its goal), so the plants, events, replay and
//! studies carry them unchanged; only the law (stage 4 of the pipeline)
//! and the metrics (`sim::metrics::arrival`) differ. Pure math: no engine
//! types, no I/O.

pub mod goal_law;
pub mod scenario;

pub use goal_law::GoalLaw;
pub use scenario::{Start, antipodal, closest_pair, crossing, jitter};

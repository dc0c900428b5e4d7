//! The safety filter's mathematics: each agent's barrier constraints, the
//! problem of the command nearest the law's that meets them, and its exact
//! solver. Pure: no engine types, no I/O. The plants gather each agent's
//! neighbours, obstacles and the target ([`crate::sim::safety`]).
//!
//! | module | holds |
//! | --- | --- |
//! | [`barrier`] | exponential control barrier constraints on surface distances, affine in (ω, u) |
//! | [`obstacle`] | the filter's obstacle [`Shape`](obstacle::Shape), a circle or a box, and its nearest point as a barrier's other side |
//! | [`deadlock`] | agents held still face to face: detected, counted, broken by a detour to the right |
//! | [`filter`] | one agent's filter: the norm, the limits' box, pruning, the braking fallback |
//! | [`qp`] | the command nearest the law's that meets linear constraints: exact, in closed form for two variables |

pub mod barrier;
pub mod deadlock;
pub mod filter;
pub mod obstacle;
pub mod qp;

pub use barrier::{Agent, Other, constraint, shared};
pub use filter::{Bounds, Decision, Neighbours, Settings, Verdict, Workspace, capability, decide};
pub use qp::{Constraint, Solution, box_constraints, solve};

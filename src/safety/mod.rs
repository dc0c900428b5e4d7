//! The safety filter's mathematics (issue 15, in progress): the per-agent
//! problem and its exact solver. Pure: no engine types, no I/O.
//!
//! | module | holds |
//! | --- | --- |
//! | [`barrier`] | exponential control barrier constraints on surface distances, affine in (ω, u) |
//! | [`qp`] | the command nearest the law's that meets linear constraints: exact, in closed form for two variables |
//!
//! The filter in the plants (neighbours, obstacles' nearest points, the
//! fallback when nothing is feasible) is not built yet; `[safety]` is not read.

pub mod barrier;
pub mod qp;

pub use barrier::{Agent, Other, constraint};
pub use qp::{Constraint, Solution, box_constraints, solve};

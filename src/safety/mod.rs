//! The safety filter's mathematics (issue 15, in progress): the per-agent
//! problem and its exact solver. Pure: no engine types, no I/O.
//!
//! | module | holds |
//! | --- | --- |
//! | [`qp`] | the command nearest the law's that meets linear constraints: exact, in closed form for two variables |
//!
//! The barrier constraints themselves (agents, obstacles, the target) and
//! the filter in the plants are not built yet; `[safety]` is not read.

pub mod qp;

pub use qp::{Constraint, Solution, box_constraints, solve};

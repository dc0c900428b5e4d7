//! Vigil: formation control of nonholonomic ground robots by two virtual
//! leaders, and cooperative surveillance of a moving target with the
//! formation, simulated on the Rapier engine.
//!
//! Data flows one way through the layers:
//!
//! | module | holds |
//! | --- | --- |
//! | [`geometry`] | angle wrapping, the paper's ∠, 2-D helpers |
//! | [`small_angle`] | sin, cos, tan and atan of a step's small turn angles, by series |
//! | [`formation`] | virtual leaders, slots, formation errors, the feedback-linearization law |
//! | [`surveillance`] | sensor footprints, separation angle β, feasible regions, ring sizing |
//! | [`navigation`] | navigation tasks: the go-to-goal law, generated antipodal and crossing tasks, start jitter |
//! | [`control`] | controllers of your own: the `Controller` trait and the team's view it reads; the built-in laws as controllers |
//! | [`safety`] | the safety filter: barrier constraints, the per-agent problem and its exact solver, deadlocks; its own obstacle shapes |
//! | [`tracking`] | detections, target motion models, the shared estimate (EKF), per-agent estimates fused by covariance intersection |
//! | [`comms`] | the team's radio: links by range or complete, line of sight, drops, latency, broadcast period |
//! | [`world`] | the TOML world file, validation, the typed scenario |
//! | [`sim`] | the one control pipeline both plants run, the kinematic and Rapier plants (plumbing: read-back and actuation), the drive train they share, the step loop, metrics |
//! | [`fs`] | file-system helpers below every layer that writes (syncing a folder) |
//! | [`study`] | studies: points, parallel runs, the journal, shards |
//! | [`report`] | trajectory CSV, summary JSON, SVG figure |
//! | [`cli`] | the `vigil` commands behind `main.rs`'s flags |
//!
//! `formation`, `surveillance`, `tracking`, `comms` and `safety` are pure math: no
//! engine types, no I/O, and no import from `world` (they take their own
//! types). The house rules (DESIGN.md): one idea per file, a file past
//! ~500 lines says why in its first lines (`// size: …`), no two files
//! import each other, no arrow up a layer; `tests/source_sizes.rs` checks
//! the sizes and the circles.

pub mod cli;
pub mod comms;
pub mod control;
pub mod formation;
pub mod fs;
pub mod geometry;
pub mod navigation;
pub mod report;
pub mod rng;
pub mod safety;
pub mod sim;
pub mod small_angle;
pub mod study;
pub mod surveillance;
pub mod tracking;
pub mod world;

//! Knowing the target only by seeing it: the detection model, target
//! motion models and the team's shared filter. Pure math on nalgebra: no
//! engine types, no I/O.
//!
//! Each step, every agent whose footprint holds the target measures its
//! range and bearing ([`detection`]); the detections travel `latency` to
//! one shared extended Kalman filter ([`filter`]) on a motion model
//! ([`model`]), which fuses each at the time it was taken ([`tracker`]).
//! VL1 rides on the estimate; when nobody sees the target it is predicted
//! only, and its covariance grows.
//!
//! | module | holds |
//! | --- | --- |
//! | [`detection`] | range and bearing with noise, losses, the measurement Jacobian |
//! | [`model`] | constant velocity and constant turn: propagation, Jacobian, process noise |
//! | [`filter`] | the EKF (prediction here, Joseph-form update by `adskalman`), NEES, the σ ellipse |
//! | [`fusion`] | covariance intersection: two estimates with unknown correlation, fused consistently |
//! | [`tracker`] | detections in flight and the estimate now, exact under latency |

pub mod detection;
pub mod filter;
pub mod fusion;
pub mod model;
pub mod tracker;

pub use detection::{Detection, DetectionModel, range_bearing};
pub use filter::{Ekf, ModelKind, Prior, PriorSigma, TargetFilter, ellipse};
pub use fusion::Criterion;
pub use model::{ConstantTurn, ConstantVelocity, MotionModel};
pub use tracker::{Fusion, Tracker, TrackerConfig, TrackingSpec};

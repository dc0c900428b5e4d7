//! The team's radio (`[communication]`): who can hear whom, and what
//! arrives when. Pure: positions in, deliveries out; no engine types.
//!
//! Every `period` each live agent broadcasts once (its estimate of the
//! target, in Vigil's use). A broadcast reaches each other live agent it
//! has a link to, unless the message is dropped, `latency` later, in whole
//! steps:
//!
//! - **links** ([`links`]) are decided at the broadcast's step from the true
//!   positions: every pair within `range` (`topology = "range"`), or every
//!   pair (`"complete"`); with `line_of_sight` a pair whose segment an
//!   obstacle cuts has none;
//! - **drops** are drawn per message, from a counter-based stream keyed by
//!   the world's seed, the sender, the receiver and the step
//!   ([`radio::dropped`]): the same link at the same step has the same fate
//!   in a world of 6 agents or of 1,000, on either plant;
//! - **latency**: a message broadcast at step s arrives at step s + L.
//!
//! | module | holds |
//! | --- | --- |
//! | [`links`] | the links among the agents now: range (a uniform grid) or complete, line of sight |
//! | [`radio`] | broadcasts, drops, messages in flight, deliveries, and the counts the metrics read |

pub mod links;
pub mod radio;

pub use links::{Links, Topology};
pub use radio::{Delivery, Radio, RadioSpec};

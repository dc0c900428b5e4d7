//! `replay.html`: one self-contained page that plays a run back in a
//! browser, with no network.
//!
//! - [`recorder`] watches the run (an [`Observer`](crate::sim::Observer)
//!   beside the CSV and the figure) and keeps quantised frames: agents at
//!   1 mm and 0.1°, their speed, turn rate and errors, status bits (sees the
//!   target, the safety filter's code, failed), the target, the estimate
//!   and its 2σ ellipse, VL1 and VL2, and the contacts as they start.
//! - [`encode`] turns them into delta-coded zigzag varint streams.
//! - [`page`] embeds the streams (base64, in one JSON document) in the
//!   viewer: `page.html`, `app.css` and the script parts in `app/` (data,
//!   view, draw, readouts, strip, controls, setup), a canvas app with a
//!   timeline, the coverage strip, layers and hover details.
//!
//! Size: every recorded frame is kept while frames × agents ≤
//! [`recorder::MAX_AGENT_FRAMES`]; above it every k-th (the page says so).
//! An agent-frame takes about 12 bytes against trajectory.csv's 100–150,
//! so the page stays well under the CSV's size.

pub mod encode;
pub mod page;
pub mod recorder;

pub use page::render;
pub use recorder::{ReplayData, ReplayRecorder};

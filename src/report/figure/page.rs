//! The page of `plot.svg`: its width, the margin around the panels, the
//! legend's column, and the colours more than one panel uses (agent `i`
//! is drawn in `PALETTE[i % 10]` in the plan view and in the raster alike).

/// The page's width (px); the height follows from the panels.
pub(super) const WIDTH: f64 = 900.0;
/// Around the panels (px).
pub(super) const MARGIN: f64 = 48.0;
/// The plan view's right-hand column, where its legend goes (px).
pub(super) const LEGEND_WIDTH: f64 = 200.0;

/// Agent `i`'s colour is `PALETTE[i % PALETTE.len()]`.
pub(super) const PALETTE: [&str; 10] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
/// Where the safety filter acted.
pub(super) const FILTER_COLOUR: &str = "#e6550d";
/// A footprint holding the target behind an obstacle or a robot.
pub(super) const HIDDEN_COLOUR: &str = "#f0a30a";
/// The estimate's path and ellipses.
pub(super) const ESTIMATE_COLOUR: &str = "#d6307a";

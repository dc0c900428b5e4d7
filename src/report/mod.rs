//! Outputs: trajectory CSV, summary JSON and the SVG figure.

//! What a Python run keeps while it runs: the CLI's files (the trajectory
//! to a temporary file, the figure, the replay) and, with
//! `trajectory=True`, trajectory.csv's columns, handed to Python at the end
//! as NumPy arrays (one entry per agent row), with the target's and the
//! estimate's rows as dicts of their own.
//!
//! Times are trajectory.csv's printed times read back ([`csv_time`]), so
//! the arrays hold exactly what the file holds.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use vigil::report::csv::{Columns, TrajectoryCsv, time_text};
use vigil::report::figure_recorder::FigureRecorder;
use vigil::report::mcap::McapRecorder;
use vigil::report::replay::ReplayRecorder;
use vigil::sim::StepView;
use vigil::sim::run::Observer;
use vigil::world::Scenario;

use crate::convert::put;

/// trajectory.csv's columns, gathered as the run goes.
#[derive(Default)]
struct TrajectoryColumns {
    t: Vec<f64>,
    agent: Vec<i64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading_deg: Vec<f64>,
    speed: Vec<f64>,
    turn_rate_deg_s: Vec<f64>,
    accel: Vec<f64>,
    e_dist: Vec<f64>,
    e_angle_deg: Vec<f64>,
    sees_target: Vec<bool>,
    /// Each agent's own estimate's distance from the target, m (per-agent estimates).
    estimate_error: Vec<f64>,
    filtered: Vec<u8>,
}

/// The target's or the estimate's rows (`position_sigma` the estimate's only).
#[derive(Default)]
struct PointRows {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading_deg: Vec<f64>,
    speed: Vec<f64>,
    turn_rate_deg_s: Vec<f64>,
    position_sigma: Vec<f64>,
}

/// Everything a Python run keeps: the CLI's files (the trajectory to a
/// temporary file, the figure, the replay) and the trajectory's columns.
pub(crate) struct Recorder {
    pub(crate) csv: Option<TrajectoryCsv>,
    pub(crate) figure: FigureRecorder,
    pub(crate) replay: ReplayRecorder,
    pub(crate) rows: TrajectoryRows,
    /// run.mcap, with `mcap=True`.
    pub(crate) mcap: Option<McapRecorder>,
    /// The first error writing it between recorded steps.
    pub(crate) mcap_error: Option<String>,
}

impl Recorder {
    /// A recorder for `scenario`'s run: the trajectory to `csv` (if any),
    /// and its columns kept too with `trajectory`.
    pub(crate) fn new(scenario: &Scenario, csv: Option<TrajectoryCsv>, trajectory: bool, columns: Columns) -> Self {
        Self {
            csv,
            figure: FigureRecorder::new(scenario),
            replay: ReplayRecorder::new(scenario),
            rows: TrajectoryRows {
                columns: trajectory.then(TrajectoryColumns::default),
                target: PointRows::default(),
                estimate: PointRows::default(),
                has_sees: false,
                has_estimate_error: columns.estimate_error,
                has_filtered: columns.filtered,
            },
            mcap: None,
            mcap_error: None,
        }
    }
}

impl Observer for Recorder {
    fn every_step(&mut self, v: &StepView<'_>) {
        self.replay.every_step(v);
        if let Some(Err(e)) = self.mcap.as_mut().map(|m| m.every_step(v)) {
            self.mcap_error.get_or_insert(e);
        }
    }

    fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        if let Some(e) = self.mcap_error.take() {
            return Err(e);
        }
        if let Some(csv) = self.csv.as_mut() {
            csv.observe(v)?;
        }
        if let Some(m) = self.mcap.as_mut() {
            m.observe(v)?;
        }
        self.figure.observe(v)?;
        self.replay.observe(v)?;
        self.rows.observe(v);
        Ok(())
    }
}

/// The rows `Run.trajectory` holds (with `trajectory=True`): the agents'
/// columns, the target's and the estimate's rows.
pub(crate) struct TrajectoryRows {
    columns: Option<TrajectoryColumns>,
    target: PointRows,
    estimate: PointRows,
    has_sees: bool,
    has_estimate_error: bool,
    has_filtered: bool,
}

/// `t` as trajectory.csv prints it, read back.
fn csv_time(t: f64) -> f64 {
    time_text(t).parse().unwrap_or(t)
}

impl TrajectoryRows {
    /// Keeps `v`'s rows (nothing without `trajectory=True`).
    fn observe(&mut self, v: &StepView<'_>) {
        let Some(c) = self.columns.as_mut() else { return };
        let t = csv_time(v.time);
        for i in 0..v.x.len() {
            c.t.push(t);
            c.agent.push(i as i64);
            c.x.push(v.x[i]);
            c.y.push(v.y[i]);
            c.heading_deg.push(v.heading.angle(i).to_degrees());
            c.speed.push(v.speed[i]);
            c.turn_rate_deg_s.push(v.turn_rate[i].to_degrees());
            c.accel.push(v.accel[i]);
            c.e_dist.push(v.distance_error[i]);
            c.e_angle_deg.push(v.angle_error[i].to_degrees());
            if let Some(s) = v.sees_target {
                c.sees_target.push(s[i]);
            }
            if self.has_estimate_error {
                c.estimate_error.push(v.estimate_error(i).unwrap_or(f64::NAN));
            }
            if self.has_filtered {
                c.filtered.push(v.filtered.and_then(|f| f.get(i)).copied().unwrap_or(0));
            }
        }
        self.has_sees |= v.sees_target.is_some();
        if let Some(target) = &v.target {
            let r = &mut self.target;
            r.t.push(t);
            r.x.push(target.position.x);
            r.y.push(target.position.y);
            r.heading_deg.push(vigil::geometry::wrap_angle(target.heading).to_degrees());
            r.speed.push(target.velocity.norm());
            r.turn_rate_deg_s.push(target.turn_rate().to_degrees());
        }
        if let Some(e) = &v.estimate {
            let r = &mut self.estimate;
            r.t.push(t);
            r.x.push(e.point.position.x);
            r.y.push(e.point.position.y);
            r.heading_deg.push(vigil::geometry::wrap_angle(e.point.heading).to_degrees());
            r.speed.push(e.speed);
            r.turn_rate_deg_s.push(e.turn_rate.to_degrees());
            r.position_sigma.push(e.position_sigma());
        }
    }

    /// The kept rows as `Run.trajectory`: a dict of NumPy arrays, with
    /// `target` and `estimate` as dicts of their own (None where the run had
    /// none); None without `trajectory=True`.
    pub(crate) fn into_trajectory(mut self, py: Python<'_>, columns: Columns) -> PyResult<Py<PyAny>> {
        Ok(match self.columns.take() {
            None => py.None(),
            Some(c) => {
                let d = PyDict::new(py);
                let n = c.t.len();
                put(py, &d, "t", c.t)?;
                put(py, &d, "agent", c.agent)?;
                put(py, &d, "x", c.x)?;
                put(py, &d, "y", c.y)?;
                put(py, &d, "heading_deg", c.heading_deg)?;
                put(py, &d, "speed", c.speed)?;
                put(py, &d, "turn_rate_deg_s", c.turn_rate_deg_s)?;
                put(py, &d, "accel", c.accel)?;
                put(py, &d, "e_dist", c.e_dist)?;
                put(py, &d, "e_angle_deg", c.e_angle_deg)?;
                if self.has_sees {
                    put(py, &d, "sees_target", c.sees_target)?;
                }
                if columns.tracking {
                    put(py, &d, "position_sigma", vec![f64::NAN; n])?;
                }
                if columns.estimate_error {
                    put(py, &d, "estimate_error", c.estimate_error)?;
                }
                if columns.filtered {
                    put(py, &d, "filtered", c.filtered)?;
                }
                let target = std::mem::take(&mut self.target);
                let has_target = !target.t.is_empty();
                d.set_item(
                    "target",
                    if has_target { point_rows(py, target, false)?.into_any() } else { py.None().into_bound(py) },
                )?;
                let estimate = std::mem::take(&mut self.estimate);
                let has_estimate = !estimate.t.is_empty();
                d.set_item(
                    "estimate",
                    if has_estimate { point_rows(py, estimate, true)?.into_any() } else { py.None().into_bound(py) },
                )?;
                d.into_any().unbind()
            }
        })
    }
}

/// `r` as a dict of NumPy arrays, `position_sigma` only with `sigma`.
fn point_rows<'py>(py: Python<'py>, r: PointRows, sigma: bool) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    put(py, &d, "t", r.t)?;
    put(py, &d, "x", r.x)?;
    put(py, &d, "y", r.y)?;
    put(py, &d, "heading_deg", r.heading_deg)?;
    put(py, &d, "speed", r.speed)?;
    put(py, &d, "turn_rate_deg_s", r.turn_rate_deg_s)?;
    if sigma {
        put(py, &d, "position_sigma", r.position_sigma)?;
    }
    Ok(d)
}

//! `vigil._vigil.VectorSimulation`: M copies of one world stepped in one
//! call, on every core, without the GIL — the engine of
//! `vigil.env.VectorEnv`. Each copy is its own plant with its own seed, so
//! a copy's steps do not depend on the others or on the number of threads.
//!
//! Actions are (M, N, 2) in [−1, 1] (clipped), scaled to (ω, u) by the
//! world's ω_max and u_max; observations are `vigil.control.observation`'s
//! layout as an (M, N, 11 + 5k) float32 array; the reward is the team's
//! per copy. A copy is truncated when it reaches the world's duration and
//! never terminates; copies flagged in `step`'s `reset` start again with
//! their seed instead of stepping (Gymnasium's next-step autoreset).

use numpy::{IntoPyArray, PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use vigil::control::observation::{Observations, team_reward, width};
use vigil::formation::Controls;
use vigil::sim::PlantKind;
use vigil::sim::run::{sensing_range, step_count};
use vigil::world::Scenario;

use crate::convert::plant_kind;
use crate::errors::{guarded, run_error};
use crate::plant::{LastStep, Plant};
use crate::world::World;

/// One copy of the world.
struct Copy {
    plant: Plant,
    last: LastStep,
    steps: u64,
    observer: Observations,
    controls: Vec<Controls>,
}

/// M copies of a world.
#[pyclass(module = "vigil._vigil")]
pub(crate) struct VectorSimulation {
    world: Py<World>,
    kind: PlantKind,
    copies: Vec<Option<Copy>>,
    agents: usize,
    neighbours: usize,
    contact_penalty: f64,
    /// (ω_max rad/s, u_max m/s²): what an action of 1 asks.
    scale: (f64, f64),
    /// Steps in an episode.
    steps: u64,
    range: f64,
}

/// A world whose team grows has no fixed observation shape.
pub(crate) fn refuse_joins(s: &Scenario, name: &str) -> PyResult<()> {
    if s.events.iter().any(|e| matches!(e.kind, vigil::world::EventKind::AgentJoin { .. })) {
        return Err(PyValueError::new_err(format!(
            "{name}: an environment has a fixed number of agents: a world with `agent_join` events cannot be one"
        )));
    }
    Ok(())
}

/// A copy of `scenario` at its start.
fn start(scenario: &Scenario, kind: PlantKind) -> Result<Copy, String> {
    let mut plant = Plant::build(scenario, kind, None)?;
    let mut last = LastStep::default();
    plant.record_now(&mut last);
    Ok(Copy { plant, last, steps: 0, observer: Observations::default(), controls: Vec::new() })
}

impl VectorSimulation {
    /// The copy's observations into `obs`, its reward.
    fn observe(copy: &mut Copy, neighbours: usize, range: f64, penalty: f64, obs: &mut [f32]) -> f64 {
        let Copy { plant, last, observer, .. } = copy;
        plant.team_view(range, |v| {
            observer.observe(v, neighbours, obs);
            team_reward(v, last.covered, last.contacts, penalty)
        })
    }
}

type StepResult<'py> = (Bound<'py, PyArray3<f32>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>);

#[pymethods]
impl VectorSimulation {
    #[new]
    #[pyo3(signature = (world, copies, plant = "kinematic", neighbours = 4, contact_penalty = 1.0))]
    fn new(
        world: Bound<'_, World>,
        copies: usize,
        plant: &str,
        neighbours: usize,
        contact_penalty: f64,
    ) -> PyResult<Self> {
        let kind = plant_kind(plant)?;
        if copies == 0 {
            return Err(PyValueError::new_err("copies: expected at least 1"));
        }
        let s = &world.get().scenario;
        refuse_joins(s, &world.get().name)?;
        let limits = s.agent.limits;
        if !(limits.turn_rate_max.is_finite() && limits.accel_max.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "{}: actions in [-1, 1] are scaled by the world's limits: expected finite [agent] \
                 turn_rate_max_deg_s and accel_max",
                world.get().name
            )));
        }
        Ok(Self {
            kind,
            copies: (0..copies).map(|_| None).collect(),
            agents: s.initial.len(),
            neighbours,
            contact_penalty,
            scale: (limits.turn_rate_max, limits.accel_max),
            steps: step_count(s),
            range: sensing_range(s),
            world: world.unbind(),
        })
    }

    /// Number of copies.
    fn __len__(&self) -> usize {
        self.copies.len()
    }

    /// Width of one agent's observation.
    #[getter]
    fn observation_width(&self) -> usize {
        width(self.neighbours)
    }

    #[getter]
    fn agents(&self) -> usize {
        self.agents
    }

    /// Every copy started again, copy j with world seed `seeds[j]`: the
    /// first observations, (M, N, width).
    fn reset<'py>(&mut self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let all = vec![true; self.copies.len()];
        let dummy = numpy::ndarray::Array3::<f64>::zeros((self.copies.len(), self.agents, 2)).into_pyarray(py);
        let (obs, _, _) = self.step(py, dummy.readonly(), all, seeds)?;
        Ok(obs)
    }

    /// One step of every copy: actions (M, N, 2) in [−1, 1]; copies with
    /// `reset[j]` start again with world seed `seeds[j]` instead. Returns
    /// observations (M, N, width), rewards (M,) and truncations (M,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray3<'py, f64>,
        reset: Vec<bool>,
        seeds: Vec<u64>,
    ) -> PyResult<StepResult<'py>> {
        let (m, n, w) = (self.copies.len(), self.agents, width(self.neighbours));
        let a = actions.as_array();
        if a.shape() != [m, n, 2] {
            return Err(PyValueError::new_err(format!("actions: expected shape ({m}, {n}, 2), got {:?}", a.shape())));
        }
        if reset.len() != m || seeds.len() != m {
            return Err(PyValueError::new_err(format!("reset and seeds: expected {m} entries each")));
        }
        if a.iter().any(|v| v.is_nan()) {
            return Err(PyValueError::new_err("actions: expected numbers, got NaN"));
        }
        // The worlds of the copies that start again (parsed with the GIL).
        let world = self.world.get();
        let mut fresh: Vec<Option<Scenario>> = Vec::with_capacity(m);
        for j in 0..m {
            fresh.push(match (reset[j], &self.copies[j]) {
                (true, _) | (false, None) => Some(world.reseeded(seeds[j]).map_err(run_error)?),
                _ => None,
            });
        }
        let flat: Vec<f64> = a.iter().copied().collect();
        let (kind, neighbours, range, penalty, scale, steps) =
            (self.kind, self.neighbours, self.range, self.contact_penalty, self.scale, self.steps);
        let mut obs = vec![0.0_f32; m * n * w];
        let mut rewards = vec![0.0_f64; m];
        let mut truncated = vec![false; m];
        let copies = &mut self.copies;
        py.allow_threads(|| {
            guarded(|| {
                copies
                    .par_iter_mut()
                    .zip(fresh)
                    .zip(obs.par_chunks_mut(n * w))
                    .zip(rewards.par_iter_mut())
                    .zip(truncated.par_iter_mut())
                    .enumerate()
                    .try_for_each(|(j, ((((slot, fresh), obs), reward), truncated))| -> Result<(), String> {
                        if let Some(scenario) = fresh {
                            let mut copy = start(&scenario, kind)?;
                            Self::observe(&mut copy, neighbours, range, penalty, obs);
                            *slot = Some(copy);
                            return Ok(());
                        }
                        let copy = slot.as_mut().ok_or("internal error (a bug in vigil): a copy never started")?;
                        let actions = &flat[j * n * 2..(j + 1) * n * 2];
                        copy.controls.clear();
                        copy.controls.extend(actions.chunks_exact(2).map(|a| Controls {
                            turn_rate: a[0].clamp(-1.0, 1.0) * scale.0,
                            accel: a[1].clamp(-1.0, 1.0) * scale.1,
                        }));
                        let Copy { plant, last, controls, .. } = copy;
                        plant.step(Some(controls), last);
                        copy.steps += 1;
                        *reward = Self::observe(copy, neighbours, range, penalty, obs);
                        *truncated = copy.steps >= steps;
                        if !(reward.is_finite() && obs.iter().all(|v| v.is_finite())) {
                            return Err(format!(
                                "copy {j} diverged (a non-finite state) at t = {:.3} s",
                                copy.plant.time()
                            ));
                        }
                        Ok(())
                    })
                    .map_err(run_error)
            })
        })?;
        let obs = numpy::ndarray::Array3::from_shape_vec((m, n, w), obs)
            .map_err(|e| run_error(format!("internal error (a bug in vigil): {e}")))?;
        Ok((obs.into_pyarray(py), rewards.into_pyarray(py), truncated.into_pyarray(py)))
    }
}

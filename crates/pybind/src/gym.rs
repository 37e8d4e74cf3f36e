//! `NavBatch`, the Rust core of `fuzzypilot.gym`: converts the arguments, steps the batch
//! without the GIL into the caller's preallocated numpy arrays, and returns each ended
//! episode's outcome.

use std::path::PathBuf;

use fuzzypilot::PlannerKind;
use fuzzypilot::gym::{NavBatch as Batch, ObservationKind, RewardWeights, StepEnd, Stepping};
use fuzzypilot_sim::{Density, Outcome};
use numpy::{
    IntoPyArray, PyArray1, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::*;
use crate::scenario::load_config;

/// The outcomes, in the order of the `outcome` codes of [`NavBatch::step`].
const OUTCOMES: [Outcome; 4] = [
    Outcome::Reached,
    Outcome::Collision,
    Outcome::Timeout,
    Outcome::Stuck,
];

/// The outcomes' names, in code order.
#[pyfunction]
pub(crate) fn gym_outcomes() -> Vec<&'static str> {
    OUTCOMES.iter().map(|o| o.as_str()).collect()
}

/// A batch of the study's environments (see `fuzzypilot.gym.NavVectorEnv`).
#[pyclass(module = "fuzzypilot._core")]
pub(crate) struct NavBatch {
    inner: Batch,
    ends: Vec<StepEnd>,
}

fn reward_weights(d: Option<&Bound<'_, PyDict>>) -> PyResult<RewardWeights> {
    let mut w = RewardWeights::default();
    let Some(d) = d else { return Ok(w) };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let v: f64 = v.extract().map_err(|_| {
            ParameterError::new_err(format!("reward weight `{key}` must be a number"))
        })?;
        match key.as_str() {
            "progress" => w.progress = v,
            "effort" => w.effort = v,
            "reached" => w.reached = v,
            "collision" => w.collision = v,
            _ => {
                return Err(ParameterError::new_err(format!(
                    "unknown reward key `{key}` (known: progress, effort, reached, collision)"
                )));
            }
        }
    }
    Ok(w)
}

fn slice_mut<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    a: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    name: &str,
) -> PyResult<&'a mut [T]> {
    a.as_slice_mut()
        .map_err(|_| ParameterError::new_err(format!("`{name}` must be a contiguous array")))
}

#[pymethods]
impl NavBatch {
    #[new]
    #[pyo3(signature = (num_envs, seed=0, density="moderate", observation="paper", config=None, reward=None, expert=None, pool=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        num_envs: usize,
        seed: u64,
        density: &str,
        observation: &str,
        config: Option<PathBuf>,
        reward: Option<&Bound<'_, PyDict>>,
        expert: Option<&str>,
        pool: Option<usize>,
    ) -> PyResult<Self> {
        guard(|| {
            let d = Density::parse(density).map_err(sim_err)?;
            let cfg = load_config(config)?;
            let w = reward_weights(reward)?;
            let e = expert
                .map(PlannerKind::parse)
                .transpose()
                .map_err(study_err)?;
            let o = ObservationKind::parse(observation).map_err(study_err)?;
            let inner = py
                .detach(|| Batch::pooled(&cfg, d, seed, num_envs, o, w, e, pool))
                .map_err(study_err)?;
            Ok(NavBatch {
                ends: vec![StepEnd::default(); num_envs],
                inner,
            })
        })
    }

    /// Fixes how the batch steps: `adaptive` (the default), `serial` or `parallel`.
    fn set_stepping(&mut self, stepping: &str) -> PyResult<()> {
        guard(|| {
            let s = Stepping::parse(stepping).map_err(study_err)?;
            self.inner.set_stepping(s);
            Ok(())
        })
    }

    /// The pool's size (None: every episode generates its environment).
    #[getter]
    fn pool(&self) -> Option<usize> {
        self.inner.pool()
    }

    /// Environments generated so far, resets included.
    #[getter]
    fn generated(&self) -> u64 {
        self.inner.generated()
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    /// Values per observation.
    #[getter]
    fn obs_len(&self) -> usize {
        self.inner.obs_len()
    }

    /// The observation space's `(low, high)` per value.
    fn obs_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi): (Vec<f64>, Vec<f64>) = self.inner.obs_bounds().into_iter().unzip();
        (lo.into_pyarray(py), hi.into_pyarray(py))
    }

    /// Restarts every environment (from master seed `seed` when given) into `obs`.
    #[pyo3(signature = (obs, seed=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        mut obs: PyReadwriteArray2<'_, f64>,
        seed: Option<u64>,
    ) -> PyResult<()> {
        guard(|| {
            let o = slice_mut(&mut obs, "obs")?;
            let inner = &mut self.inner;
            py.detach(|| inner.reset(seed, o)).map_err(study_err)
        })
    }

    /// One step of every environment: `actions` (n, 2) in, the rest written in place:
    /// `flown` the study environment of each episode that flew this step, `env_index` the one
    /// each returned observation belongs to (the next episode's where one ended), `outcome`
    /// the index in `OUTCOMES` of how it ended, -1 while it goes on. Returns how many ended.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        mut obs: PyReadwriteArray2<'_, f64>,
        mut final_obs: PyReadwriteArray2<'_, f64>,
        mut reward: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut flown: PyReadwriteArray1<'_, i64>,
        mut env_index: PyReadwriteArray1<'_, i64>,
        mut outcome: PyReadwriteArray1<'_, i8>,
    ) -> PyResult<usize> {
        guard(|| {
            let n = self.inner.len();
            let shape = actions.shape();
            if shape != [n, 2] {
                return Err(ParameterError::new_err(format!(
                    "actions must have shape ({n}, 2), got {shape:?}"
                )));
            }
            let a = actions
                .as_slice()
                .map_err(|_| ParameterError::new_err("`actions` must be a contiguous array"))?;
            let (o, f, r) = (
                slice_mut(&mut obs, "obs")?,
                slice_mut(&mut final_obs, "final_obs")?,
                slice_mut(&mut reward, "reward")?,
            );
            let (inner, ends) = (&mut self.inner, &mut self.ends);
            py.detach(|| inner.step(a, o, f, r, ends))
                .map_err(study_err)?;
            let (te, tr) = (
                slice_mut(&mut terminated, "terminated")?,
                slice_mut(&mut truncated, "truncated")?,
            );
            let (fl, ix, oc) = (
                slice_mut(&mut flown, "flown")?,
                slice_mut(&mut env_index, "env_index")?,
                slice_mut(&mut outcome, "outcome")?,
            );
            if [te.len(), tr.len(), fl.len(), ix.len(), oc.len()]
                .iter()
                .any(|&l| l != n)
            {
                return Err(ParameterError::new_err(format!(
                    "terminated, truncated, flown, env_index and outcome must hold {n} values"
                )));
            }
            let mut ended = 0;
            for (j, (e, now)) in self.ends.iter().zip(self.inner.env_indices()).enumerate() {
                te[j] = e.terminated;
                tr[j] = e.truncated;
                fl[j] = e.env_index as i64;
                ix[j] = now as i64;
                oc[j] = e.outcome.map_or(-1, |o| {
                    ended += 1;
                    OUTCOMES.iter().position(|x| *x == o).unwrap_or(0) as i8
                });
            }
            Ok(ended)
        })
    }

    /// Restarts every environment into `obs` and keeps each ended episode's row from now on.
    fn score(&mut self, py: Python<'_>, mut obs: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        guard(|| {
            let o = slice_mut(&mut obs, "obs")?;
            let inner = &mut self.inner;
            py.detach(|| inner.score(o)).map_err(study_err)
        })
    }

    /// How many episodes of environments below `runs` have ended since `score`.
    fn finished(&self, runs: u64) -> usize {
        self.inner
            .rows()
            .iter()
            .filter(|r| r.key.env_index < runs)
            .count()
    }

    /// The rows of the episodes ended so far whose environment index is below `runs`, as
    /// runs-table columns (taken; the others are dropped).
    fn take_rows<'py>(&mut self, py: Python<'py>, runs: u64) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let mut rows = self.inner.take_rows();
            rows.retain(|r| r.key.env_index < runs);
            crate::study::columns(py, &rows)
        })
    }

    /// The expert's actions for the current observations into `out` (n, 2).
    fn expert_actions(&self, mut out: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        guard(|| {
            let o = slice_mut(&mut out, "out")?;
            self.inner.expert_actions(o);
            Ok(())
        })
    }
}

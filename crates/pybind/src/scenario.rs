//! `Scenario`, the random and built-in scenes, and single flights over a scenario.

use std::path::PathBuf;

use fuzzypilot::{PlannerKind, Planners, StudyConfig, StudyError};
use fuzzypilot_sim::{Density, Scenario as ScenarioModel, World};
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::*;

/// A scenario: world, obstacles, start, targets, vehicle parameters.
#[pyclass(module = "fuzzypilot._core", frozen)]
pub(crate) struct Scenario {
    pub(crate) inner: ScenarioModel,
    /// The optimal route when it is known beforehand (a map problem's exact any-angle route;
    /// the visibility graph of thousands of map rectangles is not built).
    pub(crate) route: Option<fuzzypilot_baselines::OptimalPath>,
    /// Draws the generator rejected before this one (None unless generated).
    pub(crate) rejected: Option<usize>,
}

#[pymethods]
impl Scenario {
    /// Reads and validates a scenario JSON file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| {
            Ok(Scenario {
                inner: ScenarioModel::load(&path).map_err(sim_err)?,
                route: None,
                rejected: None,
            })
        })
    }

    /// Parses and validates scenario JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        guard(|| {
            Ok(Scenario {
                inner: ScenarioModel::from_json(text).map_err(sim_err)?,
                route: None,
                rejected: None,
            })
        })
    }

    /// Writes the scenario as JSON.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        guard(|| self.inner.save(&path).map_err(sim_err))
    }

    /// The scenario as JSON text.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Obstacles as a list of `(k, 2)` arrays.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .obstacles
            .iter()
            .map(|o| {
                numpy::ndarray::Array2::from_shape_fn((o.vertices.len(), 2), |(i, j)| {
                    o.vertices[i][j]
                })
                .into_pyarray(py)
            })
            .collect()
    }

    /// Start `(x, y, heading_deg, speed_mps)`.
    #[getter]
    fn start(&self) -> (f64, f64, f64, f64) {
        let s = self.inner.start;
        (s.x, s.y, s.heading_deg, s.speed_mps)
    }

    /// Targets as an `(n, 2)` array (positions at t = 0).
    #[getter]
    fn targets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let t = &self.inner.targets;
        numpy::ndarray::Array2::from_shape_fn(
            (t.len(), 2),
            |(i, j)| if j == 0 { t[i].x } else { t[i].y },
        )
        .into_pyarray(py)
    }

    /// Map size `(width_m, height_m)`.
    #[getter]
    fn size(&self) -> (f64, f64) {
        (self.inner.world.width_m, self.inner.world.height_m)
    }

    /// Draws the generator rejected before it kept this environment (its area outside the
    /// density's band, no reachable target); None for a scenario that was not generated.
    #[getter]
    fn rejected_draws(&self) -> Option<usize> {
        self.rejected
    }

    /// Obstacle area fraction measured on the grid.
    fn obstacle_area_frac(&self, py: Python<'_>) -> PyResult<f64> {
        let s = self.inner.clone();
        guard(|| Ok(py.detach(move || World::build(&s).obstacle_area_frac)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({} obstacles, {} targets, {}x{} m)",
            self.inner.obstacles.len(),
            self.inner.targets.len(),
            self.inner.world.width_m,
            self.inner.world.height_m
        )
    }
}

/// One random environment of a density (`simple`, `moderate`, `complex`) from its seed.
#[pyfunction]
#[pyo3(signature = (density, seed, config=None))]
pub(crate) fn generate(
    py: Python<'_>,
    density: &str,
    seed: u64,
    config: Option<PathBuf>,
) -> PyResult<Scenario> {
    guard(|| {
        let d = Density::parse(density).map_err(sim_err)?;
        let cfg = load_config(config)?;
        // The config's `[moving]` adds threats, as in a study.
        let g = py
            .detach(move || cfg.generate(d, seed))
            .map_err(study_err)?;
        Ok(Scenario {
            inner: g.scenario,
            route: None,
            rejected: Some(g.attempts),
        })
    })
}

/// The C pocket of docs/simulation.md, `mouth` m wide and `depth` m deep, entered head-on.
#[pyfunction]
pub(crate) fn c_pocket(mouth: f64, depth: f64) -> PyResult<Scenario> {
    guard(|| {
        let s = fuzzypilot_sim::c_pocket(mouth, depth);
        s.validate().map_err(sim_err)?;
        Ok(Scenario {
            inner: s,
            route: None,
            rejected: None,
        })
    })
}

pub(crate) fn load_config(config: Option<PathBuf>) -> PyResult<StudyConfig> {
    match config {
        Some(p) => StudyConfig::load(&p).map_err(study_err),
        None => Ok(StudyConfig::default()),
    }
}

/// Flies one planner; returns a dict of metrics with `trajectory` as numpy columns.
#[pyfunction]
#[pyo3(signature = (scenario, planner="flc", config=None, controller=None))]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    planner: &str,
    config: Option<PathBuf>,
    controller: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let kind = PlannerKind::parse(planner).map_err(study_err)?;
        let mut cfg = load_config(config)?;
        if controller.is_some() {
            cfg.controller = controller;
        }
        let s = scenario.inner.clone();
        let route = scenario.route.clone();
        let r = py
            .detach(move || -> Result<_, StudyError> {
                let world = World::build(&s);
                let planners = Planners::new(&cfg)?;
                planners.fly(kind, &s, &world, route.as_ref())
            })
            .map_err(study_err)?;
        let d = PyDict::new(py);
        d.set_item("planner", &r.planner)?;
        d.set_item("outcome", r.outcome.as_str())?;
        d.set_item("targets_reached", r.targets_reached)?;
        d.set_item("steps", r.steps)?;
        d.set_item("time_s", r.time_s)?;
        d.set_item("distance_m", r.distance_m)?;
        d.set_item("control_effort", r.control_effort)?;
        d.set_item("optimal_length_m", r.optimal_length_m)?;
        d.set_item("optimality", r.optimality)?;
        d.set_item("min_clearance_m", r.min_clearance_m)?;
        d.set_item("failure_mode", r.failure_mode.map(|m| m.as_str()))?;
        d.set_item("min_moving_clearance_m", r.min_moving_clearance_m)?;
        let tracks = pyo3::types::PyList::empty(py);
        for k in r.moving {
            let t = PyDict::new(py);
            t.set_item("x", k.x.into_pyarray(py))?;
            t.set_item("y", k.y.into_pyarray(py))?;
            tracks.append(t)?;
        }
        d.set_item("moving", tracks)?;
        let t = PyDict::new(py);
        let tr = r.trajectory;
        for (name, col) in [
            ("t", tr.t),
            ("x", tr.x),
            ("y", tr.y),
            ("heading_deg", tr.heading_deg),
            ("speed_mps", tr.speed_mps),
            ("turn_rate_rad_s", tr.turn_rate_rad_s),
            ("heading_cmd_deg", tr.heading_cmd_deg),
            ("speed_cmd_mps", tr.speed_cmd_mps),
        ] {
            t.set_item(name, col.into_pyarray(py))?;
        }
        d.set_item("trajectory", t)?;
        Ok(d)
    })
}

/// The optimal route: `(length, path as an (n, 2) array)`.
#[pyfunction]
pub(crate) fn optimal<'py>(
    py: Python<'py>,
    scenario: &Scenario,
) -> PyResult<(f64, Bound<'py, PyArray2<f64>>)> {
    guard(|| {
        let s = scenario.inner.clone();
        let p = match &scenario.route {
            Some(r) => r.clone(),
            None => py
                .detach(move || fuzzypilot_baselines::optimal_path(&s))
                .map_err(|e| ScenarioError::new_err(e.to_string()))?,
        };
        let n = p.path.len();
        Ok((
            p.length,
            numpy::ndarray::Array2::from_shape_fn((n, 2), |(i, j)| p.path[i][j]).into_pyarray(py),
        ))
    })
}

/// Cells added by obstacle redefinition during an FLC flight, as an `(n, 2)` array of cell
/// centres (for plots).
#[pyfunction]
#[pyo3(signature = (scenario, config=None))]
pub(crate) fn redefined_cells<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let cfg = load_config(config)?;
        let s = scenario.inner.clone();
        let pts = py
            .detach(move || -> Result<Vec<[f64; 2]>, StudyError> {
                let world = World::build(&s);
                let mut planner = cfg.flc(cfg.engine()?)?;
                let (_, mem) =
                    fuzzypilot_sim::fly_with_memory(&s, &world, &mut planner, &cfg.flight)?;
                Ok(mem
                    .redefined_cells()
                    .iter()
                    .map(|c| {
                        let p = world.center(*c);
                        [p.x, p.y]
                    })
                    .collect())
            })
            .map_err(study_err)?;
        let n = pts.len();
        Ok(numpy::ndarray::Array2::from_shape_fn((n, 2), |(i, j)| pts[i][j]).into_pyarray(py))
    })
}

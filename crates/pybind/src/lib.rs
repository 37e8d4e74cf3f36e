//! Python bindings of fuzzypilot: thin wrappers that convert arguments, release the GIL for
//! the Rust work, and convert the results (numpy arrays for columns). Rust errors become
//! exceptions of the package's own classes.

use std::path::PathBuf;
use std::sync::Arc;

use fuzzypilot::{
    PlannerKind, Planners, StudyConfig, StudyError, StudySpec, render_tables, run_study, summarize,
};
use fuzzypilot_fuzzy::{Engine, FisError, Format, Mode};
use fuzzypilot_sim::{
    Density, Scenario as ScenarioModel, SimError, World, generate as sim_generate,
};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _core,
    FuzzyPilotError,
    PyException,
    "Base class of fuzzypilot's errors."
);
create_exception!(
    _core,
    FisFileError,
    FuzzyPilotError,
    "A fuzzy system file or description is invalid."
);
create_exception!(
    _core,
    ScenarioError,
    FuzzyPilotError,
    "A scenario is invalid or no route exists."
);
create_exception!(
    _core,
    InternalError,
    FuzzyPilotError,
    "A bug in fuzzypilot: Rust code panicked. The message says where; please report it."
);
create_exception!(
    _core,
    ParameterError,
    FuzzyPilotError,
    "Impossible parameters or options."
);

/// Runs an entry point's body, turning a Rust panic into an [`InternalError`] (a
/// `FuzzyPilotError`) instead of pyo3's `PanicException`, which `except Exception` misses.
fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(InternalError::new_err(format!(
                "internal error in fuzzypilot (a bug; please report it): {msg}"
            )))
        }
    }
}

fn fis_err(e: FisError) -> PyErr {
    FisFileError::new_err(e.to_string())
}

fn sim_err(e: SimError) -> PyErr {
    match e {
        SimError::Params(m) => ParameterError::new_err(m),
        SimError::Fuzzy(f) => fis_err(f),
        other => ScenarioError::new_err(other.to_string()),
    }
}

fn study_err(e: StudyError) -> PyErr {
    match e {
        StudyError::Sim(s) => sim_err(s),
        StudyError::Fuzzy(f) => fis_err(f),
        StudyError::Optimal(o) => ScenarioError::new_err(o.to_string()),
        StudyError::Options(m) | StudyError::Config(m) => ParameterError::new_err(m),
        StudyError::Io(m) => FuzzyPilotError::new_err(m),
    }
}

/// A compiled fuzzy inference system.
#[pyclass(module = "fuzzypilot._core", frozen)]
struct Fis {
    engine: Arc<Engine>,
}

fn format_of(path: &str) -> PyResult<Format> {
    Format::from_path(std::path::Path::new(path)).ok_or_else(|| {
        FisFileError::new_err(format!(
            "{path}: unknown format (expected .fll, .fis or .json)"
        ))
    })
}

/// A format by name (`fll`, `fis`, `json`).
fn format_named(format: &str) -> PyResult<Format> {
    Format::from_name(format).ok_or_else(|| {
        ParameterError::new_err(format!("format `{format}`: expected fll, fis or json"))
    })
}

#[pymethods]
impl Fis {
    /// The paper's controller.
    #[staticmethod]
    fn paper() -> Self {
        Fis {
            engine: Arc::new(fuzzypilot_sim::paper_engine()),
        }
    }

    /// Loads a .fll, .fis or .json file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| Fis::compile(fuzzypilot_fuzzy::load(&path).map_err(fis_err)?))
    }

    /// Parses text in a format (`fll`, `fis`, `json`).
    #[staticmethod]
    fn from_string(text: &str, format: &str) -> PyResult<Self> {
        guard(|| {
            let fis = fuzzypilot_fuzzy::load_str(text, format_named(format)?, "<string>")
                .map_err(fis_err)?;
            Fis::compile(fis)
        })
    }

    /// Writes the system to a file, the format by extension.
    fn save(&self, path: &str) -> PyResult<()> {
        guard(|| {
            format_of(path)?;
            fuzzypilot_fuzzy::save(self.engine.fis(), path).map_err(fis_err)
        })
    }

    /// The system as text in a format.
    fn to_string(&self, format: &str) -> PyResult<String> {
        guard(|| {
            fuzzypilot_fuzzy::to_string(self.engine.fis(), format_named(format)?).map_err(fis_err)
        })
    }

    /// Input names.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.engine
            .input_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Output names.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.engine
            .output_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// The description as JSON text (variables, terms, rules).
    fn to_json(&self) -> PyResult<String> {
        guard(|| self.to_string("json"))
    }

    /// Evaluates one row given as `{input name: value}`; returns `{output name: value}`.
    /// `mode` is `exact` (resolution-free) or `fuzzylite` (fuzzylite's sampling).
    #[pyo3(signature = (inputs, mode="exact"))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyDict>,
        mode: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let mode = Mode::parse(mode).map_err(|e| ParameterError::new_err(e.to_string()))?;
            let x = self.row(inputs)?;
            let mut ws = self.engine.workspace();
            let mut out = vec![0.0; self.engine.n_outputs()];
            self.engine.process_mode(&x, &mut ws, &mut out, mode);
            let d = PyDict::new(py);
            for (n, v) in self.engine.output_names().iter().zip(out) {
                d.set_item(n, v)?;
            }
            Ok(d)
        })
    }

    /// Activation degree of every rule for one row.
    fn rule_activations(&self, inputs: &Bound<'_, PyDict>) -> PyResult<Vec<f64>> {
        guard(|| {
            let x = self.row(inputs)?;
            let mut ws = self.engine.workspace();
            let mut out = vec![0.0; self.engine.n_outputs()];
            self.engine.process(&x, &mut ws, &mut out);
            Ok(ws.rule_activations().to_vec())
        })
    }

    /// Rule texts in order.
    #[getter]
    fn rules(&self) -> Vec<String> {
        self.engine
            .fis()
            .rule_blocks
            .iter()
            .flat_map(|b| b.rules.clone())
            .collect()
    }

    /// Evaluates an `(n, inputs)` float64 array into an `(n, outputs)` array, without the GIL.
    /// `mode` as for `evaluate`.
    #[pyo3(signature = (x, mode="exact"))]
    fn evaluate_batch<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        mode: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let mode = Mode::parse(mode).map_err(|e| ParameterError::new_err(e.to_string()))?;
            let shape = x.shape();
            let (n, ni) = (shape[0], shape[1]);
            if ni != self.engine.n_inputs() {
                return Err(ParameterError::new_err(format!(
                    "expected an array with {} columns (inputs {}), got {ni}",
                    self.engine.n_inputs(),
                    self.engine.input_names().join(", ")
                )));
            }
            let data: Vec<f64> = x.as_array().iter().copied().collect();
            let engine = self.engine.clone();
            let no = engine.n_outputs();
            let out = py
                .detach(move || {
                    let mut out = vec![0.0; n * no];
                    let mut ws = engine.workspace();
                    engine
                        .evaluate_batch_mode(&data, &mut ws, &mut out, mode)
                        .map(|_| out)
                })
                .map_err(fis_err)?;
            Ok(numpy::ndarray::Array2::from_shape_vec((n, no), out)
                .expect("shape matches")
                .into_pyarray(py))
        })
    }

    /// Membership of every `x` in term `term` of variable `variable`.
    fn membership<'py>(
        &self,
        py: Python<'py>,
        variable: &str,
        term: &str,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let fis = self.engine.fis();
            let terms = fis
                .inputs
                .iter()
                .find(|v| v.name == variable)
                .map(|v| &v.terms)
                .or_else(|| {
                    fis.outputs
                        .iter()
                        .find(|v| v.name == variable)
                        .map(|v| &v.terms)
                })
                .ok_or_else(|| ParameterError::new_err(format!("no variable `{variable}`")))?;
            let t = terms.iter().find(|t| t.name == term).ok_or_else(|| {
                ParameterError::new_err(format!("variable `{variable}` has no term `{term}`"))
            })?;
            Ok(x.as_array()
                .iter()
                .map(|v| t.membership(*v, &[]))
                .collect::<Vec<_>>()
                .into_pyarray(py))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Fis({:?}, inputs={:?}, outputs={:?}, rules={})",
            self.engine.fis().name,
            self.engine.input_names(),
            self.engine.output_names(),
            self.engine.n_rules()
        )
    }
}

impl Fis {
    /// Compiles a description.
    fn compile(fis: fuzzypilot_fuzzy::Fis) -> PyResult<Self> {
        Ok(Fis {
            engine: Arc::new(Engine::new(fis).map_err(fis_err)?),
        })
    }

    /// The input vector of a `{name: value}` dict; unknown, missing and non-numeric inputs named.
    fn row(&self, inputs: &Bound<'_, PyDict>) -> PyResult<Vec<f64>> {
        let names = self.engine.input_names();
        for k in inputs.keys() {
            let k: String = k.extract()?;
            if !names.contains(&k.as_str()) {
                return Err(ParameterError::new_err(format!(
                    "`{k}` is not an input (inputs: {})",
                    names.join(", ")
                )));
            }
        }
        let x = names
            .iter()
            .map(|n| match inputs.get_item(n)? {
                Some(v) => v
                    .extract::<f64>()
                    .map_err(|_| ParameterError::new_err(format!("input `{n}` must be a number"))),
                None => Err(ParameterError::new_err(format!("missing input `{n}`"))),
            })
            .collect::<PyResult<Vec<f64>>>()?;
        Ok(x)
    }
}

/// A scenario: world, obstacles, start, targets, vehicle parameters.
#[pyclass(module = "fuzzypilot._core", frozen)]
struct Scenario {
    inner: ScenarioModel,
    /// The optimal route when it is known beforehand (a map problem's exact any-angle route;
    /// the visibility graph of thousands of map rectangles is not built).
    route: Option<fuzzypilot_baselines::OptimalPath>,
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

/// A real map (Moving AI `.map`, ROS `map.yaml`, PNG/PGM image) with its problems, at a
/// scale of `cell_m` metres per cell.
#[pyclass(module = "fuzzypilot._core", frozen, name = "Map")]
struct MapPy {
    map: fuzzypilot_sim::maps::GridMap,
    problems: Vec<fuzzypilot_sim::maps::Problem>,
    cell_m: f64,
}

#[pymethods]
impl MapPy {
    /// The map's name.
    #[getter]
    fn name(&self) -> String {
        self.map.name()
    }

    /// `(width, height)` in cells.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.map.width, self.map.height)
    }

    /// Metres per cell.
    #[getter]
    fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Blocked cells as a `(height, width)` bool array, row 0 at the bottom (y up).
    #[getter]
    fn blocked<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<bool>> {
        let m = &self.map;
        numpy::ndarray::Array2::from_shape_fn((m.height, m.width), |(j, i)| {
            m.is_blocked(i as i64, j as i64)
        })
        .into_pyarray(py)
    }

    /// The problems as dicts: index, bucket, start and goal cells `(i, j)` (j from the
    /// bottom), heading (radians or None), octile_cells (the file's optimum or None).
    #[getter]
    fn problems<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.problems
            .iter()
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("index", p.index)?;
                d.set_item("bucket", p.bucket)?;
                d.set_item("start", p.start)?;
                d.set_item("goal", p.goal)?;
                d.set_item("heading", p.heading)?;
                d.set_item("octile_cells", p.octile_cells)?;
                Ok(d)
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.problems.len()
    }

    /// Problem `k` as a scenario (enclosed regions filled, start heading along the route),
    /// carrying its exact any-angle route for `simulate` and `optimal`.
    #[pyo3(signature = (k, config=None))]
    fn scenario(&self, py: Python<'_>, k: usize, config: Option<PathBuf>) -> PyResult<Scenario> {
        guard(|| {
            let p = self.problems.get(k).ok_or_else(|| {
                ParameterError::new_err(format!(
                    "problem {k} does not exist ({} has {})",
                    self.map.name(),
                    self.problems.len()
                ))
            })?;
            let cfg = load_config(config)?;
            let (map, cell_m) = (&self.map, self.cell_m);
            let (s, route) = py
                .detach(|| -> Result<_, StudyError> {
                    let route = fuzzypilot::maps_study::map_route(map, p, cell_m);
                    let s =
                        fuzzypilot::maps_study::map_scenario(map, p, cell_m, &cfg, route.as_ref())?;
                    Ok((s, route))
                })
                .map_err(study_err)?;
            Ok(Scenario { inner: s, route })
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Map({}: {}x{} cells at {} m, {} problems)",
            self.map.name(),
            self.map.width,
            self.map.height,
            self.cell_m,
            self.problems.len()
        )
    }
}

/// Reads a map and its problems (`scen`: a `.scen` or MRPB `config.txt`; default the file
/// beside the map, or none).
#[pyfunction]
#[pyo3(signature = (path, cell_m=5.0, scen=None))]
fn load_map(py: Python<'_>, path: PathBuf, cell_m: f64, scen: Option<PathBuf>) -> PyResult<MapPy> {
    guard(|| {
        if !(cell_m.is_finite() && cell_m > 0.0 && cell_m <= 1000.0) {
            return Err(ParameterError::new_err(format!(
                "cell_m must be a positive number of metres up to 1000, got {cell_m}"
            )));
        }
        let (map, problems) = py
            .detach(|| -> Result<_, SimError> {
                let map = fuzzypilot_sim::maps::load_map(&path)?;
                let file = scen.or_else(|| fuzzypilot::maps_study::default_problems_file(&path));
                let problems = match file {
                    Some(f) => fuzzypilot_sim::maps::load_problems(&f, &map)?,
                    None => Vec::new(),
                };
                Ok((map, problems))
            })
            .map_err(sim_err)?;
        Ok(MapPy {
            map,
            problems,
            cell_m,
        })
    })
}

/// One random environment of a density (`simple`, `moderate`, `complex`) from its seed.
#[pyfunction]
#[pyo3(signature = (density, seed, config=None))]
fn generate(
    py: Python<'_>,
    density: &str,
    seed: u64,
    config: Option<PathBuf>,
) -> PyResult<Scenario> {
    guard(|| {
        let d = Density::parse(density).map_err(sim_err)?;
        let cfg = load_config(config)?;
        let g = py
            .detach(move || sim_generate(d, seed, &cfg.generator, &cfg.uav))
            .map_err(sim_err)?;
        Ok(Scenario {
            inner: g.scenario,
            route: None,
        })
    })
}

/// The C pocket of docs/simulation.md, `mouth` m wide and `depth` m deep, entered head-on.
#[pyfunction]
fn c_pocket(mouth: f64, depth: f64) -> PyResult<Scenario> {
    guard(|| {
        let s = fuzzypilot_sim::c_pocket(mouth, depth);
        s.validate().map_err(sim_err)?;
        Ok(Scenario {
            inner: s,
            route: None,
        })
    })
}

fn load_config(config: Option<PathBuf>) -> PyResult<StudyConfig> {
    match config {
        Some(p) => StudyConfig::load(&p).map_err(study_err),
        None => Ok(StudyConfig::default()),
    }
}

/// Flies one planner; returns a dict of metrics with `trajectory` as numpy columns.
#[pyfunction]
#[pyo3(signature = (scenario, planner="flc", config=None, controller=None))]
fn simulate<'py>(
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
                match &route {
                    Some(o) => planners.fly_known_route(kind, &s, &world, Some(o), true),
                    None => planners.fly(kind, &s, &world, true),
                }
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
fn optimal<'py>(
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
fn redefined_cells<'py>(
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

/// Runs the Monte Carlo study; returns `(columns dict, summary JSON text, tables text)`.
#[pyfunction]
#[pyo3(signature = (runs=300, seed=0, planners=None, densities=None, threads=None, config=None, first=0))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one by one
fn montecarlo<'py>(
    py: Python<'py>,
    runs: usize,
    seed: u64,
    planners: Option<Vec<String>>,
    densities: Option<Vec<String>>,
    threads: Option<usize>,
    config: Option<PathBuf>,
    first: u64,
) -> PyResult<(Bound<'py, PyDict>, String, String)> {
    guard(|| {
        let planners = match planners {
            Some(v) => v
                .iter()
                .map(|s| PlannerKind::parse(s))
                .collect::<Result<Vec<_>, _>>()
                .map_err(study_err)?,
            None => PlannerKind::PAPER.to_vec(),
        };
        let densities = match densities {
            Some(v) => v
                .iter()
                .map(|s| Density::parse(s))
                .collect::<Result<Vec<_>, _>>()
                .map_err(sim_err)?,
            None => Density::ALL.to_vec(),
        };
        if threads == Some(0) {
            return Err(ParameterError::new_err("threads must be at least 1"));
        }
        let cfg = load_config(config)?;
        let spec = StudySpec {
            runs,
            densities,
            planners,
            seed,
            first,
        };
        let rows = py
            .detach(move || -> Result<_, StudyError> {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.unwrap_or(0))
                    .build()
                    .map_err(|e| StudyError::Options(e.to_string()))?;
                pool.install(|| run_study(&spec, &cfg, &Default::default(), |_| Ok(())))
            })
            .map_err(study_err)?;
        let summary = summarize(&rows, seed, runs);
        let tables = render_tables(&summary);
        let json =
            serde_json::to_string(&summary).map_err(|e| FuzzyPilotError::new_err(e.to_string()))?;
        // One column per runs.csv field, in its order (the DataFrame keeps it).
        fn column<T>(rows: &[fuzzypilot::RunRow], f: impl Fn(&fuzzypilot::RunRow) -> T) -> Vec<T> {
            rows.iter().map(f).collect()
        }
        let d = PyDict::new(py);
        d.set_item("density", column(&rows, |r| r.density.as_str()))?;
        d.set_item("env_index", column(&rows, |r| r.env_index).into_pyarray(py))?;
        d.set_item("env_seed", column(&rows, |r| r.env_seed).into_pyarray(py))?;
        d.set_item("planner", column(&rows, |r| r.planner.as_str()))?;
        d.set_item("outcome", column(&rows, |r| r.outcome.as_str()))?;
        d.set_item(
            "distance_m",
            column(&rows, |r| r.distance_m).into_pyarray(py),
        )?;
        d.set_item(
            "control_effort",
            column(&rows, |r| r.control_effort).into_pyarray(py),
        )?;
        d.set_item(
            "optimal_length_m",
            column(&rows, |r| r.optimal_length_m.unwrap_or(f64::NAN)).into_pyarray(py),
        )?;
        d.set_item(
            "optimality",
            column(&rows, |r| r.optimality.unwrap_or(f64::NAN)).into_pyarray(py),
        )?;
        d.set_item(
            "obstacle_area_frac",
            column(&rows, |r| r.obstacle_area_frac).into_pyarray(py),
        )?;
        d.set_item("steps", column(&rows, |r| r.steps).into_pyarray(py))?;
        d.set_item("time_s", column(&rows, |r| r.time_s).into_pyarray(py))?;
        d.set_item(
            "min_clearance_m",
            column(&rows, |r| r.min_clearance_m).into_pyarray(py),
        )?;
        d.set_item(
            "targets_reached",
            column(&rows, |r| r.targets_reached as u64).into_pyarray(py),
        )?;
        d.set_item(
            "failure_mode",
            column(&rows, |r| r.failure_mode.map_or("", |m| m.as_str())),
        )?;
        Ok((d, json, tables))
    })
}

/// The paper's controller as FLL text.
/// Summary JSON and printed tables of runs.csv text (rows of any study or campaign):
/// `(summary_json, tables)`.
#[pyfunction]
fn summarize_csv(text: &str, seed: u64, runs: usize) -> PyResult<(String, String)> {
    guard(|| {
        let rows: Vec<fuzzypilot::RunRow> =
            fuzzypilot::output::parse_rows(text, "runs.csv").map_err(study_err)?;
        let summary = summarize(&rows, seed, runs);
        let json =
            serde_json::to_string(&summary).map_err(|e| FuzzyPilotError::new_err(e.to_string()))?;
        Ok((json, render_tables(&summary)))
    })
}

/// For the test suite only: panics inside a guarded entry point (and in a thread without the
/// GIL, as the long calls run), to check that the panic arrives as `InternalError`.
#[pyfunction]
fn _selftest_panic(py: Python<'_>) -> PyResult<()> {
    guard(|| {
        py.detach(|| -> () { panic!("self-test panic") });
        Ok(())
    })
}

#[pyfunction]
fn paper_fll() -> &'static str {
    fuzzypilot_sim::PAPER_FLL
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Fis>()?;
    m.add_class::<Scenario>()?;
    m.add_class::<MapPy>()?;
    m.add_function(wrap_pyfunction!(load_map, m)?)?;
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    m.add_function(wrap_pyfunction!(c_pocket, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(optimal, m)?)?;
    m.add_function(wrap_pyfunction!(redefined_cells, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(paper_fll, m)?)?;
    m.add("FuzzyPilotError", py.get_type::<FuzzyPilotError>())?;
    m.add("FisFileError", py.get_type::<FisFileError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_function(wrap_pyfunction!(_selftest_panic, m)?)?;
    m.add_function(wrap_pyfunction!(summarize_csv, m)?)?;
    Ok(())
}

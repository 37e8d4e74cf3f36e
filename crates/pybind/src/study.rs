//! The Monte Carlo study and its rows: `montecarlo`, the runs table as columns and back, the
//! runs files of campaigns (read, append, rewrite: the CLI's own code), summaries, and the
//! planner registry (names, order, colours).

use std::path::PathBuf;

use fuzzypilot::output::{RowAppender, read_rows, write_rows};
use fuzzypilot::{
    EnvKey, Environments, Flown, PlannerKind, Row, RunRow, StudyError, StudySpec, render_tables,
    run_study, sort_rows, summarize,
};
use fuzzypilot_sim::{Density, FailureMode, Outcome};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{FuzzyPilotError, ParameterError, guard, sim_err, study_err};
use crate::scenario::load_config;

/// Planner names (the paper's three when `None`).
fn planner_kinds(planners: Option<Vec<String>>) -> PyResult<Vec<PlannerKind>> {
    match planners {
        Some(v) => v
            .iter()
            .map(|s| PlannerKind::parse(s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(study_err),
        None => Ok(PlannerKind::PAPER.to_vec()),
    }
}

/// Runs `work` on a rayon pool of `threads` (every core when `None`), the GIL released.
fn on_pool<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    work: impl FnOnce() -> Result<T, StudyError> + Send,
) -> PyResult<T> {
    if threads == Some(0) {
        return Err(ParameterError::new_err("threads must be at least 1"));
    }
    py.detach(move || {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| StudyError::Options(e.to_string()))?;
        pool.install(work)
    })
    .map_err(study_err)
}

/// The spec of `runs` environments per density (all three when `None`).
fn spec_of(
    runs: usize,
    seed: u64,
    planners: Vec<PlannerKind>,
    densities: Option<Vec<String>>,
    first: u64,
) -> PyResult<StudySpec> {
    let densities = match densities {
        Some(v) => v
            .iter()
            .map(|s| Density::parse(s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(sim_err)?,
        None => Density::ALL.to_vec(),
    };
    Ok(StudySpec {
        runs,
        densities,
        planners,
        seed,
        first,
    })
}

/// Runs the Monte Carlo study; returns `(columns dict, summary JSON text, tables text)`.
#[pyfunction]
#[pyo3(signature = (runs=300, seed=0, planners=None, densities=None, threads=None, config=None, first=0))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one by one
pub(crate) fn montecarlo<'py>(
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
        let spec = spec_of(runs, seed, planner_kinds(planners)?, densities, first)?;
        let cfg = load_config(config)?;
        let rows = on_pool(py, threads, || {
            run_study(&spec, &cfg, &Default::default(), |_| Ok(()))
        })?;
        let (json, tables) = summary_of(&rows, seed, runs)?;
        Ok((columns(py, &rows)?, json, tables))
    })
}

/// A study's environments and optimal routes, generated once and flown under many configs
/// (`fuzzypilot.Environments`): the same rows as `montecarlo` with the same arguments.
#[pyclass(name = "Environments", module = "fuzzypilot._core", frozen)]
pub(crate) struct EnvironmentsPy {
    envs: Environments,
    seed: u64,
    runs: usize,
}

#[pymethods]
impl EnvironmentsPy {
    #[new]
    #[pyo3(signature = (runs=300, seed=0, densities=None, threads=None, config=None, first=0))]
    fn new(
        py: Python<'_>,
        runs: usize,
        seed: u64,
        densities: Option<Vec<String>>,
        threads: Option<usize>,
        config: Option<PathBuf>,
        first: u64,
    ) -> PyResult<Self> {
        guard(|| {
            // A spec needs a planner to be valid; generating uses none of them.
            let spec = spec_of(runs, seed, vec![PlannerKind::Optimal], densities, first)?;
            let cfg = load_config(config)?;
            let envs = on_pool(py, threads, || Environments::generate(&spec, &cfg))?;
            Ok(EnvironmentsPy { envs, seed, runs })
        })
    }

    /// How many environments are held.
    fn __len__(&self) -> usize {
        self.envs.len()
    }

    /// Flies `planners` under `config`; returns `(columns dict, summary JSON, tables text)`.
    #[pyo3(signature = (planners=None, threads=None, config=None))]
    fn fly<'py>(
        &self,
        py: Python<'py>,
        planners: Option<Vec<String>>,
        threads: Option<usize>,
        config: Option<PathBuf>,
    ) -> PyResult<(Bound<'py, PyDict>, String, String)> {
        guard(|| {
            let kinds = planner_kinds(planners)?;
            let cfg = load_config(config)?;
            let rows = on_pool(py, threads, || self.envs.fly(&cfg, &kinds))?;
            let (json, tables) = summary_of(&rows, self.seed, self.runs)?;
            Ok((columns(py, &rows)?, json, tables))
        })
    }
}

/// Summary JSON and printed tables of rows.
fn summary_of(rows: &[RunRow], seed: u64, runs: usize) -> PyResult<(String, String)> {
    let summary = summarize(rows, seed, runs);
    let json =
        serde_json::to_string(&summary).map_err(|e| FuzzyPilotError::new_err(e.to_string()))?;
    Ok((json, render_tables(&summary)))
}

/// The rows as one column per runs.csv field, in its order (a DataFrame keeps it). Missing
/// numbers are NaN, a missing failure mode the empty string, as in runs.csv.
pub(crate) fn columns<'py>(py: Python<'py>, rows: &[RunRow]) -> PyResult<Bound<'py, PyDict>> {
    fn col<T>(rows: &[RunRow], f: impl Fn(&RunRow) -> T) -> Vec<T> {
        rows.iter().map(f).collect()
    }
    let d = PyDict::new(py);
    d.set_item("density", col(rows, |r| r.key.density.as_str()))?;
    d.set_item("env_index", col(rows, |r| r.key.env_index).into_pyarray(py))?;
    d.set_item("env_seed", col(rows, |r| r.key.env_seed).into_pyarray(py))?;
    d.set_item("planner", col(rows, |r| r.planner.as_str()))?;
    d.set_item("outcome", col(rows, |r| r.flight.outcome.as_str()))?;
    type Column = (&'static str, fn(&Flown) -> f64);
    let floats: [Column; 4] = [
        ("distance_m", |f| f.distance_m),
        ("control_effort", |f| f.control_effort),
        ("optimal_length_m", |f| {
            f.optimal_length_m.unwrap_or(f64::NAN)
        }),
        ("optimality", |f| f.optimality.unwrap_or(f64::NAN)),
    ];
    for (name, f) in floats {
        d.set_item(name, col(rows, |r| f(&r.flight)).into_pyarray(py))?;
    }
    d.set_item(
        "obstacle_area_frac",
        col(rows, |r| r.flight.obstacle_area_frac).into_pyarray(py),
    )?;
    d.set_item("steps", col(rows, |r| r.flight.steps).into_pyarray(py))?;
    d.set_item("time_s", col(rows, |r| r.flight.time_s).into_pyarray(py))?;
    d.set_item(
        "min_clearance_m",
        col(rows, |r| r.flight.min_clearance_m).into_pyarray(py),
    )?;
    // Only in studies with moving obstacles, as in runs.csv.
    if rows.iter().any(|r| r.flight.moving_columns) {
        d.set_item(
            "min_moving_clearance_m",
            col(rows, |r| {
                r.flight.min_moving_clearance_m.unwrap_or(f64::NAN)
            })
            .into_pyarray(py),
        )?;
    }
    d.set_item(
        "targets_reached",
        col(rows, |r| r.flight.targets_reached as u64).into_pyarray(py),
    )?;
    d.set_item(
        "failure_mode",
        col(rows, |r| r.flight.failure_mode.map_or("", |m| m.as_str())),
    )?;
    Ok(d)
}

/// One named column of a runs table (any sequence: list, numpy array, pandas Series).
fn column<'py, T: for<'a> FromPyObject<'a, 'py>>(
    table: &Bound<'py, PyDict>,
    name: &str,
) -> PyResult<Vec<T>> {
    let c = table
        .get_item(name)?
        .ok_or_else(|| ParameterError::new_err(format!("the runs table has no column `{name}`")))?;
    let c = match c.hasattr("tolist")? {
        true => c.call_method0("tolist")?,
        false => c,
    };
    c.extract()
        .map_err(|e| ParameterError::new_err(format!("runs column `{name}`: {e}")))
}

/// The rows of a table of columns (what [`columns`] gives), checked.
fn rows_of(table: &Bound<'_, PyDict>) -> PyResult<Vec<RunRow>> {
    let text = |name| column::<String>(table, name);
    let float = |name| column::<f64>(table, name);
    let whole = |name| column::<u64>(table, name);
    let (density, planner, outcome, mode) = (
        text("density")?,
        text("planner")?,
        text("outcome")?,
        text("failure_mode")?,
    );
    let (index, seed, steps, targets) = (
        whole("env_index")?,
        whole("env_seed")?,
        whole("steps")?,
        whole("targets_reached")?,
    );
    let (dist, effort, d_o, j) = (
        float("distance_m")?,
        float("control_effort")?,
        float("optimal_length_m")?,
        float("optimality")?,
    );
    let (area, time, clear) = (
        float("obstacle_area_frac")?,
        float("time_s")?,
        float("min_clearance_m")?,
    );
    let moving = match table.contains("min_moving_clearance_m")? {
        true => Some(float("min_moving_clearance_m")?),
        false => None,
    };
    let n = density.len();
    if moving.as_ref().is_some_and(|m| m.len() != n) {
        return Err(ParameterError::new_err(
            "the runs table's columns differ in length",
        ));
    }
    let lens = [
        planner.len(),
        outcome.len(),
        mode.len(),
        index.len(),
        seed.len(),
        steps.len(),
        targets.len(),
        dist.len(),
        effort.len(),
        d_o.len(),
        j.len(),
        area.len(),
        time.len(),
        clear.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(ParameterError::new_err(
            "the runs table's columns differ in length",
        ));
    }
    let opt = |v: f64| (!v.is_nan()).then_some(v);
    let bad = |what: &str, v: &str, i: usize| {
        ParameterError::new_err(format!("runs row {i}: unknown {what} `{v}`"))
    };
    (0..n)
        .map(|i| {
            let failure_mode = match mode[i].as_str() {
                "" => None,
                m => Some(named::<FailureMode>(m).ok_or_else(|| bad("failure mode", m, i))?),
            };
            Ok(Row {
                key: EnvKey {
                    density: Density::parse(&density[i]).map_err(sim_err)?,
                    env_index: index[i],
                    env_seed: seed[i],
                },
                planner: PlannerKind::parse_row(&planner[i]).map_err(study_err)?,
                flight: Flown {
                    outcome: named::<Outcome>(&outcome[i])
                        .ok_or_else(|| bad("outcome", &outcome[i], i))?,
                    distance_m: dist[i],
                    control_effort: effort[i],
                    optimal_length_m: opt(d_o[i]),
                    optimality: opt(j[i]),
                    obstacle_area_frac: area[i],
                    steps: steps[i],
                    time_s: time[i],
                    min_clearance_m: clear[i],
                    targets_reached: targets[i] as usize,
                    failure_mode,
                    min_moving_clearance_m: moving.as_ref().and_then(|m| opt(m[i])),
                    moving_columns: moving.is_some(),
                },
            })
        })
        .collect()
}

/// A unit enum (outcome, failure mode) from its runs.csv name.
fn named<T: serde::de::DeserializeOwned>(s: &str) -> Option<T> {
    use serde::de::IntoDeserializer;
    T::deserialize(IntoDeserializer::<serde::de::value::Error>::into_deserializer(s)).ok()
}

/// Summary JSON and printed tables of a runs table (rows of any study or campaign), by the
/// same code as `fuzzypilot montecarlo`: `(summary_json, tables)`.
#[pyfunction]
pub(crate) fn summarize_runs(
    table: &Bound<'_, PyDict>,
    seed: u64,
    runs: usize,
) -> PyResult<(String, String)> {
    guard(|| summary_of(&rows_of(table)?, seed, runs))
}

/// A runs table sorted as runs.csv is (density, environment, planner).
#[pyfunction]
pub(crate) fn sort_runs<'py>(table: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let mut rows = rows_of(table)?;
        sort_rows(&mut rows);
        columns(table.py(), &rows)
    })
}

/// The rows of a runs file as columns (a torn last line from a killed writer is dropped).
#[pyfunction]
pub(crate) fn read_runs<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    guard(|| columns(py, &read_rows::<EnvKey>(&path).map_err(study_err)?))
}

/// Replaces a runs file by the rows of `table` (atomically).
#[pyfunction]
pub(crate) fn write_runs(path: PathBuf, table: &Bound<'_, PyDict>) -> PyResult<()> {
    guard(|| write_rows(&path, &rows_of(table)?).map_err(study_err))
}

/// Appends the rows of `table` to a runs file (header when new, a torn last line cut off
/// first), flushed before it returns.
#[pyfunction]
pub(crate) fn append_runs(path: PathBuf, table: &Bound<'_, PyDict>) -> PyResult<()> {
    guard(|| {
        let rows = rows_of(table)?;
        RowAppender::open(&path)
            .and_then(|mut a| a.append(&rows))
            .map_err(study_err)
    })
}

/// The columns of a runs table, with no rows.
#[pyfunction]
pub(crate) fn empty_runs(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    columns(py, &[])
}

/// The planners in table order, each `(name, colour)`.
#[pyfunction]
pub(crate) fn planners() -> Vec<(&'static str, &'static str)> {
    PlannerKind::ALL
        .iter()
        .map(|k| (k.as_str(), k.colour()))
        .collect()
}

/// The paper's planners, the default of a study.
#[pyfunction]
pub(crate) fn paper_planners() -> Vec<&'static str> {
    PlannerKind::PAPER.iter().map(|k| k.as_str()).collect()
}

/// The densities in table order.
#[pyfunction]
pub(crate) fn densities() -> Vec<&'static str> {
    Density::ALL.iter().map(|d| d.as_str()).collect()
}

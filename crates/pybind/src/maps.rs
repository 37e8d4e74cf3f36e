//! `Map`: a real map with its problems, and its scenarios.

use std::path::PathBuf;

use fuzzypilot::StudyError;
use fuzzypilot_sim::SimError;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::*;
use crate::scenario::{Scenario, load_config};

/// A real map (Moving AI `.map`, ROS `map.yaml`, PNG/PGM image) with its problems, at a
/// scale of `cell_m` metres per cell.
#[pyclass(module = "fuzzypilot._core", frozen, name = "Map")]
pub(crate) struct MapPy {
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
            Ok(Scenario {
                inner: s,
                route,
                rejected: None,
            })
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
pub(crate) fn load_map(
    py: Python<'_>,
    path: PathBuf,
    cell_m: f64,
    scen: Option<PathBuf>,
) -> PyResult<MapPy> {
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

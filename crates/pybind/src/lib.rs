//! Python bindings of fuzzypilot: thin wrappers that convert arguments, release the GIL for
//! the Rust work, and convert the results (numpy arrays for columns). Rust errors become
//! exceptions of the package's own classes. One module per concept: `errors`, `fis`,
//! `scenario` (scenes and single flights), `maps`, `study` (the study, its rows and runs
//! files) and `gym` (the learning environments' batch).

mod errors;
mod fis;
mod gym;
mod maps;
mod scenario;
mod study;

use pyo3::prelude::*;

use errors::{FisFileError, FuzzyPilotError, InternalError, ParameterError, ScenarioError, guard};

/// For the test suite only: panics inside a guarded entry point (and in a thread without the
/// GIL, as the long calls run), to check that the panic arrives as `InternalError`.
#[pyfunction]
fn _selftest_panic(py: Python<'_>) -> PyResult<()> {
    guard(|| {
        py.detach(|| -> () { panic!("self-test panic") });
        Ok(())
    })
}

/// The paper's controller as FLL text.
#[pyfunction]
fn paper_fll() -> &'static str {
    fuzzypilot_sim::PAPER_FLL
}

/// The starting points of the local planners' tuning (examples/local_anchors.toml).
#[pyfunction]
fn local_anchors() -> &'static str {
    fuzzypilot::LOCAL_ANCHORS
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<fis::Fis>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<maps::MapPy>()?;
    m.add_class::<gym::NavBatch>()?;
    m.add_class::<study::EnvironmentsPy>()?;
    m.add_function(wrap_pyfunction!(gym::gym_outcomes, m)?)?;
    m.add_function(wrap_pyfunction!(maps::load_map, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::generate, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::c_pocket, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::optimal, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::redefined_cells, m)?)?;
    m.add_function(wrap_pyfunction!(study::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(study::summarize_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::sort_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::read_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::write_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::append_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::empty_runs, m)?)?;
    m.add_function(wrap_pyfunction!(study::planners, m)?)?;
    m.add_function(wrap_pyfunction!(study::paper_planners, m)?)?;
    m.add_function(wrap_pyfunction!(study::densities, m)?)?;
    m.add_function(wrap_pyfunction!(paper_fll, m)?)?;
    m.add_function(wrap_pyfunction!(local_anchors, m)?)?;
    m.add_function(wrap_pyfunction!(_selftest_panic, m)?)?;
    m.add("FuzzyPilotError", py.get_type::<FuzzyPilotError>())?;
    m.add("FisFileError", py.get_type::<FisFileError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}

//! The package's exception classes and the conversion of every Rust error into one of them;
//! a Rust panic becomes `InternalError`, never a `PanicException`.

use fuzzypilot::StudyError;
use fuzzypilot_fuzzy::FisError;
use fuzzypilot_sim::SimError;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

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
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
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

pub(crate) fn fis_err(e: FisError) -> PyErr {
    FisFileError::new_err(e.to_string())
}

pub(crate) fn sim_err(e: SimError) -> PyErr {
    match e {
        SimError::Params(m) => ParameterError::new_err(m),
        SimError::Fuzzy(f) => fis_err(f),
        other => ScenarioError::new_err(other.to_string()),
    }
}

pub(crate) fn study_err(e: StudyError) -> PyErr {
    match e {
        StudyError::Sim(s) => sim_err(s),
        StudyError::Fuzzy(f) => fis_err(f),
        StudyError::Optimal(o) => ScenarioError::new_err(o.to_string()),
        StudyError::Options(m) | StudyError::Config(m) => ParameterError::new_err(m),
        StudyError::Io(m) => FuzzyPilotError::new_err(m),
    }
}

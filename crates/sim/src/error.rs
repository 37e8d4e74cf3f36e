//! Errors of the simulator.

/// What can go wrong when reading a scenario or setting up a flight. Every message names the
/// field, obstacle or target at fault.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario is malformed or impossible (field named in the message).
    #[error("{0}")]
    Scenario(String),
    /// Vehicle or flight parameters are impossible.
    #[error("{0}")]
    Params(String),
    /// The fuzzy controller could not be built.
    #[error(transparent)]
    Fuzzy(#[from] fuzzypilot_fuzzy::FisError),
    /// The generator could not find an environment within its attempts.
    #[error("{0}")]
    Generator(String),
    /// A map or problem file is malformed (file, line and column named in the message).
    #[error("{0}")]
    Map(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

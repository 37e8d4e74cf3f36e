//! Errors of the study runner and CLI.

/// What can stop a study or a command. Messages name the option, file or field at fault.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Bad command-line options.
    #[error("{0}")]
    Options(String),
    /// A bad config file.
    #[error("{0}")]
    Config(String),
    /// Reading or writing a file failed.
    #[error("{0}")]
    Io(String),
    /// The simulator refused (bad scenario, impossible parameters).
    #[error(transparent)]
    Sim(#[from] fuzzypilot_sim::SimError),
    /// A fuzzy system file is bad.
    #[error(transparent)]
    Fuzzy(#[from] fuzzypilot_fuzzy::FisError),
    /// No optimal path exists.
    #[error(transparent)]
    Optimal(#[from] fuzzypilot_baselines::OptimalError),
}

//! Errors of building, loading and evaluating fuzzy systems.

use std::path::PathBuf;

/// Everything that can go wrong with a fuzzy system. Each variant says where: the variable,
/// the term or the rule, and for files the path and line.
#[derive(Debug, thiserror::Error)]
pub enum FisError {
    /// The system is inconsistent (a reversed range, a rule naming an unknown term, ...).
    /// Raised by [`crate::Engine::new`]; fix the description.
    #[error("{0}")]
    Invalid(String),
    /// A rule could not be parsed or resolved.
    #[error("rule block `{block}`, rule {index} (`{text}`): {reason}")]
    Rule {
        /// Rule block name.
        block: String,
        /// 1-based rule number in the block.
        index: usize,
        /// The rule text.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// A text file could not be parsed.
    #[error("{file}:{line}: {reason}")]
    Parse {
        /// File name (or `<string>`).
        file: String,
        /// 1-based line number.
        line: usize,
        /// What was expected.
        reason: String,
    },
    /// A JSON description could not be read.
    #[error("{file}: {reason}")]
    Json {
        /// File name (or `<string>`).
        file: String,
        /// serde_json's message, with line and column.
        reason: String,
    },
    /// The system cannot be written in the requested format.
    #[error("cannot write as {format}: {reason}")]
    Unsupported {
        /// Target format.
        format: &'static str,
        /// Which feature has no equivalent.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Evaluation was called with the wrong number of inputs.
    #[error("expected {expected} input values, got {got}")]
    InputCount {
        /// Inputs of the engine.
        expected: usize,
        /// Values given.
        got: usize,
    },
}

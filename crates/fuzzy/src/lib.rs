//! # fuzzypilot-fuzzy
//!
//! A fuzzy inference engine that stands on its own: Mamdani and Takagi-Sugeno systems with
//! fuzzylite's terms, hedges, norms and defuzzifiers, read from and written to fuzzylite's FLL,
//! MATLAB's `.fis` and a JSON form. It knows nothing of UAVs.
//!
//! * [`Fis`] is the editable description (what files hold); [`Engine::new`] compiles it into an
//!   immutable, `Send + Sync` engine with names resolved to indices.
//! * Each thread evaluates with its own [`Workspace`] (scratch buffers and the previous outputs
//!   for `lock_previous`), so rayon threads share one engine without locks.
//! * Two evaluation [`Mode`]s. `Exact` (the default) is resolution-free. Centroid, bisector and
//!   the maxima defuzzifiers have closed forms over breakpoints when the aggregate is piecewise
//!   linear: max aggregation, min or product implication, Triangle / Trapezoid / Rectangle /
//!   Ramp / Discrete terms, no consequent hedges. Otherwise centroid and bisector come from
//!   adaptive Gauss-Kronrod quadrature to a relative 1e-12, and the maxima from the file's
//!   resolution or [`DEFAULT_RESOLUTION`] samples. `Fuzzylite` integrates as fuzzylite does
//!   ([`sampled`]), and reproduces the datasets of all 39 of its example systems
//!   (docs/fuzzylite.md).
//! * Rule bases of plain conjunctions into max-aggregated outputs (most Mamdani systems, the
//!   paper's controller among them) run on a compact rule table that skips rules whose first
//!   proposition is zero; it gives the general rule loop's results bit for bit (tested). The
//!   paper's controller evaluates in about 0.2 µs (`cargo bench --bench rule_eval`).
//!
//! ```
//! use fuzzypilot_fuzzy::{load_str, Format};
//! let fis = load_str("[System]
//! Name='tip'
//! Type='sugeno'
//! NumInputs=1
//! NumOutputs=1
//! NumRules=2
//! [Input1]
//! Name='service'
//! Range=[0 10]
//! NumMFs=2
//! MF1='poor':'trapmf',[0 0 2 8]
//! MF2='good':'trapmf',[2 8 10 10]
//! [Output1]
//! Name='tip'
//! Range=[0 30]
//! NumMFs=2
//! MF1='low':'constant',[5]
//! MF2='high':'linear',[2 10]
//! [Rules]
//! 1, 1 (1) : 1
//! 2, 2 (1) : 1
//! ", Format::Fis, "<doc>").unwrap();
//! let engine = fuzzypilot_fuzzy::Engine::new(fis).unwrap();
//! let mut ws = engine.workspace();
//! let mut out = [0.0];
//! engine.evaluate(&[5.0], &mut ws, &mut out).unwrap();
//! // both rules at 0.5: (0.5 * 5 + 0.5 * (2 * 5 + 10)) / 1
//! assert!((out[0] - 12.5).abs() < 1e-12);
//! // A weighted system does not sample, so fuzzylite's way gives the same.
//! engine.evaluate_mode(&[5.0], &mut ws, &mut out, fuzzypilot_fuzzy::Mode::Fuzzylite).unwrap();
//! assert!((out[0] - 12.5).abs() < 1e-12);
//! ```

mod caps;
mod compile;
mod defuzz;
mod engine;
mod error;
mod fast;
pub mod fll;
pub mod formula;
pub mod matlab;
mod model;
mod norm;
mod quadrature;
mod rule;
pub mod sampled;
mod term;

use std::path::Path;

pub use engine::{Engine, Mode, Workspace};
pub use error::FisError;
pub use model::{
    DEFAULT_RESOLUTION, Defuzzifier, Fis, InputVariable, OutputVariable, RuleBlock, WeightedKind,
};
pub use norm::{Hedge, SNorm, TNorm};
pub use term::{Shape, ShapeError, Term};

/// A file format of fuzzy systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// fuzzylite's FLL.
    Fll,
    /// MATLAB's `.fis`.
    Fis,
    /// This crate's JSON (serde of [`Fis`]).
    Json,
}

impl Format {
    /// The format of a path, by extension (`.fll`, `.fis`, `.json`).
    pub fn from_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "fll" => Some(Format::Fll),
            "fis" => Some(Format::Fis),
            "json" => Some(Format::Json),
            _ => None,
        }
    }

    /// Parses `fis`, `fll` or `json`.
    pub fn from_name(s: &str) -> Option<Format> {
        match s {
            "fll" => Some(Format::Fll),
            "fis" => Some(Format::Fis),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

fn format_of(path: &Path) -> Result<Format, FisError> {
    Format::from_path(path).ok_or_else(|| {
        FisError::Invalid(format!(
            "{}: unknown fuzzy system format (expected a .fll, .fis or .json file)",
            path.display()
        ))
    })
}

/// Parses a description from text. `file` names the source in error messages.
pub fn load_str(text: &str, format: Format, file: &str) -> Result<Fis, FisError> {
    if text.trim().is_empty() {
        return Err(FisError::Parse {
            file: file.into(),
            line: 1,
            reason: "the file is empty".into(),
        });
    }
    match format {
        Format::Fll => fll::parse_str(text, file),
        Format::Fis => matlab::parse_str(text, file),
        Format::Json => serde_json::from_str(text).map_err(|e| FisError::Json {
            file: file.into(),
            reason: e.to_string(),
        }),
    }
}

/// Reads a description from a file, the format chosen by its extension, and checks it compiles.
pub fn load(path: impl AsRef<Path>) -> Result<Fis, FisError> {
    let path = path.as_ref();
    let format = format_of(path)?;
    let bytes = std::fs::read(path).map_err(|source| FisError::Io {
        path: path.into(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| FisError::Parse {
        file: path.display().to_string(),
        line: 1,
        reason: format!(
            "not a text file (invalid UTF-8 at byte {})",
            e.utf8_error().valid_up_to()
        ),
    })?;
    if text.contains('\0') {
        return Err(FisError::Parse {
            file: path.display().to_string(),
            line: 1,
            reason: "not a text file (contains NUL bytes)".into(),
        });
    }
    let fis = load_str(&text, format, &path.display().to_string())?;
    Engine::new(fis.clone()).map_err(|e| match e {
        FisError::Invalid(m) => FisError::Invalid(format!("{}: {m}", path.display())),
        FisError::Rule {
            block,
            index,
            text,
            reason,
        } => FisError::Invalid(format!(
            "{}: rule block `{block}`, rule {index} (`{text}`): {reason}",
            path.display()
        )),
        other => other,
    })?;
    Ok(fis)
}

/// Writes a description as text in `format`.
pub fn to_string(fis: &Fis, format: Format) -> Result<String, FisError> {
    match format {
        Format::Fll => Ok(fll::to_string(fis)),
        Format::Fis => matlab::to_string(fis),
        Format::Json => {
            serde_json::to_string_pretty(fis).map_err(|e| FisError::Invalid(e.to_string()))
        }
    }
}

/// Writes a description to a file, the format chosen by its extension.
pub fn save(fis: &Fis, path: impl AsRef<Path>) -> Result<(), FisError> {
    let path = path.as_ref();
    let format = format_of(path)?;
    std::fs::write(path, to_string(fis, format)?).map_err(|source| FisError::Io {
        path: path.into(),
        source,
    })
}

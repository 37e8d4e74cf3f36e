//! The editable description of a fuzzy inference system (what the file formats read and write).

use serde::{Deserialize, Serialize};

use crate::norm::{SNorm, TNorm};
use crate::term::Term;

/// A fuzzy inference system as described by a file: variables, terms and rule text.
/// Compile it with [`crate::Engine::new`] to evaluate it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fis {
    /// Engine name.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Input variables, in the order of evaluation inputs.
    pub inputs: Vec<InputVariable>,
    /// Output variables, in the order of evaluation outputs.
    pub outputs: Vec<OutputVariable>,
    /// Rule blocks; all are evaluated.
    pub rule_blocks: Vec<RuleBlock>,
}

/// An input variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputVariable {
    /// Name used by the rules.
    pub name: String,
    /// Lower end of the range.
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Clamp the input value into the range before fuzzification (fuzzylite `lock-range`).
    #[serde(default)]
    pub lock_range: bool,
    /// Linguistic terms.
    pub terms: Vec<Term>,
}

/// How an output's aggregated fuzzy set (or its weighted terms) becomes a crisp value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", deny_unknown_fields)]
pub enum Defuzzifier {
    /// Centre of area. Exact for piecewise-linear aggregates, else numeric with `resolution`
    /// samples (default [`DEFAULT_RESOLUTION`]).
    Centroid {
        /// Samples of the numeric integral (ignored when the exact form applies).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resolution: Option<u32>,
    },
    /// The point splitting the area in halves. Exact for piecewise-linear aggregates.
    Bisector {
        /// Samples of the numeric integral (ignored when the exact form applies).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resolution: Option<u32>,
    },
    /// Mean of the smallest and largest points of maximum membership.
    MeanOfMaximum {
        /// Samples of the numeric search (ignored when the exact form applies).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resolution: Option<u32>,
    },
    /// Smallest point of maximum membership.
    SmallestOfMaximum {
        /// Samples of the numeric search (ignored when the exact form applies).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resolution: Option<u32>,
    },
    /// Largest point of maximum membership.
    LargestOfMaximum {
        /// Samples of the numeric search (ignored when the exact form applies).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resolution: Option<u32>,
    },
    /// `sum(w z) / sum(w)` over the activated terms: z is a Constant / Linear term's value
    /// (Takagi-Sugeno) or where a monotonic term reaches the activation w (Tsukamoto).
    WeightedAverage {
        /// fuzzylite's type token (`Automatic` when absent: inferred from the terms).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kind: Option<WeightedKind>,
    },
    /// `sum(w z)`, z as for [`Defuzzifier::WeightedAverage`].
    WeightedSum {
        /// fuzzylite's type token (`Automatic` when absent).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kind: Option<WeightedKind>,
    },
}

/// How a weighted defuzzifier reads a term (fuzzylite writes it after the defuzzifier's name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum WeightedKind {
    /// Takagi-Sugeno when every term is Constant, Linear or Function; Tsukamoto otherwise.
    Automatic,
    /// z is the term's value at the inputs.
    TakagiSugeno,
    /// z is the point where the monotonic term's membership equals the activation.
    Tsukamoto,
}

impl WeightedKind {
    /// fuzzylite's token.
    pub fn name(self) -> &'static str {
        match self {
            WeightedKind::Automatic => "Automatic",
            WeightedKind::TakagiSugeno => "TakagiSugeno",
            WeightedKind::Tsukamoto => "Tsukamoto",
        }
    }

    /// Parses fuzzylite's token.
    pub fn parse(s: &str) -> Option<WeightedKind> {
        Some(match s {
            "Automatic" => WeightedKind::Automatic,
            "TakagiSugeno" => WeightedKind::TakagiSugeno,
            "Tsukamoto" => WeightedKind::Tsukamoto,
            _ => return None,
        })
    }
}

/// Numeric resolution used when a file gives none and the exact form does not apply.
/// Higher than fuzzylite's or MATLAB's defaults on purpose: a `.fis` file carries no
/// resolution, and users compare our numbers with exact references.
pub const DEFAULT_RESOLUTION: u32 = 10_000;

impl Defuzzifier {
    /// fuzzylite's class name.
    pub fn name(&self) -> &'static str {
        match self {
            Defuzzifier::Centroid { .. } => "Centroid",
            Defuzzifier::Bisector { .. } => "Bisector",
            Defuzzifier::MeanOfMaximum { .. } => "MeanOfMaximum",
            Defuzzifier::SmallestOfMaximum { .. } => "SmallestOfMaximum",
            Defuzzifier::LargestOfMaximum { .. } => "LargestOfMaximum",
            Defuzzifier::WeightedAverage { .. } => "WeightedAverage",
            Defuzzifier::WeightedSum { .. } => "WeightedSum",
        }
    }

    /// The numeric resolution, when the defuzzifier integrates.
    pub fn resolution(&self) -> Option<u32> {
        match *self {
            Defuzzifier::Centroid { resolution }
            | Defuzzifier::Bisector { resolution }
            | Defuzzifier::MeanOfMaximum { resolution }
            | Defuzzifier::SmallestOfMaximum { resolution }
            | Defuzzifier::LargestOfMaximum { resolution } => resolution,
            _ => None,
        }
    }

    /// Builds from fuzzylite's class name and optional resolution.
    pub fn from_name(name: &str, resolution: Option<u32>) -> Option<Defuzzifier> {
        Some(match name {
            "Centroid" => Defuzzifier::Centroid { resolution },
            "Bisector" => Defuzzifier::Bisector { resolution },
            "MeanOfMaximum" => Defuzzifier::MeanOfMaximum { resolution },
            "SmallestOfMaximum" => Defuzzifier::SmallestOfMaximum { resolution },
            "LargestOfMaximum" => Defuzzifier::LargestOfMaximum { resolution },
            "WeightedAverage" => Defuzzifier::WeightedAverage { kind: None },
            "WeightedSum" => Defuzzifier::WeightedSum { kind: None },
            _ => return None,
        })
    }

    /// True for the Takagi-Sugeno defuzzifiers.
    pub fn is_weighted(&self) -> bool {
        matches!(
            self,
            Defuzzifier::WeightedAverage { .. } | Defuzzifier::WeightedSum { .. }
        )
    }

    /// The weighted defuzzifier's type token, when one was given.
    pub fn weighted_kind(&self) -> Option<WeightedKind> {
        match *self {
            Defuzzifier::WeightedAverage { kind } | Defuzzifier::WeightedSum { kind } => kind,
            _ => None,
        }
    }
}

/// An output variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputVariable {
    /// Name used by the rules.
    pub name: String,
    /// Lower end of the range (and of the defuzzification integral).
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Clamp the crisp output into the range (fuzzylite `lock-range`).
    #[serde(default)]
    pub lock_range: bool,
    /// How activated terms are combined (Mamdani); `None` for Takagi-Sugeno.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aggregation: Option<SNorm>,
    /// The defuzzifier.
    pub defuzzifier: Defuzzifier,
    /// Value when no rule fires; `None` means NaN.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default: Option<f64>,
    /// When no rule fires, keep the previous valid output (before falling back to `default`).
    #[serde(default)]
    pub lock_previous: bool,
    /// Linguistic terms.
    pub terms: Vec<Term>,
}

/// A set of rules sharing operators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleBlock {
    /// Block name (may be empty).
    #[serde(default)]
    pub name: String,
    /// T-norm of `and`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conjunction: Option<TNorm>,
    /// S-norm of `or`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disjunction: Option<SNorm>,
    /// T-norm applied between a rule's activation and its consequent terms (Mamdani).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub implication: Option<TNorm>,
    /// Rules in fuzzylite syntax: `if x is a and (y is very b or z is c) then o is d with 0.5`.
    pub rules: Vec<String>,
}

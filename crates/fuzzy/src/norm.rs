//! T-norms (conjunction, implication) and S-norms (disjunction, aggregation), as in fuzzylite.

use serde::{Deserialize, Serialize};

/// A triangular norm: fuzzy `and`, and the implication of Mamdani rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TNorm {
    /// `min(a, b)`
    Minimum,
    /// `a * b`
    AlgebraicProduct,
    /// `max(0, a + b - 1)`
    BoundedDifference,
    /// `min(a, b)` when `max(a, b) == 1`, else 0
    DrasticProduct,
    /// `a b / (2 - (a + b - a b))`
    EinsteinProduct,
    /// `a b / (a + b - a b)`
    HamacherProduct,
    /// `min(a, b)` when `a + b > 1`, else 0
    NilpotentMinimum,
}

/// A triangular conorm: fuzzy `or`, and the aggregation of Mamdani outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SNorm {
    /// `max(a, b)`
    Maximum,
    /// `a + b - a b`
    AlgebraicSum,
    /// `min(1, a + b)`
    BoundedSum,
    /// `max(a, b)` when `min(a, b) == 0`, else 1
    DrasticSum,
    /// `(a + b) / (1 + a b)`
    EinsteinSum,
    /// `(a + b - 2 a b) / (1 - a b)`
    HamacherSum,
    /// `max(a, b)` when `a + b < 1`, else 1
    NilpotentMaximum,
    /// `(a + b) / max(1, max(a, b))`
    NormalizedSum,
    /// `a + b`
    UnboundedSum,
}

impl TNorm {
    /// Applies the norm.
    ///
    /// ```
    /// use fuzzypilot_fuzzy::TNorm;
    /// assert_eq!(TNorm::AlgebraicProduct.apply(0.5, 0.4), 0.2);
    /// ```
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Minimum => a.min(b),
            TNorm::AlgebraicProduct => a * b,
            TNorm::BoundedDifference => (a + b - 1.0).max(0.0),
            TNorm::DrasticProduct => {
                if a.max(b) == 1.0 {
                    a.min(b)
                } else {
                    0.0
                }
            }
            TNorm::EinsteinProduct => (a * b) / (2.0 - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if a + b == 0.0 {
                    0.0
                } else {
                    (a * b) / (a + b - a * b)
                }
            }
            TNorm::NilpotentMinimum => {
                if a + b > 1.0 {
                    a.min(b)
                } else {
                    0.0
                }
            }
        }
    }

    /// All variants, in declaration order.
    pub const ALL: [TNorm; 7] = [
        TNorm::Minimum,
        TNorm::AlgebraicProduct,
        TNorm::BoundedDifference,
        TNorm::DrasticProduct,
        TNorm::EinsteinProduct,
        TNorm::HamacherProduct,
        TNorm::NilpotentMinimum,
    ];

    /// fuzzylite's class name.
    pub fn name(self) -> &'static str {
        match self {
            TNorm::Minimum => "Minimum",
            TNorm::AlgebraicProduct => "AlgebraicProduct",
            TNorm::BoundedDifference => "BoundedDifference",
            TNorm::DrasticProduct => "DrasticProduct",
            TNorm::EinsteinProduct => "EinsteinProduct",
            TNorm::HamacherProduct => "HamacherProduct",
            TNorm::NilpotentMinimum => "NilpotentMinimum",
        }
    }

    /// Parses fuzzylite's class name.
    pub fn from_name(s: &str) -> Option<TNorm> {
        TNorm::ALL.into_iter().find(|t| t.name() == s)
    }
}

impl SNorm {
    /// Applies the conorm.
    ///
    /// ```
    /// use fuzzypilot_fuzzy::SNorm;
    /// assert_eq!(SNorm::AlgebraicSum.apply(0.5, 0.5), 0.75);
    /// ```
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Maximum => a.max(b),
            SNorm::AlgebraicSum => a + b - a * b,
            SNorm::BoundedSum => (a + b).min(1.0),
            SNorm::DrasticSum => {
                if a.min(b) == 0.0 {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
            SNorm::HamacherSum => {
                if a * b == 1.0 {
                    1.0
                } else {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                }
            }
            SNorm::NilpotentMaximum => {
                if a + b < 1.0 {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::NormalizedSum => (a + b) / 1.0f64.max(a.max(b)),
            SNorm::UnboundedSum => a + b,
        }
    }

    /// All variants, in declaration order.
    pub const ALL: [SNorm; 9] = [
        SNorm::Maximum,
        SNorm::AlgebraicSum,
        SNorm::BoundedSum,
        SNorm::DrasticSum,
        SNorm::EinsteinSum,
        SNorm::HamacherSum,
        SNorm::NilpotentMaximum,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
    ];

    /// fuzzylite's class name.
    pub fn name(self) -> &'static str {
        match self {
            SNorm::Maximum => "Maximum",
            SNorm::AlgebraicSum => "AlgebraicSum",
            SNorm::BoundedSum => "BoundedSum",
            SNorm::DrasticSum => "DrasticSum",
            SNorm::EinsteinSum => "EinsteinSum",
            SNorm::HamacherSum => "HamacherSum",
            SNorm::NilpotentMaximum => "NilpotentMaximum",
            SNorm::NormalizedSum => "NormalizedSum",
            SNorm::UnboundedSum => "UnboundedSum",
        }
    }

    /// Parses fuzzylite's class name.
    pub fn from_name(s: &str) -> Option<SNorm> {
        SNorm::ALL.into_iter().find(|t| t.name() == s)
    }
}

/// A hedge modifies a proposition's membership: `x is very small`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Hedge {
    /// `1 - x`
    Not,
    /// `x^2`
    Very,
    /// `sqrt(x)`
    Somewhat,
    /// `2x^2` below 0.5, `1 - 2(1-x)^2` above
    Extremely,
    /// `sqrt(x/2)` below 0.5, `1 - sqrt((1-x)/2)` above
    Seldom,
    /// always 1 (the proposition is ignored)
    Any,
}

impl Hedge {
    /// Applies the hedge to a membership degree.
    ///
    /// ```
    /// use fuzzypilot_fuzzy::Hedge;
    /// assert_eq!(Hedge::Very.apply(0.5), 0.25);
    /// ```
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Hedge::Not => 1.0 - x,
            Hedge::Very => x * x,
            Hedge::Somewhat => x.sqrt(),
            Hedge::Extremely => {
                if x <= 0.5 {
                    2.0 * x * x
                } else {
                    1.0 - 2.0 * (1.0 - x) * (1.0 - x)
                }
            }
            Hedge::Seldom => {
                if x <= 0.5 {
                    (0.5 * x).sqrt()
                } else {
                    1.0 - (0.5 * (1.0 - x)).sqrt()
                }
            }
            Hedge::Any => 1.0,
        }
    }

    /// The keyword in rule text.
    pub fn keyword(self) -> &'static str {
        match self {
            Hedge::Not => "not",
            Hedge::Very => "very",
            Hedge::Somewhat => "somewhat",
            Hedge::Extremely => "extremely",
            Hedge::Seldom => "seldom",
            Hedge::Any => "any",
        }
    }

    /// Parses a keyword.
    pub fn from_keyword(s: &str) -> Option<Hedge> {
        [
            Hedge::Not,
            Hedge::Very,
            Hedge::Somewhat,
            Hedge::Extremely,
            Hedge::Seldom,
            Hedge::Any,
        ]
        .into_iter()
        .find(|h| h.keyword() == s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_norms() {
        let (a, b) = (0.6, 0.8);
        let t = |n: TNorm| n.apply(a, b);
        assert_eq!(t(TNorm::Minimum), 0.6);
        assert!((t(TNorm::AlgebraicProduct) - 0.48).abs() < 1e-15);
        assert!((t(TNorm::BoundedDifference) - 0.4).abs() < 1e-15);
        assert_eq!(t(TNorm::DrasticProduct), 0.0);
        assert_eq!(TNorm::DrasticProduct.apply(1.0, 0.3), 0.3);
        assert!((t(TNorm::EinsteinProduct) - 0.48 / (2.0 - 0.92)).abs() < 1e-15);
        assert!((t(TNorm::HamacherProduct) - 0.48 / 0.92).abs() < 1e-15);
        assert_eq!(t(TNorm::NilpotentMinimum), 0.6);
        assert_eq!(TNorm::NilpotentMinimum.apply(0.3, 0.4), 0.0);
        let s = |n: SNorm| n.apply(a, b);
        assert_eq!(s(SNorm::Maximum), 0.8);
        assert!((s(SNorm::AlgebraicSum) - 0.92).abs() < 1e-15);
        assert_eq!(s(SNorm::BoundedSum), 1.0);
        assert_eq!(s(SNorm::DrasticSum), 1.0);
        assert_eq!(SNorm::DrasticSum.apply(0.0, 0.3), 0.3);
        assert!((s(SNorm::EinsteinSum) - 1.4 / 1.48).abs() < 1e-15);
        assert!((s(SNorm::HamacherSum) - (1.4 - 0.96) / 0.52).abs() < 1e-15);
        assert_eq!(s(SNorm::NilpotentMaximum), 1.0);
        assert_eq!(SNorm::NilpotentMaximum.apply(0.2, 0.3), 0.3);
        assert!((s(SNorm::NormalizedSum) - 1.4).abs() < 1e-15);
        assert!((SNorm::NormalizedSum.apply(0.2, 0.3) - 0.5).abs() < 1e-15);
        assert!((s(SNorm::UnboundedSum) - 1.4).abs() < 1e-15);
    }

    #[test]
    fn hand_computed_hedges() {
        assert_eq!(Hedge::Not.apply(0.25), 0.75);
        assert_eq!(Hedge::Somewhat.apply(0.25), 0.5);
        assert_eq!(Hedge::Extremely.apply(0.25), 0.125);
        assert_eq!(Hedge::Extremely.apply(0.75), 0.875);
        assert_eq!(Hedge::Seldom.apply(0.5), 0.5);
        assert_eq!(Hedge::Seldom.apply(0.32), 0.4);
        assert_eq!(Hedge::Any.apply(0.0), 1.0);
    }

    #[test]
    fn names_round_trip() {
        for t in TNorm::ALL {
            assert_eq!(TNorm::from_name(t.name()), Some(t));
        }
        for s in SNorm::ALL {
            assert_eq!(SNorm::from_name(s.name()), Some(s));
        }
    }
}

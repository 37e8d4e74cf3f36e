//! Membership functions (linguistic terms) with fuzzylite's meaning.

use serde::{Deserialize, Serialize};

use crate::formula::Formula;

/// The shape of a linguistic term. Parameters follow fuzzylite's order (see each variant);
/// `height` scales the membership (1 unless given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", deny_unknown_fields)]
#[allow(missing_docs)] // the fields are named as in fuzzylite's documentation
pub enum Shape {
    /// Rises from `a` to a peak at `b`, falls to `c`.
    Triangle { a: f64, b: f64, c: f64 },
    /// Rises from `a` to `b`, flat to `c`, falls to `d`.
    Trapezoid { a: f64, b: f64, c: f64, d: f64 },
    /// 1 on `[start, end]`, 0 elsewhere.
    Rectangle { start: f64, end: f64 },
    /// Linear from 0 at `start` to 1 at `end` (decreasing when `end < start`).
    Ramp { start: f64, end: f64 },
    /// `exp(-(x-mean)^2 / (2 sd^2))`.
    Gaussian { mean: f64, sd: f64 },
    /// Left half of one Gaussian, 1 between the means, right half of another.
    GaussianProduct {
        mean_a: f64,
        sd_a: f64,
        mean_b: f64,
        sd_b: f64,
    },
    /// Generalized bell `1 / (1 + |(x-center)/width|^(2 slope))`.
    Bell { center: f64, width: f64, slope: f64 },
    /// `1 / (1 + exp(-slope (x - inflection)))`.
    Sigmoid { inflection: f64, slope: f64 },
    /// `|sig(x; left, rising) - sig(x; right, falling)|`.
    SigmoidDifference {
        left: f64,
        rising: f64,
        falling: f64,
        right: f64,
    },
    /// `sig(x; left, rising) * sig(x; right, falling)`.
    SigmoidProduct {
        left: f64,
        rising: f64,
        falling: f64,
        right: f64,
    },
    /// Smooth spline step from 0 at `start` to 1 at `end`.
    SShape { start: f64, end: f64 },
    /// Smooth spline step from 1 at `start` to 0 at `end`.
    ZShape { start: f64, end: f64 },
    /// `SShape(bottom_left, top_left) * ZShape(top_right, bottom_right)`.
    PiShape {
        bottom_left: f64,
        top_left: f64,
        top_right: f64,
        bottom_right: f64,
    },
    /// Raised cosine of the given `width` around `center`.
    Cosine { center: f64, width: f64 },
    /// `exp(-|10 / width (x - center)|)`.
    Spike { center: f64, width: f64 },
    /// Concave curve reaching 1 at `end`, 0.5 at `inflection`.
    Concave { inflection: f64, end: f64 },
    /// Linear interpolation between `(x, y)` points sorted by `x`; constant beyond them.
    Discrete { xy: Vec<(f64, f64)> },
    /// Takagi-Sugeno constant output.
    Constant { value: f64 },
    /// Takagi-Sugeno linear output: `sum(coefficients[i] * input[i]) + coefficients[n]`.
    Linear { coefficients: Vec<f64> },
    /// Takagi-Sugeno output given by a formula of the inputs' and outputs' names (and `x`, the
    /// argument), e.g. `sin(inputX)/inputX` (see [`crate::formula`]).
    Function { formula: Formula },
}

/// A shape of a fixed number of parameters: fuzzylite's class name, how to build it from
/// its parameters in fuzzylite's order, and its MATLAB `.fis` name with the parameter order
/// there. The one table the FLL and `.fis` readers and the `.fis` writer share.
pub(crate) struct ShapeSpec {
    /// fuzzylite's class name.
    pub name: &'static str,
    /// The shape from its parameters in fuzzylite's order ([`Shape::params`]'s).
    pub build: fn(&[f64]) -> Shape,
    /// The `.fis` type (MATLAB's, or fuzzylite's extension for shapes MATLAB lacks).
    pub matlab: &'static str,
    /// `matlab_order[k]`: the position in fuzzylite's order of MATLAB's k-th parameter.
    pub matlab_order: &'static [usize],
}

impl ShapeSpec {
    /// The spec of fuzzylite's class `name`.
    pub fn named(name: &str) -> Option<&'static ShapeSpec> {
        SHAPES.iter().find(|s| s.name == name)
    }

    /// The spec of the `.fis` type `matlab`.
    pub fn of_matlab(matlab: &str) -> Option<&'static ShapeSpec> {
        SHAPES.iter().find(|s| s.matlab == matlab)
    }

    /// The number of parameters.
    pub fn arity(&self) -> usize {
        self.matlab_order.len()
    }
}

const IN_ORDER_2: &[usize] = &[0, 1];
const IN_ORDER_4: &[usize] = &[0, 1, 2, 3];
/// MATLAB's sigmoid pairs put the slope first: `[rising left falling right]`.
const SIGMOID_PAIR: &[usize] = &[1, 0, 2, 3];

/// Every fixed-arity shape (Discrete, Linear and Function have their own syntax): fuzzylite's
/// name, the `.fis` name, the `.fis` parameter order, the constructor.
#[rustfmt::skip]
pub(crate) const SHAPES: [ShapeSpec; 17] = [
    spec("Triangle", "trimf", &[0, 1, 2], |p| Shape::Triangle { a: p[0], b: p[1], c: p[2] }),
    spec("Trapezoid", "trapmf", IN_ORDER_4, |p| Shape::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] }),
    spec("Rectangle", "rectmf", IN_ORDER_2, |p| Shape::Rectangle { start: p[0], end: p[1] }),
    spec("Ramp", "rampmf", IN_ORDER_2, |p| Shape::Ramp { start: p[0], end: p[1] }),
    spec("Gaussian", "gaussmf", &[1, 0], |p| Shape::Gaussian { mean: p[0], sd: p[1] }),
    spec("GaussianProduct", "gauss2mf", &[1, 0, 3, 2], |p| Shape::GaussianProduct { mean_a: p[0], sd_a: p[1], mean_b: p[2], sd_b: p[3] }),
    spec("Bell", "gbellmf", &[1, 2, 0], |p| Shape::Bell { center: p[0], width: p[1], slope: p[2] }),
    spec("Sigmoid", "sigmf", &[1, 0], |p| Shape::Sigmoid { inflection: p[0], slope: p[1] }),
    spec("SigmoidDifference", "dsigmf", SIGMOID_PAIR, |p| Shape::SigmoidDifference { left: p[0], rising: p[1], falling: p[2], right: p[3] }),
    spec("SigmoidProduct", "psigmf", SIGMOID_PAIR, |p| Shape::SigmoidProduct { left: p[0], rising: p[1], falling: p[2], right: p[3] }),
    spec("SShape", "smf", IN_ORDER_2, |p| Shape::SShape { start: p[0], end: p[1] }),
    spec("ZShape", "zmf", IN_ORDER_2, |p| Shape::ZShape { start: p[0], end: p[1] }),
    spec("PiShape", "pimf", IN_ORDER_4, |p| Shape::PiShape { bottom_left: p[0], top_left: p[1], top_right: p[2], bottom_right: p[3] }),
    spec("Cosine", "cosinemf", IN_ORDER_2, |p| Shape::Cosine { center: p[0], width: p[1] }),
    spec("Spike", "spikemf", IN_ORDER_2, |p| Shape::Spike { center: p[0], width: p[1] }),
    spec("Concave", "concavemf", IN_ORDER_2, |p| Shape::Concave { inflection: p[0], end: p[1] }),
    spec("Constant", "constant", &[0], |p| Shape::Constant { value: p[0] }),
];

const fn spec(
    name: &'static str,
    matlab: &'static str,
    matlab_order: &'static [usize],
    build: fn(&[f64]) -> Shape,
) -> ShapeSpec {
    ShapeSpec {
        name,
        build,
        matlab,
        matlab_order,
    }
}

/// A named term of a variable. (serde's `flatten` cannot deny unknown fields here; the
/// shape's parameters are still checked by name.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Term {
    /// Name used by the rules.
    pub name: String,
    /// Membership function.
    #[serde(flatten)]
    pub shape: Shape,
    /// Scale of the membership function (fuzzylite's optional last parameter).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub height: f64,
}

fn one() -> f64 {
    1.0
}
fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl Term {
    /// A term of height 1.
    pub fn new(name: impl Into<String>, shape: Shape) -> Self {
        Term {
            name: name.into(),
            shape,
            height: 1.0,
        }
    }

    /// Membership of `x`. `inputs` is only read by [`Shape::Linear`].
    ///
    /// ```
    /// use fuzzypilot_fuzzy::{Term, Shape};
    /// let t = Term::new("mid", Shape::Triangle { a: 0.0, b: 1.0, c: 3.0 });
    /// assert_eq!(t.membership(0.5, &[]), 0.5);
    /// assert_eq!(t.membership(2.0, &[]), 0.5);
    /// ```
    pub fn membership(&self, x: f64, inputs: &[f64]) -> f64 {
        if x.is_nan()
            && !matches!(
                self.shape,
                Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. }
            )
        {
            return f64::NAN;
        }
        self.height * self.shape.eval(x, inputs)
    }

    /// True when the membership is never negative (a conservative check: shapes whose value
    /// can dip below zero for some parameters answer false).
    pub fn is_nonnegative(&self) -> bool {
        self.height >= 0.0
            && match &self.shape {
                Shape::Triangle { .. }
                | Shape::Trapezoid { .. }
                | Shape::Rectangle { .. }
                | Shape::Ramp { .. }
                | Shape::Gaussian { .. }
                | Shape::GaussianProduct { .. }
                | Shape::Bell { .. }
                | Shape::Sigmoid { .. }
                | Shape::SShape { .. }
                | Shape::ZShape { .. }
                | Shape::PiShape { .. }
                | Shape::Cosine { .. }
                | Shape::Spike { .. } => true,
                Shape::Discrete { xy } => xy.iter().all(|p| p.1 >= 0.0),
                _ => false,
            }
    }

    /// True when the membership is piecewise linear in `x` (exact integration applies).
    pub fn is_piecewise_linear(&self) -> bool {
        matches!(
            self.shape,
            Shape::Triangle { .. }
                | Shape::Trapezoid { .. }
                | Shape::Rectangle { .. }
                | Shape::Ramp { .. }
                | Shape::Discrete { .. }
        )
    }

    /// Breakpoints of a piecewise-linear term (where its slope may change).
    pub(crate) fn breakpoints(&self, out: &mut Vec<f64>) {
        match &self.shape {
            Shape::Triangle { a, b, c } => out.extend([*a, *b, *c]),
            Shape::Trapezoid { a, b, c, d } => out.extend([*a, *b, *c, *d]),
            Shape::Rectangle { start, end } | Shape::Ramp { start, end } => {
                out.extend([*start, *end])
            }
            Shape::Discrete { xy } => out.extend(xy.iter().map(|p| p.0)),
            _ => {}
        }
    }

    /// Number of parameters of the shape (for error messages of parsers).
    pub fn type_name(&self) -> &'static str {
        self.shape.type_name()
    }
}

fn sig(x: f64, inflection: f64, slope: f64) -> f64 {
    1.0 / (1.0 + (-slope * (x - inflection)).exp())
}

fn sshape(x: f64, start: f64, end: f64) -> f64 {
    if x <= start {
        0.0
    } else if x <= 0.5 * (start + end) {
        2.0 * ((x - start) / (end - start)).powi(2)
    } else if x < end {
        1.0 - 2.0 * ((x - end) / (end - start)).powi(2)
    } else {
        1.0
    }
}

fn zshape(x: f64, start: f64, end: f64) -> f64 {
    if x <= start {
        1.0
    } else if x <= 0.5 * (start + end) {
        1.0 - 2.0 * ((x - start) / (end - start)).powi(2)
    } else if x < end {
        2.0 * ((x - end) / (end - start)).powi(2)
    } else {
        0.0
    }
}

impl Shape {
    /// fuzzylite's class name of the shape.
    pub fn type_name(&self) -> &'static str {
        match self {
            Shape::Triangle { .. } => "Triangle",
            Shape::Trapezoid { .. } => "Trapezoid",
            Shape::Rectangle { .. } => "Rectangle",
            Shape::Ramp { .. } => "Ramp",
            Shape::Gaussian { .. } => "Gaussian",
            Shape::GaussianProduct { .. } => "GaussianProduct",
            Shape::Bell { .. } => "Bell",
            Shape::Sigmoid { .. } => "Sigmoid",
            Shape::SigmoidDifference { .. } => "SigmoidDifference",
            Shape::SigmoidProduct { .. } => "SigmoidProduct",
            Shape::SShape { .. } => "SShape",
            Shape::ZShape { .. } => "ZShape",
            Shape::PiShape { .. } => "PiShape",
            Shape::Cosine { .. } => "Cosine",
            Shape::Spike { .. } => "Spike",
            Shape::Concave { .. } => "Concave",
            Shape::Discrete { .. } => "Discrete",
            Shape::Constant { .. } => "Constant",
            Shape::Linear { .. } => "Linear",
            Shape::Function { .. } => "Function",
        }
    }

    /// The parameters in fuzzylite's order (Discrete: x1 y1 x2 y2 ...).
    pub fn params(&self) -> Vec<f64> {
        match self {
            Shape::Triangle { a, b, c } => vec![*a, *b, *c],
            Shape::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
            Shape::Rectangle { start, end }
            | Shape::Ramp { start, end }
            | Shape::SShape { start, end }
            | Shape::ZShape { start, end } => vec![*start, *end],
            Shape::Gaussian { mean, sd } => vec![*mean, *sd],
            Shape::GaussianProduct {
                mean_a,
                sd_a,
                mean_b,
                sd_b,
            } => {
                vec![*mean_a, *sd_a, *mean_b, *sd_b]
            }
            Shape::Bell {
                center,
                width,
                slope,
            } => vec![*center, *width, *slope],
            Shape::Sigmoid { inflection, slope } => vec![*inflection, *slope],
            Shape::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            }
            | Shape::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => {
                vec![*left, *rising, *falling, *right]
            }
            Shape::PiShape {
                bottom_left,
                top_left,
                top_right,
                bottom_right,
            } => {
                vec![*bottom_left, *top_left, *top_right, *bottom_right]
            }
            Shape::Cosine { center, width } | Shape::Spike { center, width } => {
                vec![*center, *width]
            }
            Shape::Concave { inflection, end } => vec![*inflection, *end],
            Shape::Discrete { xy } => xy.iter().flat_map(|p| [p.0, p.1]).collect(),
            Shape::Constant { value } => vec![*value],
            Shape::Linear { coefficients } => coefficients.clone(),
            Shape::Function { .. } => vec![],
        }
    }

    /// Builds a shape from fuzzylite's class name and parameter list. Returns the expected
    /// parameter count as the error when `p` has the wrong length, `None` for an unknown type.
    pub fn from_params(type_name: &str, p: &[f64]) -> Result<Shape, ShapeError> {
        let arity = |expected: String| ShapeError::Arity {
            expected,
            got: p.len(),
        };
        match type_name {
            "Discrete" => {
                if p.len() < 2 || !p.len().is_multiple_of(2) {
                    return Err(arity("an even number (x y pairs), at least 2".into()));
                }
                let xy: Vec<(f64, f64)> = p.chunks(2).map(|c| (c[0], c[1])).collect();
                if xy.windows(2).any(|w| w[1].0 < w[0].0) {
                    return Err(ShapeError::Invalid(
                        "Discrete x values must be sorted".into(),
                    ));
                }
                Ok(Shape::Discrete { xy })
            }
            "Linear" => Ok(Shape::Linear {
                coefficients: p.to_vec(),
            }),
            _ => {
                let spec = ShapeSpec::named(type_name)
                    .ok_or_else(|| ShapeError::UnknownType(type_name.to_string()))?;
                if p.len() != spec.arity() {
                    return Err(arity(spec.arity().to_string()));
                }
                Ok((spec.build)(p))
            }
        }
    }

    /// Number of parameters the shape takes (None when variable).
    pub fn arity(type_name: &str) -> Option<usize> {
        ShapeSpec::named(type_name).map(ShapeSpec::arity)
    }

    fn eval(&self, x: f64, inputs: &[f64]) -> f64 {
        match *self {
            // A triangle is the trapezoid with a double middle vertex, bit for bit (tested).
            Shape::Triangle { a, b, c } => trapezoid(x, a, b, b, c),
            Shape::Trapezoid { a, b, c, d } => trapezoid(x, a, b, c, d),
            Shape::Rectangle { start, end } => {
                if start <= x && x <= end {
                    1.0
                } else {
                    0.0
                }
            }
            Shape::Ramp { start, end } => {
                if start == end {
                    0.0
                } else if start < end {
                    if x <= start {
                        0.0
                    } else if x >= end {
                        1.0
                    } else {
                        (x - start) / (end - start)
                    }
                } else if x >= start {
                    0.0
                } else if x <= end {
                    1.0
                } else {
                    (start - x) / (start - end)
                }
            }
            Shape::Gaussian { mean, sd } => (-(x - mean).powi(2) / (2.0 * sd * sd)).exp(),
            Shape::GaussianProduct {
                mean_a,
                sd_a,
                mean_b,
                sd_b,
            } => {
                let a = if x < mean_a {
                    (-(x - mean_a).powi(2) / (2.0 * sd_a * sd_a)).exp()
                } else {
                    1.0
                };
                let b = if x > mean_b {
                    (-(x - mean_b).powi(2) / (2.0 * sd_b * sd_b)).exp()
                } else {
                    1.0
                };
                a * b
            }
            Shape::Bell {
                center,
                width,
                slope,
            } => 1.0 / (1.0 + ((x - center) / width).abs().powf(2.0 * slope)),
            Shape::Sigmoid { inflection, slope } => sig(x, inflection, slope),
            Shape::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            } => (sig(x, left, rising) - sig(x, right, falling)).abs(),
            Shape::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => sig(x, left, rising) * sig(x, right, falling),
            Shape::SShape { start, end } => sshape(x, start, end),
            Shape::ZShape { start, end } => zshape(x, start, end),
            Shape::PiShape {
                bottom_left,
                top_left,
                top_right,
                bottom_right,
            } => sshape(x, bottom_left, top_left) * zshape(x, top_right, bottom_right),
            Shape::Cosine { center, width } => {
                if x < center - 0.5 * width || x > center + 0.5 * width {
                    0.0
                } else {
                    0.5 * (1.0 + (2.0 / width * std::f64::consts::PI * (x - center)).cos())
                }
            }
            Shape::Spike { center, width } => (-(10.0 / width * (x - center)).abs()).exp(),
            Shape::Concave { inflection, end } => {
                if inflection <= end {
                    if x < end {
                        (end - inflection) / (2.0 * end - inflection - x)
                    } else {
                        1.0
                    }
                } else if x > end {
                    (inflection - end) / (inflection - 2.0 * end + x)
                } else {
                    1.0
                }
            }
            Shape::Discrete { ref xy } => {
                let n = xy.len();
                if x <= xy[0].0 {
                    return xy[0].1;
                }
                if x >= xy[n - 1].0 {
                    return xy[n - 1].1;
                }
                let i = xy.partition_point(|p| p.0 <= x);
                let (x0, y0) = xy[i - 1];
                let (x1, y1) = xy[i];
                if x1 == x0 {
                    y1
                } else {
                    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
                }
            }
            Shape::Constant { value } => value,
            Shape::Linear { ref coefficients } => {
                let n = coefficients.len();
                let mut s = if n > inputs.len() {
                    coefficients[n - 1]
                } else {
                    0.0
                };
                for (c, v) in coefficients.iter().zip(inputs) {
                    s += c * v;
                }
                s
            }
            // Bound by the engine to [x, inputs..., outputs...]; alone, only `x` and the
            // inputs have values (outputs read NaN).
            Shape::Function { ref formula } => {
                let mut v = Vec::with_capacity(1 + inputs.len());
                v.push(x);
                v.extend_from_slice(inputs);
                formula.eval(&v)
            }
        }
    }
}

/// Why a term's parameters were refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// The type name is not one of the supported terms.
    #[error("unknown term type `{0}`")]
    UnknownType(String),
    /// Wrong number of parameters.
    #[error("expected {expected} parameters, got {got}")]
    Arity {
        /// What was expected.
        expected: String,
        /// How many were given.
        got: usize,
    },
    /// Parameters of the right count but an impossible value.
    #[error("{0}")]
    Invalid(String),
}

/// Trapezoid membership (fuzzylite's formula), unscaled; `x` is not NaN.
#[inline(always)]
pub(crate) fn trapezoid(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    if x < a || x > d {
        0.0
    } else if x < b {
        if a == f64::NEG_INFINITY {
            1.0
        } else {
            (x - a) / (b - a)
        }
    } else if x <= c {
        1.0
    } else if x < d {
        if d == f64::INFINITY {
            1.0
        } else {
            (d - x) / (d - c)
        }
    } else if d == f64::INFINITY {
        1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(shape: Shape, x: f64) -> f64 {
        Term::new("t", shape).membership(x, &[])
    }

    /// fuzzylite's triangle formula, the reference for `Shape::Triangle`.
    fn triangle(x: f64, a: f64, b: f64, c: f64) -> f64 {
        if x < a || x > c {
            0.0
        } else if x == b {
            1.0
        } else if x < b {
            if a == f64::NEG_INFINITY {
                1.0
            } else {
                (x - a) / (b - a)
            }
        } else if c == f64::INFINITY {
            1.0
        } else {
            (c - x) / (c - b)
        }
    }

    #[test]
    fn a_triangle_is_bitwise_the_trapezoid_with_a_double_middle_vertex() {
        let inf = f64::INFINITY;
        let shapes = [
            (0.0, 1.0, 3.0),
            (0.0, 0.0, 3.0),
            (0.0, 3.0, 3.0),
            (2.0, 2.0, 2.0),
            (-inf, 1.0, 3.0),
            (0.0, 1.0, inf),
            (-0.3, 0.7, 0.71),
        ];
        for (a, b, c) in shapes {
            let mut xs = vec![a, b, c, -5.0, 5.0, -inf, inf];
            xs.extend((0..200).map(|k| -1.0 + k as f64 * 0.0237));
            for x in xs {
                let (t, z) = (triangle(x, a, b, c), trapezoid(x, a, b, b, c));
                assert_eq!(
                    t.to_bits(),
                    z.to_bits(),
                    "({a}, {b}, {c}) at {x}: {t} vs {z}"
                );
            }
        }
    }

    #[test]
    fn hand_computed_memberships() {
        let tri = Shape::Triangle {
            a: 0.0,
            b: 2.0,
            c: 6.0,
        };
        assert_eq!(m(tri.clone(), 1.0), 0.5);
        assert_eq!(m(tri.clone(), 5.0), 0.25);
        assert_eq!(m(tri, 7.0), 0.0);
        let trap = Shape::Trapezoid {
            a: 0.0,
            b: 1.0,
            c: 2.0,
            d: 4.0,
        };
        assert_eq!(m(trap.clone(), 0.25), 0.25);
        assert_eq!(m(trap.clone(), 1.5), 1.0);
        assert_eq!(m(trap, 3.0), 0.5);
        assert_eq!(
            m(
                Shape::Rectangle {
                    start: 1.0,
                    end: 2.0
                },
                1.0
            ),
            1.0
        );
        assert_eq!(
            m(
                Shape::Ramp {
                    start: 0.0,
                    end: 4.0
                },
                1.0
            ),
            0.25
        );
        assert_eq!(
            m(
                Shape::Ramp {
                    start: 4.0,
                    end: 0.0
                },
                1.0
            ),
            0.75
        );
        let g = m(Shape::Gaussian { mean: 1.0, sd: 2.0 }, 3.0);
        assert!((g - (-0.5f64).exp()).abs() < 1e-15);
        let gp = Shape::GaussianProduct {
            mean_a: 0.0,
            sd_a: 1.0,
            mean_b: 2.0,
            sd_b: 1.0,
        };
        assert_eq!(m(gp.clone(), 1.0), 1.0);
        assert!((m(gp, 3.0) - (-0.5f64).exp()).abs() < 1e-15);
        assert_eq!(
            m(
                Shape::Bell {
                    center: 0.0,
                    width: 2.0,
                    slope: 1.0
                },
                2.0
            ),
            0.5
        );
        assert_eq!(
            m(
                Shape::Sigmoid {
                    inflection: 1.0,
                    slope: 3.0
                },
                1.0
            ),
            0.5
        );
        let sd = Shape::SigmoidDifference {
            left: -1.0,
            rising: 5.0,
            falling: 5.0,
            right: 1.0,
        };
        assert!((m(sd, 0.0) - (sig(0.0, -1.0, 5.0) - sig(0.0, 1.0, 5.0))).abs() < 1e-15);
        let sp = Shape::SigmoidProduct {
            left: -1.0,
            rising: 5.0,
            falling: -5.0,
            right: 1.0,
        };
        assert!((m(sp, 0.0) - sig(0.0, -1.0, 5.0) * sig(0.0, 1.0, -5.0)).abs() < 1e-15);
        assert_eq!(
            m(
                Shape::SShape {
                    start: 0.0,
                    end: 2.0
                },
                0.5
            ),
            0.125
        );
        assert_eq!(
            m(
                Shape::SShape {
                    start: 0.0,
                    end: 2.0
                },
                1.5
            ),
            0.875
        );
        assert_eq!(
            m(
                Shape::ZShape {
                    start: 0.0,
                    end: 2.0
                },
                0.5
            ),
            0.875
        );
        let pi = Shape::PiShape {
            bottom_left: 0.0,
            top_left: 2.0,
            top_right: 3.0,
            bottom_right: 5.0,
        };
        assert_eq!(m(pi.clone(), 2.5), 1.0);
        assert_eq!(m(pi, 0.5), 0.125);
        let cos = m(
            Shape::Cosine {
                center: 0.0,
                width: 4.0,
            },
            1.0,
        );
        assert!((cos - 0.5).abs() < 1e-15);
        assert!(
            (m(
                Shape::Spike {
                    center: 0.0,
                    width: 10.0
                },
                1.0
            ) - (-1.0f64).exp())
            .abs()
                < 1e-15
        );
        assert_eq!(
            m(
                Shape::Concave {
                    inflection: 0.5,
                    end: 1.0
                },
                0.5
            ),
            0.5
        );
        assert_eq!(
            m(
                Shape::Concave {
                    inflection: 0.5,
                    end: 1.0
                },
                2.0
            ),
            1.0
        );
        assert_eq!(
            m(
                Shape::Concave {
                    inflection: 1.5,
                    end: 1.0
                },
                1.5
            ),
            0.5
        );
        let d = Shape::Discrete {
            xy: vec![(0.0, 0.0), (1.0, 1.0), (3.0, 0.0)],
        };
        assert_eq!(m(d.clone(), 2.0), 0.5);
        assert_eq!(m(d, -1.0), 0.0);
        let lin = Term::new(
            "l",
            Shape::Linear {
                coefficients: vec![2.0, 3.0, 1.0],
            },
        );
        assert_eq!(lin.membership(0.0, &[1.0, 2.0]), 9.0);
        let h = Term {
            name: "h".into(),
            shape: Shape::Triangle {
                a: 0.0,
                b: 1.0,
                c: 2.0,
            },
            height: 0.5,
        };
        assert_eq!(h.membership(1.0, &[]), 0.5);
    }

    #[test]
    fn params_round_trip_and_arity_errors() {
        let shapes = [
            Shape::Triangle {
                a: 0.0,
                b: 1.0,
                c: 2.0,
            },
            Shape::PiShape {
                bottom_left: 0.0,
                top_left: 1.0,
                top_right: 2.0,
                bottom_right: 3.0,
            },
            Shape::Discrete {
                xy: vec![(0.0, 0.0), (1.0, 1.0)],
            },
            Shape::Linear {
                coefficients: vec![1.0, 2.0],
            },
        ];
        for s in shapes {
            assert_eq!(Shape::from_params(s.type_name(), &s.params()).unwrap(), s);
        }
        assert_eq!(
            Shape::from_params("Triangle", &[1.0])
                .unwrap_err()
                .to_string(),
            "expected 3 parameters, got 1"
        );
        assert_eq!(
            Shape::from_params("Blob", &[]).unwrap_err().to_string(),
            "unknown term type `Blob`"
        );
    }
}

//! fuzzylite's conventions, for `Mode::Fuzzylite`: defuzzification by sampling the aggregate at
//! the midpoints of `resolution` equal cells of the output range, comparisons with fuzzylite's
//! tolerance, and rules below that tolerance left unfired. Written from fuzzylite's documented
//! behaviour and checked against the datasets it computed (tests/fuzzylite_examples.rs); no code
//! of fuzzylite's is used.

use crate::term::Shape;

/// fuzzylite's tolerance (`macheps`): values closer than this compare equal, and a rule whose
/// activation degree is not greater than 0 by this much does not fire.
pub const TOLERANCE: f64 = 1e-6;

/// fuzzylite's resolution when a file gives none (a `.fis` file, say).
pub const DEFAULT_RESOLUTION: u32 = 100;

fn eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < TOLERANCE
}

fn gt(a: f64, b: f64) -> bool {
    a > b && !eq(a, b)
}

fn midpoints(min: f64, max: f64, n: u32) -> impl Iterator<Item = f64> {
    let dx = (max - min) / f64::from(n);
    (0..n).map(move |i| min + (f64::from(i) + 0.5) * dx)
}

/// Centre of area of the samples (NaN when they have no area).
pub fn centroid(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let (mut area, mut moment) = (0.0, 0.0);
    for x in midpoints(min, max, n) {
        let y = f(x);
        area += y;
        moment += y * x;
    }
    moment / area
}

/// Bisector: samples taken alternately from the left and the right end, always on the side
/// with less area so far, until they meet; the last two sample points weighted inversely by
/// their sides' areas.
pub fn bisector(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let dx = (max - min) / f64::from(n);
    let (mut left, mut right) = (0u32, 0u32);
    let (mut left_area, mut right_area) = (0.0, 0.0);
    let (mut x_left, mut x_right) = (min, max);
    for _ in 0..n {
        if left_area < right_area || eq(left_area, right_area) {
            x_left = min + (f64::from(left) + 0.5) * dx;
            left_area += f(x_left);
            left += 1;
        } else {
            x_right = max - (f64::from(right) + 0.5) * dx;
            right_area += f(x_right);
            right += 1;
        }
    }
    (left_area * x_right + right_area * x_left) / (left_area + right_area)
}

/// Mean of the first and last sample of the first plateau of maximum membership.
pub fn mean_of_maximum(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let (mut ymax, mut lo, mut hi) = (-1.0, min, max);
    let mut same_plateau = false;
    for x in midpoints(min, max, n) {
        let y = f(x);
        if gt(y, ymax) {
            (ymax, lo, hi) = (y, x, x);
            same_plateau = true;
        } else if eq(y, ymax) && same_plateau {
            hi = x;
        } else if y < ymax {
            same_plateau = false;
        }
    }
    if ymax <= 0.0 {
        f64::NAN
    } else {
        0.5 * (lo + hi)
    }
}

/// The first sample of maximum membership.
pub fn smallest_of_maximum(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let (mut ymax, mut at) = (-1.0, min);
    for x in midpoints(min, max, n) {
        let y = f(x);
        if gt(y, ymax) {
            (ymax, at) = (y, x);
        }
    }
    if ymax <= 0.0 { f64::NAN } else { at }
}

/// The last sample of maximum membership.
pub fn largest_of_maximum(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let (mut ymax, mut at) = (-1.0, max);
    for x in midpoints(min, max, n) {
        let y = f(x);
        if gt(y, ymax) || eq(y, ymax) {
            (ymax, at) = (y, x);
        }
    }
    if ymax <= 0.0 { f64::NAN } else { at }
}

/// Is the shape monotonic, so that a Tsukamoto defuzzifier can invert it?
pub fn is_monotonic(s: &Shape) -> bool {
    matches!(
        s,
        Shape::Ramp { .. }
            | Shape::Sigmoid { .. }
            | Shape::SShape { .. }
            | Shape::ZShape { .. }
            | Shape::Concave { .. }
    )
}

/// Tsukamoto: the x where the monotonic shape's membership equals `w` (in [0, 1]); `None` for
/// a shape that is not monotonic.
pub fn tsukamoto(s: &Shape, w: f64) -> Option<f64> {
    Some(match *s {
        Shape::Ramp { start, end } => start + w * (end - start),
        Shape::Sigmoid { inflection, slope } => inflection + (w / (1.0 - w)).ln() / slope,
        Shape::SShape { start, end } => {
            if w <= 0.5 {
                start + (end - start) * (0.5 * w).sqrt()
            } else {
                end - (end - start) * (0.5 * (1.0 - w)).sqrt()
            }
        }
        Shape::ZShape { start, end } => {
            if w >= 0.5 {
                start + (end - start) * (0.5 * (1.0 - w)).sqrt()
            } else {
                end - (end - start) * (0.5 * w).sqrt()
            }
        }
        Shape::Concave { inflection, end } => 2.0 * end - inflection + (inflection - end) / w,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::term::Term;

    #[test]
    fn tsukamoto_inverts_each_monotonic_shape() {
        let shapes = [
            Shape::Ramp {
                start: 0.2,
                end: 0.7,
            },
            Shape::Ramp {
                start: 0.9,
                end: 0.1,
            },
            Shape::Sigmoid {
                inflection: 0.5,
                slope: 12.0,
            },
            Shape::Sigmoid {
                inflection: 0.5,
                slope: -7.0,
            },
            Shape::SShape {
                start: 0.1,
                end: 0.8,
            },
            Shape::ZShape {
                start: 0.1,
                end: 0.8,
            },
            Shape::Concave {
                inflection: 0.3,
                end: 0.6,
            },
            Shape::Concave {
                inflection: 0.8,
                end: 0.5,
            },
        ];
        for s in shapes {
            let t = Term::new("t", s.clone());
            for w in [0.05, 0.3, 0.5, 0.62, 0.97] {
                let x = tsukamoto(&s, w).unwrap();
                assert!(
                    (t.membership(x, &[]) - w).abs() < 1e-12,
                    "{s:?} at {w}: x {x}"
                );
            }
        }
        assert_eq!(
            tsukamoto(&Shape::Gaussian { mean: 0.0, sd: 1.0 }, 0.5),
            None
        );
    }

    #[test]
    fn sampled_defuzzifiers_by_hand() {
        // A box on [2, 4] of a [0, 10] range at resolution 10: samples 0.5, 1.5, ... 9.5.
        let f = |x: f64| if (2.0..=4.0).contains(&x) { 1.0 } else { 0.0 };
        assert_eq!(centroid(f, 0.0, 10.0, 10), 3.0);
        assert_eq!(smallest_of_maximum(f, 0.0, 10.0, 10), 2.5);
        assert_eq!(largest_of_maximum(f, 0.0, 10.0, 10), 3.5);
        assert_eq!(mean_of_maximum(f, 0.0, 10.0, 10), 3.0);
        // Two plateaus of equal height: the mean of maximum takes the first only.
        let g = |x: f64| if (2.0..=8.0).contains(&x) { 0.2 } else { 1.0 };
        assert_eq!(mean_of_maximum(g, 0.0, 10.0, 10), 1.0);
        // The bisector of a symmetric set is its centre.
        let tri = |x: f64| (1.0 - (x - 5.0).abs() / 5.0).max(0.0);
        assert!((bisector(tri, 0.0, 10.0, 100) - 5.0).abs() < 1e-12);
        assert!(centroid(|_| 0.0, 0.0, 1.0, 10).is_nan());
    }
}

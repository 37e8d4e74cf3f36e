//! The one math vocabulary of the workspace: nalgebra's f64 2-D types (see ARCHITECTURE.md).

pub use nalgebra as na;

/// A point in world coordinates (metres).
pub type Point = na::Point2<f64>;
/// A displacement or direction (metres).
pub type Vec2 = na::Vector2<f64>;

/// Wraps an angle in radians into `(-pi, pi]`.
///
/// ```
/// use fuzzypilot_sim::math::wrap_angle;
/// use std::f64::consts::PI;
/// assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
/// assert_eq!(wrap_angle(PI), PI);
/// ```
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // `a % TAU` is `a` itself when |a| < TAU (the remainder is exact); skipping the call for
    // the common case gives the same bits.
    let mut r = if a.abs() < TAU { a } else { a % TAU };
    if r > PI {
        r -= TAU;
    } else if r <= -PI {
        r += TAU;
    }
    r
}

/// The lesser of two numbers that are never NaN: `a.min(b)` with one comparison. `f64::min`
/// blends in its NaN case with three more instructions, and a running minimum through
/// every cell of a scan carries them on its dependency chain.
///
/// ```
/// use fuzzypilot_sim::math::least;
/// assert_eq!(least(2.0, 1.0), 1.0);
/// assert_eq!(least(f64::INFINITY, 0.0), 0.0);
/// ```
#[inline]
pub fn least(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// `x.floor()`, bit for bit (signed zeros, infinities and NaN included), without the library
/// call that x86-64's baseline instruction set needs for it (no SSE4.1 rounding instruction):
/// the sensor and the grid take several floors a step.
///
/// ```
/// use fuzzypilot_sim::math::floor;
/// for x in [-2.5, -1.0, -0.5, -0.0, 0.0, 0.3, 1.0, 7.9, 1e300, f64::NEG_INFINITY] {
///     assert_eq!(floor(x).to_bits(), x.floor().to_bits());
/// }
/// assert!(floor(f64::NAN).is_nan());
/// ```
#[inline]
pub fn floor(x: f64) -> f64 {
    // From 2^52 on every f64 is an integer (and infinities and NaN are their own floor).
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = (x as i64) as f64;
    if t == x {
        x
    } else if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `x.ceil()`, bit for bit, without the library call (see [`floor`]).
///
/// ```
/// use fuzzypilot_sim::math::ceil;
/// for x in [-2.5, -1.0, -0.5, -0.0, 0.0, 0.3, 1.0, 7.9, 1e300, f64::INFINITY] {
///     assert_eq!(ceil(x).to_bits(), x.ceil().to_bits());
/// }
/// ```
#[inline]
pub fn ceil(x: f64) -> f64 {
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = (x as i64) as f64;
    if t == x {
        x
    } else if t < x {
        t + 1.0
    } else if t == 0.0 {
        // Truncation gave +0 for x in (-1, 0), whose ceiling is -0.
        -0.0
    } else {
        t
    }
}

/// `x2.sqrt() < r`, decided without the root unless `x2` is within rounding of `r * r`
/// (`x2 >= 0`): the same answer, bit for bit, for a test that runs for every block in view.
///
/// ```
/// use fuzzypilot_sim::math::sqrt_lt;
/// for (x2, r) in [(24.0, 5.0), (25.0, 5.0), (26.0, 5.0), (0.0, 0.0), (1e300, f64::INFINITY)] {
///     assert_eq!(sqrt_lt(x2, r), x2.sqrt() < r);
/// }
/// ```
#[inline]
pub fn sqrt_lt(x2: f64, r: f64) -> bool {
    let r2 = r * r;
    if x2 < r2 * (1.0 - 1e-9) {
        true
    } else if x2 > r2 * (1.0 + 1e-9) {
        false
    } else {
        x2.sqrt() < r
    }
}

/// `x2.sqrt() > r`, decided as [`sqrt_lt`] is.
///
/// ```
/// use fuzzypilot_sim::math::sqrt_gt;
/// for (x2, r) in [(24.0, 5.0), (25.0, 5.0), (26.0, 5.0), (0.0, 0.0), (1.0, f64::INFINITY)] {
///     assert_eq!(sqrt_gt(x2, r), x2.sqrt() > r);
/// }
/// ```
#[inline]
pub fn sqrt_gt(x2: f64, r: f64) -> bool {
    let r2 = r * r;
    if x2 > r2 * (1.0 + 1e-9) {
        true
    } else if x2 < r2 * (1.0 - 1e-9) {
        false
    } else {
        x2.sqrt() > r
    }
}

/// The unit vector of a heading in radians.
#[inline]
pub fn heading_vec(theta: f64) -> Vec2 {
    Vec2::new(theta.cos(), theta.sin())
}

#[cfg(test)]
mod tests {
    use super::{ceil, floor, least, sqrt_gt, sqrt_lt, wrap_angle};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 4096,
            rng_seed: proptest::test_runner::RngSeed::Fixed(7),
            ..ProptestConfig::default()
        })]

        /// Every bit pattern: the inlined floor, ceil and wrap give std's bits.
        #[test]
        fn floor_ceil_and_wrap_equal_std_bit_for_bit(bits in any::<u64>(), small in -1e4f64..1e4) {
            for x in [f64::from_bits(bits), small, small / 1e3] {
                prop_assert!(floor(x).to_bits() == x.floor().to_bits() || x.is_nan() && floor(x).is_nan());
                prop_assert!(ceil(x).to_bits() == x.ceil().to_bits() || x.is_nan() && ceil(x).is_nan());
                let mut r = x % std::f64::consts::TAU;
                if r > std::f64::consts::PI {
                    r -= std::f64::consts::TAU;
                } else if r <= -std::f64::consts::PI {
                    r += std::f64::consts::TAU;
                }
                prop_assert!(wrap_angle(x).to_bits() == r.to_bits() || x.is_nan() || x.is_infinite());
                // VFH+ relies on the range for finite angles (its unlimited sectors).
                if x.is_finite() {
                    let w = wrap_angle(x);
                    prop_assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI, "{x} -> {w}");
                    // Near the ends, where the range is decided by the rounding.
                    for y in [std::f64::consts::PI.next_up(), -std::f64::consts::PI, 3.0 * std::f64::consts::PI, x + std::f64::consts::PI] {
                        let w = wrap_angle(y);
                        prop_assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI, "{y} -> {w}");
                    }
                }
                // `least` is `min` for numbers that are not NaN (equal, where zeros differ in sign).
                prop_assert!(x.is_nan() || least(x, small) == x.min(small));
                // The root comparisons near and far from the square.
                let (x2, rr) = (small.abs(), (small.abs() * (1.0 + x.fract() * 1e-12)).sqrt());
                for r in [rr, rr.next_up(), rr.next_down(), small.abs(), 0.0] {
                    prop_assert_eq!(sqrt_lt(x2, r), x2.sqrt() < r);
                    prop_assert_eq!(sqrt_gt(x2, r), x2.sqrt() > r);
                }
            }
        }
    }
}

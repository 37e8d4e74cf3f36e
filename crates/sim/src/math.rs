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
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut r = a % TAU;
    if r > PI {
        r -= TAU;
    } else if r <= -PI {
        r += TAU;
    }
    r
}

/// The unit vector of a heading in radians.
#[inline]
pub fn heading_vec(theta: f64) -> Vec2 {
    Vec2::new(theta.cos(), theta.sin())
}

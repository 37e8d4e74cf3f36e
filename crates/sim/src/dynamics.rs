//! The discretized vehicle (SPEC section 2: paper eq. 1 with the limits of eq. 6-9, 14).

use serde::{Deserialize, Serialize};

use crate::math::{Point, Vec2, wrap_angle};
use crate::params::UavParams;

/// The vehicle state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Position (m).
    pub pos: Point,
    /// Heading θ (rad).
    pub heading: f64,
    /// Speed v (m/s).
    pub speed: f64,
    /// Turn rate ω applied in the last step (rad/s).
    pub turn_rate: f64,
    /// Acceleration v̇ applied in the last step (m/s²).
    pub accel: f64,
}

/// A planner's command for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Speed command v_c (m/s).
    pub speed: f64,
    /// Heading command θ_c (rad, absolute).
    pub heading: f64,
}

/// The command after the vehicle's limits: `|wrap(θ_c - θ)| <= θ_max`, `v_c` in
/// `[v_min, v_max]`. Non-finite commands hold the current heading and speed.
pub fn limit_command(p: &UavParams, s: &State, c: Command) -> Command {
    let tmax = p.theta_max_deg.to_radians();
    let dh = if c.heading.is_finite() {
        wrap_angle(c.heading - s.heading)
    } else {
        0.0
    };
    let speed = if c.speed.is_finite() {
        c.speed
    } else {
        s.speed
    };
    Command {
        speed: speed.clamp(p.v_min, p.v_max),
        heading: s.heading + dh.clamp(-tmax, tmax),
    }
}

/// Advances the state by one step `T` under a (limited) command:
/// `ω = clamp(wrap(θ_c − θ)/τ_θ, ±ω_max)`, `v̇ = clamp((v_c − v)/τ_v, ±a_max)`, then
/// `x += T v cos θ`, `y += T v sin θ`, `θ += T ω`, `v += T v̇` kept in `[v_min, v_max]`.
///
/// ```
/// use fuzzypilot_sim::{UavParams, State, Command, step};
/// use fuzzypilot_sim::math::Point;
/// let p = UavParams::default();
/// let s = State { pos: Point::new(0.0, 0.0), heading: 0.0, speed: 10.0, turn_rate: 0.0, accel: 0.0 };
/// let n = step(&p, &s, Command { speed: 10.0, heading: 0.0 });
/// assert!((n.pos.x - 0.5).abs() < 1e-12);
/// ```
pub fn step(p: &UavParams, s: &State, c: Command) -> State {
    let (sin, cos) = s.heading.sin_cos();
    step_along(p, s, c, Vec2::new(cos, sin))
}

/// [`step`], given `dir = (cos θ, sin θ)` of the state's heading (a flight has it from the
/// step's sensing).
pub(crate) fn step_along(p: &UavParams, s: &State, c: Command, dir: Vec2) -> State {
    let c = limit_command(p, s, c);
    let omega = (wrap_angle(c.heading - s.heading) / p.tau_theta).clamp(-p.omega_max, p.omega_max);
    let accel = ((c.speed - s.speed) / p.tau_v).clamp(-p.a_max, p.a_max);
    let (sin, cos) = (dir.y, dir.x);
    State {
        pos: Point::new(
            s.pos.x + p.dt * s.speed * cos,
            s.pos.y + p.dt * s.speed * sin,
        ),
        heading: wrap_angle(s.heading + p.dt * omega),
        speed: (s.speed + p.dt * accel).clamp(p.v_min, p.v_max),
        turn_rate: omega,
        accel,
    }
}

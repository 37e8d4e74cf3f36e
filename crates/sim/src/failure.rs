//! Why a flight failed: one documented rule per failure mode (docs/reproduction.md).
//!
//! The rules read only the recorded trajectory and the true grid, so every planner's failures
//! are classified alike. Collisions, judged on the pose [`LOOK_BACK_S`] before the impact (where
//! the planner still had a choice):
//! - `border`: the vehicle hit the map's border wall (it ends within two cells of the edge);
//! - `head_on`: the nearest obstacle was within ±10° of the heading, the tie in which a
//!   controller reading one nearest point has no side to turn to;
//! - `wedge`: obstacles within r_f on both sides (left 20-90° and right 20-90°): flown into
//!   the apex of a corner between two walls;
//! - `side`: otherwise, an obstacle beside the vehicle that it turned into or cut.
//!
//! Flights that ran out of time or progress, judged on the last stuck window:
//! - `timeout`: the time limit passed;
//! - `pocket`: three quarters or more of 72 rays from the final position hit an obstacle (or
//!   the border) within 10 r_s: the vehicle is inside a concave region;
//! - `patrol`: half or more of the window's positions (one a second) lie within r_f of a
//!   position at least 30 s older: it loops or runs back and forth;
//! - `detour`: otherwise: still travelling (a long way round) when the window closed.

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::flight::{FlightConfig, FlightResult, Outcome, Trajectory};
use crate::grid::World;
use crate::math::Point;
use crate::scenario::Scenario;

/// How long before a collision the pose is judged (s).
pub const LOOK_BACK_S: f64 = 2.0;

/// The mode of a failed flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureMode {
    /// Collision with the map's border wall.
    Border,
    /// Collision with the nearest obstacle dead ahead.
    HeadOn,
    /// Collision in the apex between two walls.
    Wedge,
    /// Collision with an obstacle beside the vehicle.
    Side,
    /// The time limit passed.
    Timeout,
    /// Stuck inside a concave region.
    Pocket,
    /// Stuck looping or running back and forth.
    Patrol,
    /// Stuck while still travelling away from the target.
    Detour,
    /// The optimal planner's believed map (`[map_error]`) had no route.
    NoRoute,
    /// Collision with a moving obstacle.
    Moving,
}

impl FailureMode {
    /// Every mode, in table order.
    pub const ALL: [FailureMode; 10] = [
        FailureMode::Border,
        FailureMode::HeadOn,
        FailureMode::Wedge,
        FailureMode::Side,
        FailureMode::Timeout,
        FailureMode::Pocket,
        FailureMode::Patrol,
        FailureMode::Detour,
        FailureMode::NoRoute,
        FailureMode::Moving,
    ];

    /// The CSV / JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            FailureMode::Border => "border",
            FailureMode::HeadOn => "head_on",
            FailureMode::Wedge => "wedge",
            FailureMode::Side => "side",
            FailureMode::Timeout => "timeout",
            FailureMode::Pocket => "pocket",
            FailureMode::Patrol => "patrol",
            FailureMode::Detour => "detour",
            FailureMode::NoRoute => "no_route",
            FailureMode::Moving => "moving",
        }
    }
}

/// Distance along a ray from `p` in direction `angle` to the first blocked cell (or `max`).
fn ray(world: &World, p: Point, angle: f64, max: f64) -> f64 {
    let step = 0.5 * world.spec.cell_m;
    let (c, s) = (angle.cos(), angle.sin());
    let mut d = 0.0;
    while d < max {
        if world.blocked(Point::new(p.x + d * c, p.y + d * s)) {
            return d;
        }
        d += step;
    }
    max
}

/// Poses of a flight by step index, as the failure rules read them: `(x, y, heading_deg)`.
/// A recorded [`Trajectory`] holds them all; a [`PoseTail`] holds the last ones.
pub trait Poses {
    /// Number of poses flown (steps + 1).
    fn len(&self) -> usize;
    /// Pose `k` (only the last [`PoseTail::capacity`] of a tail are held).
    fn pose(&self, k: usize) -> (f64, f64, f64);
    /// True when nothing was recorded.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Poses for Trajectory {
    fn len(&self) -> usize {
        self.t.len()
    }
    fn pose(&self, k: usize) -> (f64, f64, f64) {
        (self.x[k], self.y[k], self.heading_deg[k])
    }
}

/// The last poses of a flight, as many as the failure rules read (the stuck window, or the
/// look-back before an impact, whichever is longer), so that a failure is classified from the
/// flight that failed instead of flying it again recorded.
#[derive(Debug, Clone)]
pub struct PoseTail {
    buf: Vec<(f64, f64, f64)>,
    cap: usize,
    n: usize,
    /// Where the next pose goes once the buffer is full (`n % cap`, kept without a division
    /// per step).
    next: usize,
}

impl PoseTail {
    /// A tail long enough for `cfg`'s stuck window at step `dt`.
    pub fn new(cfg: &FlightConfig, dt: f64) -> PoseTail {
        let cap = stuck_steps(cfg, dt).max(look_back_steps(dt)) + 1;
        PoseTail {
            buf: Vec::new(),
            cap,
            n: 0,
            next: 0,
        }
    }

    /// Poses held at most.
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// Appends the pose of the next step (heading in degrees, as the trajectory stores it).
    #[inline]
    pub fn push(&mut self, x: f64, y: f64, heading_deg: f64) {
        if self.buf.len() < self.cap {
            self.buf.push((x, y, heading_deg));
        } else {
            self.buf[self.next] = (x, y, heading_deg);
        }
        self.n += 1;
        self.next += 1;
        if self.next == self.cap {
            self.next = 0;
        }
    }
}

impl Poses for PoseTail {
    fn len(&self) -> usize {
        self.n
    }
    fn pose(&self, k: usize) -> (f64, f64, f64) {
        assert!(
            k < self.n && k + self.cap >= self.n,
            "pose {k} is not in the tail"
        );
        self.buf[k % self.cap]
    }
}

fn look_back_steps(dt: f64) -> usize {
    (LOOK_BACK_S / dt).round() as usize
}

fn stuck_steps(cfg: &FlightConfig, dt: f64) -> usize {
    (cfg.stuck_window_s / dt).round() as usize
}

/// Classifies a failed flight; `None` for one that reached its targets. The flight must have
/// been recorded (`FlightConfig::record`); every flight also classifies itself into
/// [`FlightResult::failure_mode`] by the same rules.
///
/// ```
/// use fuzzypilot_sim::{c_pocket, classify_failure, fly, FailureMode, FlcPlanner, FlightConfig, World};
/// // The paper's FLC in a C pocket 300 m wide, the target behind its back wall: stuck inside.
/// let s = c_pocket(300.0, 200.0);
/// let (world, cfg) = (World::build(&s), FlightConfig::default());
/// let r = fly(&s, &world, &mut FlcPlanner::paper(), &cfg).unwrap();
/// assert_eq!(classify_failure(&s, &world, &r, &cfg).unwrap(), Some(FailureMode::Pocket));
/// assert_eq!(r.failure_mode, Some(FailureMode::Pocket));
/// ```
pub fn classify_failure(
    s: &Scenario,
    world: &World,
    r: &FlightResult,
    cfg: &FlightConfig,
) -> Result<Option<FailureMode>, SimError> {
    if r.trajectory.is_empty() && matches!(r.outcome, Outcome::Collision | Outcome::Stuck) {
        return Err(SimError::Params(
            "failure classification needs a recorded trajectory".into(),
        ));
    }
    Ok(classify_poses(s, world, r.outcome, &r.trajectory, cfg))
}

/// The failure rules on the poses of a flight that ended with `outcome`.
pub(crate) fn classify_poses(
    s: &Scenario,
    world: &World,
    outcome: Outcome,
    tr: &dyn Poses,
    cfg: &FlightConfig,
) -> Option<FailureMode> {
    match outcome {
        Outcome::Reached => return None,
        Outcome::Timeout => return Some(FailureMode::Timeout),
        _ if tr.is_empty() => return None,
        _ => {}
    }
    let n = tr.len();
    let pos = |k: usize| {
        let (x, y, _) = tr.pose(k);
        Point::new(x, y)
    };
    let dt = s.uav.dt;
    if outcome == Outcome::Collision {
        let end = pos(n - 1);
        let edge = 2.0 * world.spec.cell_m;
        if end.x < edge
            || end.y < edge
            || end.x > world.spec.width_m - edge
            || end.y > world.spec.height_m - edge
        {
            return Some(FailureMode::Border);
        }
        let k = (n - 1).saturating_sub(look_back_steps(dt));
        let (p, heading) = (pos(k), tr.pose(k).2.to_radians());
        return Some(collision_mode(world, p, heading, s.uav.r_s, s.uav.r_f));
    }
    // Stuck: the final position's enclosure, then the window's revisits.
    let end = pos(n - 1);
    let reach = 10.0 * s.uav.r_s;
    let blocked = (0..72)
        .filter(|&i| {
            let a = f64::from(i) * std::f64::consts::TAU / 72.0;
            ray(world, end, a, reach) < reach
        })
        .count();
    if blocked * 4 >= 72 * 3 {
        return Some(FailureMode::Pocket);
    }
    let every = (1.0 / dt).round().max(1.0) as usize;
    let first = (n - 1).saturating_sub(stuck_steps(cfg, dt));
    let samples: Vec<Point> = (first..n).step_by(every).map(pos).collect();
    let gap = 30;
    let r_f2 = s.uav.r_f * s.uav.r_f;
    let revisits = (gap..samples.len())
        .filter(|&i| {
            samples[..i - gap + 1]
                .iter()
                .any(|q| (samples[i] - q).norm_squared() <= r_f2)
        })
        .count();
    Some(if revisits * 2 >= samples.len() {
        FailureMode::Patrol
    } else {
        FailureMode::Detour
    })
}

/// A collision's mode from the pose `p`, `heading` the look-back before it.
fn collision_mode(world: &World, p: Point, heading: f64, r_s: f64, r_f: f64) -> FailureMode {
    let (mut nearest, mut nearest_bearing) = (f64::INFINITY, 0.0f64);
    let (mut left, mut right) = (false, false);
    for b in (-45..=45).map(|i| f64::from(i * 2)) {
        let d = ray(world, p, heading + b.to_radians(), r_s);
        if d < nearest {
            (nearest, nearest_bearing) = (d, b);
        }
        left |= b >= 20.0 && d < r_f;
        right |= b <= -20.0 && d < r_f;
    }
    if nearest_bearing.abs() <= 10.0 {
        FailureMode::HeadOn
    } else if left && right {
        FailureMode::Wedge
    } else {
        FailureMode::Side
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Start, Target, WorldSpec};
    use crate::{FlcPlanner, c_pocket, fly};

    fn open_map() -> Scenario {
        Scenario {
            world: WorldSpec {
                width_m: 1000.0,
                height_m: 1000.0,
                cell_m: 1.0,
            },
            obstacles: vec![],
            moving: vec![],
            start: Start {
                x: 500.0,
                y: 500.0,
                heading_deg: 0.0,
                speed_mps: 5.0,
            },
            targets: vec![Target::at(900.0, 900.0)],
            retask: vec![],
            uav: Default::default(),
        }
    }

    /// A flight result along `points` (one per step), heading along the motion.
    fn result(outcome: Outcome, points: &[(f64, f64)]) -> FlightResult {
        let mut tr = Trajectory::default();
        for (k, &(x, y)) in points.iter().enumerate() {
            let (nx, ny) = points.get(k + 1).copied().unwrap_or((x, y));
            let h = if (nx, ny) == (x, y) && k > 0 {
                let (px, py) = points[k - 1];
                (y - py).atan2(x - px)
            } else {
                (ny - y).atan2(nx - x)
            };
            tr.t.push(k as f64 * 0.05);
            tr.x.push(x);
            tr.y.push(y);
            tr.heading_deg.push(h.to_degrees());
            tr.speed_mps.push(5.0);
            tr.turn_rate_rad_s.push(0.0);
            tr.heading_cmd_deg.push(h.to_degrees());
            tr.speed_cmd_mps.push(5.0);
        }
        FlightResult {
            planner: "test".into(),
            outcome,
            targets_reached: 0,
            steps: points.len() as u64,
            time_s: points.len() as f64 * 0.05,
            distance_m: 0.0,
            control_effort: 0.0,
            optimal_length_m: None,
            optimality: None,
            min_clearance_m: 0.0,
            failure_mode: None,
            trajectory: tr,
            moving: Vec::new(),
            min_moving_clearance_m: None,
        }
    }

    fn classify(s: &Scenario, r: &FlightResult) -> Option<FailureMode> {
        classify_failure(s, &World::build(s), r, &FlightConfig::default()).unwrap()
    }

    #[test]
    fn a_collision_at_the_map_edge_is_border() {
        let s = open_map();
        let pts: Vec<_> = (0..200).map(|k| (500.0, 800.0 + k as f64)).collect();
        assert_eq!(
            classify(&s, &result(Outcome::Collision, &pts)),
            Some(FailureMode::Border)
        );
    }

    #[test]
    fn collisions_are_told_apart_by_where_the_walls_were() {
        // A wall across the path: the nearest point is dead ahead.
        let mut s = open_map();
        s.obstacles = vec![crate::Obstacle {
            vertices: vec![
                [600.0, 300.0],
                [650.0, 300.0],
                [650.0, 700.0],
                [600.0, 700.0],
            ],
        }];
        let pts: Vec<_> = (0..400).map(|k| (400.0 + 0.5 * k as f64, 500.0)).collect();
        assert_eq!(
            classify(&s, &result(Outcome::Collision, &pts)),
            Some(FailureMode::HeadOn)
        );
        // A V-shaped corner flown into along its bisector: walls close on both sides.
        s.obstacles = vec![
            crate::Obstacle {
                vertices: vec![[450.0, 540.0], [620.0, 501.0], [620.0, 560.0]],
            },
            crate::Obstacle {
                vertices: vec![[450.0, 460.0], [620.0, 499.0], [620.0, 440.0]],
            },
        ];
        let pts: Vec<_> = (0..500).map(|k| (350.0 + 0.5 * k as f64, 500.0)).collect();
        assert_eq!(
            classify(&s, &result(Outcome::Collision, &pts)),
            Some(FailureMode::Wedge)
        );
        // A wall beside the path, turned into at the last moment.
        s.obstacles = vec![crate::Obstacle {
            vertices: vec![
                [300.0, 510.0],
                [700.0, 510.0],
                [700.0, 560.0],
                [300.0, 560.0],
            ],
        }];
        let mut pts: Vec<_> = (0..400).map(|k| (400.0 + 0.5 * k as f64, 500.0)).collect();
        pts.extend((1..30).map(|k| (600.0 + 0.3 * k as f64, 500.0 + 0.4 * k as f64)));
        assert_eq!(
            classify(&s, &result(Outcome::Collision, &pts)),
            Some(FailureMode::Side)
        );
    }

    #[test]
    fn stuck_flights_are_patrols_detours_or_pockets() {
        let s = open_map();
        // Back and forth over 100 m for the whole window.
        let pts: Vec<_> = (0..8000)
            .map(|k| {
                let u = (k % 400) as f64 * 0.5;
                (400.0 + if u < 100.0 { u } else { 200.0 - u }, 500.0)
            })
            .collect();
        assert_eq!(
            classify(&s, &result(Outcome::Stuck, &pts)),
            Some(FailureMode::Patrol)
        );
        // A long straight run that never comes back.
        let pts: Vec<_> = (0..6500)
            .map(|k| (100.0 + 0.12 * k as f64, 100.0 + 0.12 * k as f64))
            .collect();
        assert_eq!(
            classify(&s, &result(Outcome::Stuck, &pts)),
            Some(FailureMode::Detour)
        );
        // The paper's FLC in a wide C pocket: stuck inside it.
        let p = c_pocket(300.0, 200.0);
        let cfg = FlightConfig::default();
        let r = fly(&p, &World::build(&p), &mut FlcPlanner::paper(), &cfg).unwrap();
        assert_eq!(r.outcome, Outcome::Stuck);
        assert_eq!(classify(&p, &r), Some(FailureMode::Pocket));
    }

    #[test]
    fn reached_and_timeout_need_no_trajectory() {
        let s = open_map();
        let mut r = result(Outcome::Reached, &[]);
        assert_eq!(classify(&s, &r), None);
        r.outcome = Outcome::Timeout;
        assert_eq!(classify(&s, &r), Some(FailureMode::Timeout));
        r.outcome = Outcome::Stuck;
        let e = classify_failure(&s, &World::build(&s), &r, &FlightConfig::default());
        assert!(e.unwrap_err().to_string().contains("recorded trajectory"));
    }
}

#[cfg(test)]
mod tail_tests {
    use super::*;

    #[test]
    fn a_tail_holds_the_last_poses_by_their_step_index() {
        let cfg = FlightConfig {
            stuck_window_s: 1.0,
            ..FlightConfig::default()
        };
        // 1 s of window at 0.05 s: 20 steps, but the 2 s look-back needs 40 (+1 for the end).
        let mut tail = PoseTail::new(&cfg, 0.05);
        assert_eq!(tail.capacity(), 41);
        for k in 0..100 {
            tail.push(k as f64, -(k as f64), 0.5 * k as f64);
        }
        assert_eq!(tail.len(), 100);
        assert_eq!(tail.pose(99), (99.0, -99.0, 49.5));
        assert_eq!(tail.pose(59), (59.0, -59.0, 29.5));
        let old = std::panic::catch_unwind(|| tail.pose(58));
        assert!(old.is_err(), "pose 58 fell out of a 41-pose tail");
    }
}

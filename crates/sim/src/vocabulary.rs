//! The FLC adapter's vocabulary: every sensed quantity a controller file may use as an input,
//! by the name of its input variable, with its geometry and unit (docs/controller.md). A
//! controller uses any of them in any order; the paper's file uses the first four, computed
//! exactly as before, so its flights do not change.
//!
//! Everything is read from what the vehicle knows: its state, the target, and its memory map
//! within the sensor's range and field of view. Angles are bearings relative to the heading in
//! degrees, counter-clockwise (left) positive; distances in metres. A distance with nothing to
//! measure takes the top of its input variable's range ("very far", the paper's convention for
//! the obstacle distance) and its angle 0.

use crate::error::SimError;
use crate::math::{Point, Vec2, wrap_angle};
use crate::planner::Observation;
use smallvec::SmallVec;

/// A sensed input of the vocabulary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// The nearest remembered obstacle cell in view: distance (m).
    ObstacleDistance,
    /// Its bearing (deg).
    ObstacleAngle,
    /// Distance to the target (m); with the route extension on, its progress: the length of
    /// the rest of the route.
    TargetDistance,
    /// Bearing of the target (deg); with the route extension on, of its current waypoint.
    TargetAngle,
    /// The nearest remembered obstacle cell in the left half of the view (bearing > 0): distance (m).
    LeftDistance,
    /// Its bearing (deg, 0 to the field of view's half angle).
    LeftAngle,
    /// The nearest in the right half (bearing < 0): distance (m).
    RightDistance,
    /// Its bearing (deg, negative).
    RightAngle,
    /// Free distance along the heading (m): to the nearest remembered obstacle cell in view
    /// whose centre lies within one cell of the heading line, ahead of the vehicle; the range
    /// when there is none.
    FreeAhead,
    /// Bearing of the middle of the widest free sector of the view (deg): the view is cut into
    /// sectors of [`SECTOR_DEG`]; a sector is free when no remembered obstacle cell in view
    /// lies in it. Ties go to the sector nearest the heading; with no free sector, the sector
    /// whose nearest cell is farthest.
    WidestGapAngle,
    /// Bearing of the open direction nearest the target's (deg), after VFH+'s choice of a
    /// candidate direction: runs of free sectors (as for [`Input::WidestGapAngle`]) at least
    /// [`GAP_MIN_SECTORS`] wide are gaps; in a gap that holds the target's bearing, that
    /// bearing (kept [`GAP_MARGIN_SECTORS`] inside the gap's edges); otherwise the gap edge
    /// nearest the target's bearing, moved that margin inside. The target is the one
    /// `target_angle` reads (the route's waypoint with the route extension on). With no gap,
    /// the widest gap's bearing.
    GoalGapAngle,
    /// Time to collision along the heading (s): the free distance ahead over the speed.
    TimeToCollision,
    /// The nearest obstacle's own speed towards the vehicle (m/s), estimated from the
    /// motion of the nearest remembered point between successive steps: `-u·Δp/Δt`, `u` the
    /// unit vector from the vehicle to the point, smoothed over [`CLOSING_TAU_S`]. A static
    /// wall's nearest point slides along the wall, across `u`, so it reads near 0; the docs
    /// measure the error. 0 while nothing is in view.
    ClosingSpeed,
    /// Distance to the mission's current target (m), even with the route extension on.
    GoalDistance,
    /// Bearing of the current target (deg), even with the route extension on.
    GoalAngle,
}

/// Time constant of the closing speed's smoothing (s).
pub const CLOSING_TAU_S: f64 = 1.0;

/// A nearest point that jumps farther than this between steps (m) is another obstacle, not a
/// moving one.
pub const CLOSING_JUMP_M: f64 = 1.5;

/// Width of the sectors of [`Input::WidestGapAngle`] (deg).
pub const SECTOR_DEG: f64 = 5.0;

/// The fewest free sectors that make a gap of [`Input::GoalGapAngle`] (15°).
pub const GAP_MIN_SECTORS: usize = 3;

/// How far inside a gap's edge [`Input::GoalGapAngle`] keeps at least (sectors; 10°).
pub const GAP_MARGIN_SECTORS: f64 = 2.0;

/// The clearance (m) by which [`Input::GoalGapAngle`] passes the cell beside a gap's edge: the
/// margin is at least `asin(GAP_CLEARANCE_M / d)` for that cell at distance `d` (VFH+'s
/// enlargement of obstacles by the vehicle's radius and a safety distance).
pub const GAP_CLEARANCE_M: f64 = 10.0;

impl Input {
    /// Every input, in the documented order.
    pub const ALL: [Input; 15] = [
        Input::ObstacleDistance,
        Input::ObstacleAngle,
        Input::TargetDistance,
        Input::TargetAngle,
        Input::LeftDistance,
        Input::LeftAngle,
        Input::RightDistance,
        Input::RightAngle,
        Input::FreeAhead,
        Input::WidestGapAngle,
        Input::GoalGapAngle,
        Input::TimeToCollision,
        Input::ClosingSpeed,
        Input::GoalDistance,
        Input::GoalAngle,
    ];

    /// The input variable name a controller file uses.
    pub fn name(self) -> &'static str {
        match self {
            Input::ObstacleDistance => "obstacle_distance",
            Input::ObstacleAngle => "obstacle_angle",
            Input::TargetDistance => "target_distance",
            Input::TargetAngle => "target_angle",
            Input::LeftDistance => "left_distance",
            Input::LeftAngle => "left_angle",
            Input::RightDistance => "right_distance",
            Input::RightAngle => "right_angle",
            Input::FreeAhead => "free_ahead",
            Input::WidestGapAngle => "widest_gap_angle",
            Input::GoalGapAngle => "goal_gap_angle",
            Input::TimeToCollision => "time_to_collision",
            Input::ClosingSpeed => "closing_speed",
            Input::GoalDistance => "goal_distance",
            Input::GoalAngle => "goal_angle",
        }
    }

    /// The input of a variable name; the error names it and lists the vocabulary.
    ///
    /// ```
    /// use fuzzypilot_sim::Input;
    /// assert_eq!(Input::parse("free_ahead").unwrap(), Input::FreeAhead);
    /// assert!(Input::parse("wind").unwrap_err().to_string().contains("`wind` is not a sensed input"));
    /// ```
    pub fn parse(name: &str) -> Result<Input, SimError> {
        Input::ALL
            .into_iter()
            .find(|i| i.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Input::ALL.iter().map(|i| i.name()).collect();
                SimError::Params(format!(
                    "flc: input variable `{name}` is not a sensed input; the vocabulary is {}",
                    names.join(", ")
                ))
            })
    }

    /// Needs the scan of the memory in view (beyond the nearest cell).
    fn needs_scan(self) -> bool {
        matches!(
            self,
            Input::LeftDistance
                | Input::LeftAngle
                | Input::RightDistance
                | Input::RightAngle
                | Input::FreeAhead
                | Input::WidestGapAngle
                | Input::GoalGapAngle
                | Input::TimeToCollision
        )
    }
}

/// What one scan of the memory in view gives.
#[derive(Debug, Clone, Copy)]
struct ViewScan {
    left: Option<(f64, f64)>,
    right: Option<(f64, f64)>,
    free_ahead: f64,
    widest_gap: f64,
    goal_gap: f64,
}

/// Each input with what "very far" is for it, inline up to four (the paper's controller and
/// the learning batch's observation read four): a learning batch reads them every step, and
/// on the heap they were a cache line of their own.
type Slots = SmallVec<[(Input, f64); 4]>;

/// The inputs a controller reads, in its variables' order, with what "very far" is for each.
#[derive(Debug, Clone)]
pub struct Inputs {
    slots: Slots,
    scan: bool,
    /// Does an input read the closing speed (estimated, and its state kept, only then)?
    closing_read: bool,
    /// The nearest obstacle point at the last step, with the time.
    last: Option<(f64, Point)>,
    /// The smoothed closing speed.
    closing: f64,
    sectors: Vec<f64>,
}

impl Inputs {
    /// The inputs of variables `names` with ranges' tops `very_far`.
    pub fn new<'a>(names: impl IntoIterator<Item = (&'a str, f64)>) -> Result<Inputs, SimError> {
        let slots = names
            .into_iter()
            .map(|(n, far)| Ok((Input::parse(n)?, far)))
            .collect::<Result<Slots, SimError>>()?;
        Ok(Inputs {
            scan: slots.iter().any(|(i, _)| i.needs_scan()),
            closing_read: slots.iter().any(|(i, _)| *i == Input::ClosingSpeed),
            slots,
            last: None,
            closing: 0.0,
            sectors: Vec::new(),
        })
    }

    /// The inputs the controller reads.
    pub fn names(&self) -> Vec<&'static str> {
        self.slots.iter().map(|(i, _)| i.name()).collect()
    }

    /// The inputs that scan the memory map beyond its nearest cell in view, by name.
    pub fn scanning(&self) -> Vec<&'static str> {
        self.slots
            .iter()
            .filter(|(i, _)| i.needs_scan())
            .map(|(i, _)| i.name())
            .collect()
    }

    /// Forgets the last step (a new flight).
    pub fn reset(&mut self) {
        self.last = None;
        self.closing = 0.0;
    }

    /// Fills `x` (one value per input, in order) for an observation, steering for `goal` with
    /// `distance` to go (the target, or the route's subgoal).
    pub fn fill(&mut self, obs: &Observation<'_>, goal: Point, distance: f64, x: &mut [f64]) {
        let s = obs.state;
        let bearing_deg = |p: Point| {
            let v = p - s.pos;
            wrap_angle(v.y.atan2(v.x) - s.heading).to_degrees()
        };
        let scan = self
            .scan
            .then(|| self.view_scan(obs, bearing_deg(goal).to_radians()));
        let closing = if self.closing_read {
            self.closing_speed(obs)
        } else {
            0.0
        };
        for (slot, &(input, far)) in x.iter_mut().zip(&self.slots) {
            *slot = match input {
                Input::ObstacleDistance => obs.nearest.map_or(far, |n| n.distance),
                Input::ObstacleAngle => obs.nearest.map_or(0.0, |n| n.bearing.to_degrees()),
                Input::TargetDistance => distance,
                Input::TargetAngle => bearing_deg(goal),
                Input::GoalDistance => (obs.target - s.pos).norm(),
                Input::GoalAngle => bearing_deg(obs.target),
                Input::ClosingSpeed => closing,
                _ => {
                    let v = scan.expect("scanned for the inputs that need it");
                    match input {
                        Input::LeftDistance => v.left.map_or(far, |l| l.0),
                        Input::LeftAngle => v.left.map_or(0.0, |l| l.1.to_degrees()),
                        Input::RightDistance => v.right.map_or(far, |r| r.0),
                        Input::RightAngle => v.right.map_or(0.0, |r| r.1.to_degrees()),
                        Input::FreeAhead => v.free_ahead,
                        Input::WidestGapAngle => v.widest_gap.to_degrees(),
                        Input::GoalGapAngle => v.goal_gap.to_degrees(),
                        _ => v.free_ahead / s.speed.max(1e-9),
                    }
                }
            };
        }
    }

    /// The nearest point's own velocity towards the vehicle, `-u·Δp/Δt`, smoothed over
    /// [`CLOSING_TAU_S`]; a jump of the nearest point by more than [`CLOSING_JUMP_M`] (another
    /// obstacle came nearer) is no motion and gives 0 for that step.
    fn closing_speed(&mut self, obs: &Observation<'_>) -> f64 {
        let now = obs.nearest.map(|n| (obs.t, n.point));
        let raw = match (self.last, now) {
            (Some((t0, p0)), Some((t1, p1))) if t1 > t0 => {
                let dp = p1 - p0;
                let to = p1 - obs.state.pos;
                let d = to.norm();
                if dp.norm() > CLOSING_JUMP_M || d == 0.0 {
                    Some((t1 - t0, 0.0))
                } else {
                    Some((t1 - t0, -(to / d).dot(&dp) / (t1 - t0)))
                }
            }
            _ => None,
        };
        self.closing = match raw {
            Some((dt, v)) => self.closing + (v - self.closing) * (dt / CLOSING_TAU_S).min(1.0),
            None => 0.0,
        };
        self.last = now;
        self.closing
    }

    /// One pass over the memory in view: the nearest cell of each half, the free distance
    /// ahead, the widest free sector and the open bearing nearest `goal_bearing` (rad).
    fn view_scan(&mut self, obs: &Observation<'_>, goal_bearing: f64) -> ViewScan {
        let s = obs.state;
        let p = obs.params;
        let fov = p.fov_half_deg.to_radians();
        let width = SECTOR_DEG.to_radians();
        let n = ((2.0 * fov / width).ceil() as usize).max(1);
        // Per sector: the nearest cell in it (INFINITY: free).
        self.sectors.clear();
        self.sectors.resize(n, f64::INFINITY);
        let dir = Vec2::new(s.heading.cos(), s.heading.sin());
        let corridor = obs.bounds.cell_m;
        let mut out = ViewScan {
            left: None,
            right: None,
            free_ahead: p.r_s,
            widest_gap: 0.0,
            goal_gap: 0.0,
        };
        let sectors = &mut self.sectors;
        let nearer = |best: Option<(f64, f64)>, d: f64| best.is_none_or(|(bd, _)| d < bd);
        obs.memory
            .for_each_in_view(s.pos, s.heading, p.r_s, fov, |q, d, bearing| {
                if bearing > 0.0 && nearer(out.left, d) {
                    out.left = Some((d, bearing));
                } else if bearing < 0.0 && nearer(out.right, d) {
                    out.right = Some((d, bearing));
                }
                let v = q - s.pos;
                let along = v.dot(&dir);
                if along > 0.0 && v.perp(&dir).abs() <= corridor {
                    out.free_ahead = out.free_ahead.min(along);
                }
                let k = (((bearing + fov) / width).floor().max(0.0) as usize).min(n - 1);
                sectors[k] = sectors[k].min(d);
            });
        out.widest_gap = widest_gap(&self.sectors, fov, width);
        out.goal_gap = goal_gap(&self.sectors, fov, width, goal_bearing).unwrap_or(out.widest_gap);
        out
    }
}

/// The bearing (radians) of [`Input::GoalGapAngle`] over the sectors' nearest cells, `None`
/// when no gap is [`GAP_MIN_SECTORS`] wide and wide enough for its margins.
fn goal_gap(sectors: &[f64], fov: f64, width: f64, goal: f64) -> Option<f64> {
    // The margin from an edge whose blocked neighbour's nearest cell is `d` away: at least
    // GAP_MARGIN_SECTORS, and the angle that passes it GAP_CLEARANCE_M aside.
    let margin = |d: Option<&f64>| {
        let clear = d.map_or(0.0, |&d| (GAP_CLEARANCE_M / d).min(1.0).asin());
        (GAP_MARGIN_SECTORS * width).max(clear)
    };
    let mut best: Option<f64> = None;
    for (start, k) in free_runs(sectors) {
        if k - start < GAP_MIN_SECTORS {
            continue;
        }
        // The gap's edges, moved their margins inside; the view's own edges need none.
        let lo = -fov + start as f64 * width;
        let hi = -fov + k as f64 * width;
        let lo = lo
            + if start == 0 {
                0.0
            } else {
                margin(sectors.get(start - 1))
            };
        let hi = hi
            - if k == sectors.len() {
                0.0
            } else {
                margin(sectors.get(k))
            };
        if lo > hi {
            continue;
        }
        let b = goal.clamp(lo, hi);
        // Ties (to rounding) go to the gap found first, the rightmost.
        if best.is_none_or(|bb| (b - goal).abs() < (bb - goal).abs() - 1e-9) {
            best = Some(b);
        }
    }
    best
}

/// The runs of free (infinite) sectors, as half-open index ranges, from the right.
fn free_runs(sectors: &[f64]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        while k < sectors.len() && sectors[k].is_finite() {
            k += 1;
        }
        let start = k;
        while k < sectors.len() && sectors[k].is_infinite() {
            k += 1;
        }
        (k > start).then_some((start, k))
    })
}

/// The bearing (radians) of the middle of the widest run of free sectors (ties: the run whose
/// middle is nearest the heading); with none free, of the sector whose nearest cell is
/// farthest.
fn widest_gap(sectors: &[f64], fov: f64, width: f64) -> f64 {
    let middle = |a: usize, b: usize| -fov + (a + b) as f64 * 0.5 * width;
    let mut best: Option<(usize, f64)> = None;
    for (start, k) in free_runs(sectors) {
        let (len, m) = (k - start, middle(start, k));
        if best.is_none_or(|(bl, bm)| len > bl || (len == bl && m.abs() < bm.abs())) {
            best = Some((len, m));
        }
    }
    match best {
        Some((_, m)) => m.clamp(-fov, fov),
        None => {
            let far = (0..sectors.len())
                .max_by(|&a, &b| sectors[a].total_cmp(&sectors[b]).then(b.cmp(&a)))
                .unwrap_or(0);
            middle(far, far + 1).clamp(-fov, fov)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_widest_gap_is_the_middle_of_the_longest_free_run() {
        let (fov, w) = (90f64.to_radians(), 5f64.to_radians());
        // 36 sectors; free from 20 to 31 (12 sectors), a shorter free run 0..4.
        let mut s = vec![10.0; 36];
        for k in (0..4).chain(20..32) {
            s[k] = f64::INFINITY;
        }
        let g = widest_gap(&s, fov, w).to_degrees();
        assert!((g - (-90.0 + 26.0 * 5.0)).abs() < 1e-9, "{g}");
        // Nothing free: the sector with the farthest nearest cell.
        let mut s = vec![10.0; 36];
        s[5] = 40.0;
        assert!((widest_gap(&s, fov, w).to_degrees() - (-90.0 + 27.5)).abs() < 1e-9);
    }

    #[test]
    fn the_goal_gap_is_the_open_bearing_nearest_the_target() {
        let (fov, w) = (90f64.to_radians(), 5f64.to_radians());
        let deg = |x: f64| x.to_radians();
        // Free sectors 0..6 (-90..-60 deg) and 20..22 (10..20 deg, two: too narrow), and
        // 26..36 (40..90 deg); the blocked sectors' nearest cells 100 m away, where 10 m of
        // clearance needs 5.7 deg, less than the 10 deg margin.
        let mut s = vec![100.0; 36];
        for k in (0..6).chain(20..22).chain(26..36) {
            s[k] = f64::INFINITY;
        }
        let g = |goal: f64| goal_gap(&s, fov, w, deg(goal)).unwrap().to_degrees();
        // A target inside a gap: its own bearing.
        assert!((g(60.0) - 60.0).abs() < 1e-9);
        // Beside a gap: its nearest edge, 10 deg inside (40 + 10); the narrow gap is no gap.
        assert!((g(15.0) - 50.0).abs() < 1e-9, "{}", g(15.0));
        // Nearer the other gap: -60 - ... its edge at -60, 10 deg inside.
        assert!((g(-40.0) + 70.0).abs() < 1e-9, "{}", g(-40.0));
        // Behind the view's edge: the gap that reaches it, whose view-side edge needs no
        // margin (nothing is known beyond it to clear).
        assert!((g(170.0) - 90.0).abs() < 1e-9);
        // A near cell beside an edge widens its margin: at 20 m, asin(10 / 20) = 30 deg.
        s[25] = 20.0;
        let near = goal_gap(&s, fov, w, deg(15.0)).unwrap().to_degrees();
        assert!((near - 70.0).abs() < 1e-9, "{near}");
        // A gap of four sectors (20 deg) is narrower than its two margins: no gap, and with
        // none the caller takes the widest gap.
        let mut s4 = vec![100.0; 36];
        s4[10..14].fill(f64::INFINITY);
        assert!(goal_gap(&s4, fov, w, deg(80.0)).is_none());
        assert!(goal_gap(&vec![100.0; 36], fov, w, 0.0).is_none());
    }
}

//! An opt-in extension of the paper's FLC, off by default: its target inputs are taken from a
//! route planned on the vehicle's own memory map, with unknown space assumed free.
//!
//! Why: the paper's controller is pulled straight at the target. In a C pocket wider than the
//! redefinition distance can close (70 m and more at r_f = 25 m), the target behind the back
//! wall pulls the vehicle back in whenever the wall reads "far", and it patrols the wall until
//! the stuck rule ends the flight (docs/simulation.md). With a route, the FLC steers for the
//! route's next waypoint instead: once the walls it has seen close the way to the target, the
//! route leads out of the mouth. The 40 rules, the sensor and the redefinition are unchanged.
//!
//! How: the memory map is read into a coarse grid (`cell_m`, 10 m by default); a coarse cell
//! holding a remembered obstacle cell (sensed or redefined) is blocked. A* (8-connected, no
//! cutting past a blocked corner) finds the cheapest route, with a cell within `clearance_m` of
//! a blocked one costing more the closer it is; the route is then pulled tight into waypoints
//! that see each other. It is planned again when a newly blocked cell lands within the
//! clearance of the route, when the target moves to another cell or changes, and every
//! `replan_s`. The FLC gets the bearing to the current waypoint and, as the target distance,
//! the length of the rest of the route. Everything is integer or a fixed sequence of floating
//! operations, so flights stay deterministic.

use serde::{Deserialize, Serialize};

use crate::astar::{AStar, Grid8};
use crate::error::SimError;
use crate::grid::{all_cells_on_segment, cell_center, for_each_cell_on_segment};
use crate::math::Point;
use crate::params::require_positive;
use crate::planner::Observation;

/// Settings of the route extension (`[flc_route]` in a config file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RouteConfig {
    /// Take the FLC's target inputs from a route on the memory map (off: the paper's FLC).
    pub enabled: bool,
    /// Cell of the planning grid (m; at least the map's cell). The grid takes about 17 bytes
    /// per cell: 2.1 MB for the study's 3.5 km map at 10 m.
    pub cell_m: f64,
    /// Cells closer than this to a remembered obstacle cost more (m).
    pub clearance_m: f64,
    /// Plan again at least this often (s), for a vehicle pushed off its route.
    pub replan_s: f64,
}

impl Default for RouteConfig {
    fn default() -> Self {
        RouteConfig {
            enabled: false,
            cell_m: 10.0,
            clearance_m: 25.0,
            replan_s: 5.0,
        }
    }
}

impl RouteConfig {
    /// Checks the values.
    ///
    /// ```
    /// use fuzzypilot_sim::RouteConfig;
    /// let bad = RouteConfig { cell_m: 0.0, ..RouteConfig::default() };
    /// assert_eq!(
    ///     bad.validate().unwrap_err().to_string(),
    ///     "flc_route: cell_m must be a positive number, got 0"
    /// );
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        require_positive(
            "flc_route",
            &[
                ("cell_m", self.cell_m),
                ("clearance_m", self.clearance_m),
                ("replan_s", self.replan_s),
            ],
        )?;
        if self.clearance_m / self.cell_m > 50.0 {
            return Err(SimError::Params(format!(
                "flc_route: clearance_m ({}) may be at most 50 times cell_m ({})",
                self.clearance_m, self.cell_m
            )));
        }
        Ok(())
    }
}

/// Straight and diagonal step costs (10 and 14: integer, so the search is exact).
const STRAIGHT: u32 = 10;
const DIAGONAL: u32 = 14;

/// Lines of sight keep this far from remembered obstacles where their ends allow (cells).
const SIGHT_CLEARANCE: u8 = 2;

/// The planning grid over one world and the A* scratch, built on the first step.
#[derive(Debug, Clone)]
struct Coarse {
    w: usize,
    h: usize,
    cell: f64,
    fine_w: usize,
    fine_cell: f64,
    /// Chebyshev distance (cells) to the nearest blocked cell, capped at `k + 1`; 0 = blocked.
    near: Vec<u8>,
    /// Clearance in cells.
    k: u8,
    /// Memory obstacle cells read so far.
    seen: usize,
    astar: AStar<u32>,
    /// Cells of the current route (stamped with `route_id`).
    on_route: Vec<u32>,
    route_id: u32,
}

impl Coarse {
    /// Over a fine grid of `fine_w` x `fine_h` cells of `fine_cell` m. A planning cell finer
    /// than the map's would hold nothing the map does not, so it is widened to the map's.
    fn new(cfg: &RouteConfig, fine_w: usize, fine_h: usize, fine_cell: f64) -> Coarse {
        let cell = cfg.cell_m.max(fine_cell);
        let w = ((fine_w as f64 * fine_cell) / cell).ceil().max(1.0) as usize;
        let h = ((fine_h as f64 * fine_cell) / cell).ceil().max(1.0) as usize;
        let k = (cfg.clearance_m / cell).ceil() as u8;
        let n = w * h;
        Coarse {
            w,
            h,
            cell,
            fine_w,
            fine_cell,
            near: vec![k + 1; n],
            k,
            seen: 0,
            astar: AStar::new(n),
            on_route: vec![0; n],
            // Above every stamp, so that no cell is on a route before the first one.
            route_id: 1,
        }
    }

    fn cell_of(&self, p: Point) -> usize {
        let i = ((p.x / self.cell).floor().max(0.0) as usize).min(self.w - 1);
        let j = ((p.y / self.cell).floor().max(0.0) as usize).min(self.h - 1);
        j * self.w + i
    }

    fn center(&self, c: usize) -> Point {
        cell_center(c % self.w, c / self.w, self.cell)
    }

    /// Reads the memory cells added since the last call; true when one lands within the
    /// clearance of the current route.
    fn absorb(&mut self, added: &[u32]) -> bool {
        let mut hit = false;
        let k = self.k as i64;
        for &c in &added[self.seen.min(added.len())..] {
            let (fi, fj) = (c as usize % self.fine_w, c as usize / self.fine_w);
            let b = self.cell_of(cell_center(fi, fj, self.fine_cell));
            if self.near[b] == 0 {
                continue;
            }
            let (bi, bj) = ((b % self.w) as i64, (b / self.w) as i64);
            for j in (bj - k).max(0)..=(bj + k).min(self.h as i64 - 1) {
                for i in (bi - k).max(0)..=(bi + k).min(self.w as i64 - 1) {
                    let n = j as usize * self.w + i as usize;
                    let d = (i - bi).abs().max((j - bj).abs()) as u8;
                    self.near[n] = self.near[n].min(d);
                    hit |= self.on_route[n] == self.route_id;
                }
            }
        }
        self.seen = added.len();
        hit
    }

    /// The cost multiplier of entering a cell: 1 beyond the clearance, up to k + 1 beside a
    /// blocked cell (the goal cell may itself be blocked; it costs the most).
    fn weight(&self, n: usize) -> u32 {
        let d = self.near[n].max(1);
        if d > self.k {
            1
        } else {
            u32::from(self.k) + 2 - u32::from(d)
        }
    }

    /// A* from `s` to `t`: the cells of the cheapest route, start first, or None.
    fn search(&mut self, s: usize, t: usize) -> Option<Vec<usize>> {
        let mut astar = std::mem::take(&mut self.astar);
        let found = astar.search(&*self, s, t).map(|(_, cells)| cells);
        self.astar = astar;
        found
    }

    /// Does the segment a-b cross no cell nearer than `min_near` to an obstacle? `min_near`
    /// is lowered to what the end cells allow, so a vehicle beside a wall can still see.
    fn sees(&self, a: Point, b: Point, min_near: u8) -> bool {
        let m = min_near
            .min(self.near[self.cell_of(a)])
            .min(self.near[self.cell_of(b)]);
        let (w, h) = (self.w as i64, self.h as i64);
        all_cells_on_segment(
            (a.x / self.cell, a.y / self.cell),
            (b.x / self.cell, b.y / self.cell),
            |i, j| {
                i < 0 || j < 0 || i >= w || j >= h || self.near[(j * w + i) as usize] >= m.max(1)
            },
        )
    }

    /// The waypoints of a route of `cells` from `from` to `target` (its last cell): from each
    /// anchor, a far route point it still sees, found by doubling the look-ahead and then
    /// halving back. Sight along a route is not monotone, so this may stop short of the
    /// farthest; it stays a point in sight. The last waypoint is `target`.
    fn pull_tight(&self, from: Point, target: Point, cells: &[usize]) -> Vec<Point> {
        let n = cells.len();
        let point = |i: usize| {
            if i + 1 == n {
                target
            } else {
                self.center(cells[i])
            }
        };
        let mut waypoints = Vec::new();
        let (mut anchor, mut i) = (from, 0);
        while i + 1 < n {
            let (mut seen, mut step, mut blind) = (i + 1, 1, n);
            while seen + 1 < n {
                let probe = (seen + step).min(n - 1);
                if self.sees(anchor, point(probe), SIGHT_CLEARANCE) {
                    seen = probe;
                    step *= 2;
                } else {
                    blind = probe;
                    break;
                }
            }
            while blind < n && blind - seen > 1 {
                let mid = seen + (blind - seen) / 2;
                if self.sees(anchor, point(mid), SIGHT_CLEARANCE) {
                    seen = mid;
                } else {
                    blind = mid;
                }
            }
            anchor = point(seen);
            waypoints.push(anchor);
            i = seen;
        }
        if waypoints.is_empty() {
            waypoints.push(target);
        }
        waypoints
    }

    /// Marks the cells of a route's segments, so that an obstacle found on them replans.
    fn stamp(&mut self, from: Point, waypoints: &[Point], cells: &[usize]) {
        self.route_id += 1;
        let id = self.route_id;
        for &c in cells {
            self.on_route[c] = id;
        }
        let (w, h) = (self.w as i64, self.h as i64);
        let mut a = from;
        for &b in waypoints {
            let on_route = &mut self.on_route;
            for_each_cell_on_segment(
                (a.x / self.cell, a.y / self.cell),
                (b.x / self.cell, b.y / self.cell),
                |i, j| {
                    if i >= 0 && j >= 0 && i < w && j < h {
                        on_route[(j * w + i) as usize] = id;
                    }
                },
            );
            a = b;
        }
    }
}

/// The planning grid as A* sees it: blocked cells (and the grid's outside) cannot be
/// entered, except the target; a cell costs more the nearer it lies to a blocked one.
impl Grid8 for Coarse {
    type Cost = u32;
    fn size(&self) -> (usize, usize) {
        (self.w, self.h)
    }
    fn enterable(&self, i: i64, j: i64, target: usize) -> bool {
        i >= 0 && j >= 0 && (i as usize) < self.w && (j as usize) < self.h && {
            let n = j as usize * self.w + i as usize;
            self.near[n] != 0 || n == target
        }
    }
    fn step(&self, n: usize, diagonal: bool) -> u32 {
        (if diagonal { DIAGONAL } else { STRAIGHT }) * self.weight(n)
    }
    fn heuristic(&self, a: usize, b: usize) -> u32 {
        let dx = (a % self.w).abs_diff(b % self.w) as u32;
        let dy = (a / self.w).abs_diff(b / self.w) as u32;
        DIAGONAL * dx.min(dy) + STRAIGHT * (dx.max(dy) - dx.min(dy))
    }
}

/// The route state of one flight: see the module docs.
#[derive(Debug, Clone)]
pub struct MemoryRoute {
    cfg: RouteConfig,
    grid: Option<Coarse>,
    /// Waypoints after the vehicle's position when planned; the last is the target.
    waypoints: Vec<Point>,
    /// Route length from waypoint i to the end.
    rest: Vec<f64>,
    next: usize,
    planned_at: f64,
    target: Option<(usize, usize)>,
    replans: u64,
}

impl MemoryRoute {
    /// A route planner (the config must validate).
    pub fn new(cfg: RouteConfig) -> Result<MemoryRoute, SimError> {
        cfg.validate()?;
        Ok(MemoryRoute {
            cfg,
            grid: None,
            waypoints: Vec::new(),
            rest: Vec::new(),
            next: 0,
            planned_at: f64::NEG_INFINITY,
            target: None,
            replans: 0,
        })
    }

    /// How many times a route was planned in this flight.
    pub fn replans(&self) -> u64 {
        self.replans
    }

    /// The waypoints of the current route (the last is the target).
    pub fn waypoints(&self) -> &[Point] {
        &self.waypoints
    }

    /// Where the FLC should steer this step and the distance it should read: the current
    /// waypoint and the length of the rest of the route (the target and its straight-line
    /// distance when no route exists in memory).
    pub fn subgoal(&mut self, obs: &Observation<'_>) -> (Point, f64) {
        let cfg = self.cfg;
        let map = obs.bounds;
        let grid = self.grid.get_or_insert_with(|| {
            let (w, h) = map.cells();
            Coarse::new(&cfg, w, h, map.cell_m)
        });
        let pos = obs.state.pos;
        let mut replan = grid.absorb(obs.memory.obstacle_cells());
        let target_key = (obs.target_index, grid.cell_of(obs.target));
        replan |= self.target != Some(target_key);
        replan |= obs.t - self.planned_at >= cfg.replan_s;
        if replan {
            self.target = Some(target_key);
            self.planned_at = obs.t;
            self.replans += 1;
            self.waypoints.clear();
            self.next = 0;
            if grid.sees(pos, obs.target, SIGHT_CLEARANCE) {
                // The target is in sight in memory: no search (most steps of most flights).
                self.waypoints.push(obs.target);
                grid.stamp(pos, &self.waypoints, &[]);
            } else if let Some(cells) = grid.search(grid.cell_of(pos), grid.cell_of(obs.target)) {
                self.waypoints = grid.pull_tight(pos, obs.target, &cells);
                grid.stamp(pos, &self.waypoints, &cells);
            }
            self.rest = vec![0.0; self.waypoints.len()];
            for i in (0..self.waypoints.len().saturating_sub(1)).rev() {
                self.rest[i] =
                    self.rest[i + 1] + (self.waypoints[i + 1] - self.waypoints[i]).norm();
            }
        }
        if self.waypoints.is_empty() {
            return (obs.target, (obs.target - pos).norm());
        }
        let last = self.waypoints.len() - 1;
        self.waypoints[last] = obs.target;
        // Move on when the waypoint is reached or the next one is already in sight.
        while self.next < last {
            let d = (self.waypoints[self.next] - pos).norm();
            if d <= grid.cell
                || (d <= obs.params.r_s
                    && grid.sees(pos, self.waypoints[self.next + 1], SIGHT_CLEARANCE))
            {
                self.next += 1;
            } else {
                break;
            }
        }
        let wp = self.waypoints[self.next];
        (wp, (wp - pos).norm() + self.rest[self.next])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 200 x 200 m map of 1 m cells under a 10 m planning grid.
    fn coarse() -> Coarse {
        Coarse::new(&RouteConfig::default(), 200, 200, 1.0)
    }

    fn fine(cells: impl IntoIterator<Item = (usize, usize)>) -> Vec<u32> {
        cells
            .into_iter()
            .map(|(i, j)| (j * 200 + i) as u32)
            .collect()
    }

    #[test]
    fn a_route_goes_around_the_end_of_a_remembered_wall() {
        let mut g = coarse();
        // A wall at x = 100 m from y = 0 to 170 m.
        assert!(!g.absorb(&fine((0..170).map(|j| (100, j)))));
        let (s, t) = (
            g.cell_of(Point::new(50.0, 100.0)),
            g.cell_of(Point::new(150.0, 100.0)),
        );
        let cells = g.search(s, t).unwrap();
        assert_eq!((cells[0], *cells.last().unwrap()), (s, t));
        assert!(cells.iter().all(|&c| g.near[c] != 0));
        // Round the free end, at the clearance where the map allows (3 cells = 30 m > 25 m).
        let top = cells.iter().map(|&c| c / g.w).max().unwrap();
        assert!(top >= 17, "crossed at row {top}");
        for pair in cells.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            assert!((a % g.w).abs_diff(b % g.w) <= 1 && (a / g.w).abs_diff(b / g.w) <= 1);
        }
        // Pulled tight: a few waypoints, each in sight of the one before, ending at the target,
        // and no longer than the cell route.
        let (from, target) = (Point::new(50.0, 100.0), Point::new(150.0, 100.0));
        let wps = g.pull_tight(from, target, &cells);
        assert!(wps.len() >= 2 && wps.len() <= 4, "{wps:?}");
        assert_eq!(*wps.last().unwrap(), target);
        let mut a = from;
        let mut length = 0.0;
        for &b in &wps {
            assert!(g.sees(a, b, SIGHT_CLEARANCE), "{a} -> {b}");
            length += (b - a).norm();
            a = b;
        }
        let cell_route: f64 = cells
            .windows(2)
            .map(|p| (g.center(p[1]) - g.center(p[0])).norm())
            .sum();
        assert!(length <= cell_route + 10.0, "{length} vs {cell_route}");
        assert!(!g.sees(from, target, SIGHT_CLEARANCE));
    }

    #[test]
    fn no_route_squeezes_between_cells_that_touch_at_a_corner() {
        let mut g = coarse();
        // A diagonal wall corner to corner: only corners join its coarse cells.
        g.absorb(&fine((0..200).map(|k| (k, k))));
        let s = g.cell_of(Point::new(150.0, 30.0));
        let t = g.cell_of(Point::new(30.0, 150.0));
        assert!(g.search(s, t).is_none());
        // Open one cell of the wall and the route goes through it.
        let mut g = coarse();
        g.absorb(&fine(
            (0..200).filter(|k| !(100..110).contains(k)).map(|k| (k, k)),
        ));
        let cells = g.search(s, t).unwrap();
        assert!(cells.contains(&g.cell_of(Point::new(105.0, 105.0))));
    }

    #[test]
    fn an_obstacle_near_the_route_asks_for_a_new_one() {
        let mut g = coarse();
        let (s, t) = (
            g.cell_of(Point::new(20.0, 100.0)),
            g.cell_of(Point::new(180.0, 100.0)),
        );
        let cells = g.search(s, t).unwrap();
        g.stamp(Point::new(20.0, 100.0), &[Point::new(180.0, 100.0)], &cells);
        // The memory's log grows; each call reads what is new. 40 m off the route: beyond the
        // 3-cell clearance ring.
        assert!(!g.absorb(&fine([(100, 145)])));
        // 25 m off: within it.
        assert!(g.absorb(&fine([(100, 145), (60, 125)])));
        // Already read: nothing new.
        assert!(!g.absorb(&fine([(100, 145), (60, 125)])));
    }

    #[test]
    fn sight_needs_clearance_except_beside_the_ends() {
        let mut g = coarse();
        // A wall along y = 100 m from x = 60 to 140 m (planning row 10, columns 6-14).
        g.absorb(&fine((60..140).map(|i| (i, 100))));
        // A line in row 9, beside the wall, from ends far from it: not in sight.
        assert!(!g.sees(Point::new(5.0, 92.0), Point::new(195.0, 92.0), 2));
        // Row 8, two cells off: in sight.
        assert!(g.sees(Point::new(5.0, 82.0), Point::new(195.0, 82.0), 2));
        // Through the wall: never.
        assert!(!g.sees(Point::new(100.0, 50.0), Point::new(100.0, 150.0), 2));
        assert!(!g.sees(Point::new(100.0, 95.0), Point::new(100.0, 105.0), 2));
        // From beside the wall, along it: in sight (the ends lower the clearance asked).
        assert!(g.sees(Point::new(65.0, 95.0), Point::new(135.0, 95.0), 2));
    }

    #[test]
    fn a_planning_cell_finer_than_the_map_is_widened_to_the_map_cell() {
        // A 1 km map of 20 m cells: 50 x 50 planning cells of 20 m, not 100 x 100 of 10 m.
        let g = Coarse::new(&RouteConfig::default(), 50, 50, 20.0);
        assert_eq!((g.w, g.h, g.cell, g.k), (50, 50, 20.0, 2));
        // And the map's cells land in the planning cell that holds their centre.
        let mut g = g;
        g.absorb(&[(7 * 50 + 3) as u32]);
        assert_eq!(g.near[7 * 50 + 3], 0);
        assert_eq!(g.near[9 * 50 + 5], 2);
    }

    #[test]
    fn bad_settings_are_named() {
        for (cfg, field) in [
            (
                RouteConfig {
                    cell_m: -1.0,
                    ..RouteConfig::default()
                },
                "cell_m",
            ),
            (
                RouteConfig {
                    clearance_m: f64::NAN,
                    ..RouteConfig::default()
                },
                "clearance_m",
            ),
            (
                RouteConfig {
                    replan_s: 0.0,
                    ..RouteConfig::default()
                },
                "replan_s",
            ),
            (
                RouteConfig {
                    clearance_m: 600.0,
                    ..RouteConfig::default()
                },
                "at most 50 times",
            ),
        ] {
            let e = MemoryRoute::new(cfg).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}

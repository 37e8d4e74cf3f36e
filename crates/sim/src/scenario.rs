//! Scenario JSON (SPEC section 6): world, polygon obstacles, start, targets, vehicle parameters.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::math::Point;
use crate::moving::{MovingObstacle, Threats};
use crate::params::UavParams;

/// The map: a `width_m` x `height_m` rectangle of square cells; its border is a wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Width (m).
    pub width_m: f64,
    /// Height (m).
    pub height_m: f64,
    /// Cell size (m).
    #[serde(default = "one")]
    pub cell_m: f64,
}

fn one() -> f64 {
    1.0
}

impl WorldSpec {
    /// The grid's size in cells (columns, rows): a partial cell at an edge counts whole.
    pub fn cells(&self) -> (usize, usize) {
        (
            (self.width_m / self.cell_m).ceil() as usize,
            (self.height_m / self.cell_m).ceil() as usize,
        )
    }

    /// Most cells a world may have (a 1 m grid of 31.6 km x 31.6 km).
    pub const MAX_CELLS: f64 = 1e9;

    /// Checks the map: finite positive sizes and at most [`WorldSpec::MAX_CELLS`] cells. Every
    /// path that builds a world (scenario JSON, study TOML, generator, Python) calls this.
    ///
    /// ```
    /// use fuzzypilot_sim::WorldSpec;
    /// let w = WorldSpec { height_m: 1e308, ..WorldSpec::default() };
    /// assert!(w.validate().unwrap_err().to_string().starts_with("world: 3500 x 1e308 m in cells of 1 m"));
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        for (n, v) in [
            ("world.width_m", self.width_m),
            ("world.height_m", self.height_m),
            ("world.cell_m", self.cell_m),
        ] {
            finite(n, v)?;
            if v <= 0.0 {
                return Err(SimError::Scenario(format!(
                    "{n} must be positive, got {}",
                    num(v)
                )));
            }
        }
        let cells = (self.width_m / self.cell_m).ceil() * (self.height_m / self.cell_m).ceil();
        if cells.is_nan() || cells > Self::MAX_CELLS {
            return Err(SimError::Scenario(format!(
                "world: {} x {} m in cells of {} m is {cells:e} cells, too many (at most 1e9)",
                num(self.width_m),
                num(self.height_m),
                num(self.cell_m)
            )));
        }
        Ok(())
    }

    /// Says how `(x, y)` lies off the map, or None when it is on it (`[0, w) x [0, h)`).
    pub(crate) fn off_map(&self, x: f64, y: f64) -> Option<String> {
        (x < 0.0 || y < 0.0 || x >= self.width_m || y >= self.height_m).then(|| {
            format!(
                "({x}, {y}) is off the map [0, {}) x [0, {})",
                self.width_m, self.height_m
            )
        })
    }

    /// Refuses a vertex that lies farther outside the map than the map's own size: the part
    /// of a polygon outside the map is clipped by the border, but coordinates like 1e308 are
    /// a mistake, not geometry.
    pub fn check_vertices(&self, name: &str, v: &[[f64; 2]]) -> Result<(), SimError> {
        let (w, h) = (self.width_m, self.height_m);
        for (k, p) in v.iter().enumerate() {
            if p[0] < -w || p[0] > 2.0 * w || p[1] < -h || p[1] > 2.0 * h {
                return Err(SimError::Scenario(format!(
                    "{name}: vertex {k} ({}, {}) lies too far outside the map (vertices must be within [{}, {}] x [{}, {}])",
                    num(p[0]),
                    num(p[1]),
                    -w,
                    2.0 * w,
                    -h,
                    2.0 * h
                )));
            }
        }
        Ok(())
    }
}

impl Default for WorldSpec {
    fn default() -> Self {
        WorldSpec {
            width_m: 3500.0,
            height_m: 3500.0,
            cell_m: 1.0,
        }
    }
}

/// A polygon obstacle (convex or concave, either orientation; not self-intersecting).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Vertices `[x, y]` in metres, not repeating the first.
    pub vertices: Vec<[f64; 2]>,
}

/// The vehicle's initial state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (degrees, counter-clockwise from +x).
    #[serde(default)]
    pub heading_deg: f64,
    /// Speed (m/s); clamped into `[v_min, v_max]`.
    #[serde(default = "start_speed")]
    pub speed_mps: f64,
}

fn start_speed() -> f64 {
    6.5
}

/// A target, optionally moving at a constant velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// x at t = 0 (m).
    pub x: f64,
    /// y at t = 0 (m).
    pub y: f64,
    /// Velocity x (m/s).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub vx_mps: f64,
    /// Velocity y (m/s).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub vy_mps: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Target {
    /// A static target.
    pub fn at(x: f64, y: f64) -> Self {
        Target {
            x,
            y,
            vx_mps: 0.0,
            vy_mps: 0.0,
        }
    }

    /// Position at time `t` (s).
    pub fn position(&self, t: f64) -> Point {
        Point::new(self.x + self.vx_mps * t, self.y + self.vy_mps * t)
    }

    /// True when the target moves.
    pub fn moves(&self) -> bool {
        self.vx_mps != 0.0 || self.vy_mps != 0.0
    }
}

/// In-flight retasking: at `t_s` the remaining targets are replaced by `targets`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Retask {
    /// Time of the change (s).
    pub t_s: f64,
    /// The new target list, visited in order.
    pub targets: Vec<Target>,
}

/// A whole scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The map.
    #[serde(default)]
    pub world: WorldSpec,
    /// Obstacles (may overlap).
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Moving obstacles (SPEC section 6.2; absent: a static world).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moving: Vec<MovingObstacle>,
    /// Initial state.
    pub start: Start,
    /// Targets, visited in order.
    pub targets: Vec<Target>,
    /// Target list changes during the flight, in time order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub retask: Vec<Retask>,
    /// Vehicle parameters (Table 2 defaults for those not given).
    #[serde(default)]
    pub uav: UavParams,
}

/// A number for a message: plain when short, in exponent form when huge (1e308, not 309 digits).
pub(crate) fn num(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e15 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

pub(crate) fn finite(name: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SimError::Scenario(format!(
            "{name} must be a finite number, got {v}"
        )))
    }
}

/// Signed area of a ring (positive when counter-clockwise).
pub fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// True when closed segments `ab` and `cd` share a point.
pub(crate) fn segments_touch(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

/// Checks one polygon: at least 3 finite vertices, non-zero area, no self-intersection.
pub fn validate_polygon(name: &str, v: &[[f64; 2]]) -> Result<(), SimError> {
    if v.len() < 3 {
        return Err(SimError::Scenario(format!(
            "{name}: a polygon needs at least 3 vertices, got {}",
            v.len()
        )));
    }
    for (i, p) in v.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(SimError::Scenario(format!(
                "{name}: vertex {i} is not finite ({:?})",
                p
            )));
        }
    }
    if signed_area(v).abs() < 1e-9 {
        return Err(SimError::Scenario(format!(
            "{name}: degenerate polygon (zero area)"
        )));
    }
    let n = v.len();
    for i in 0..n {
        if v[i] == v[(i + 1) % n] {
            return Err(SimError::Scenario(format!(
                "{name}: vertices {i} and {} coincide",
                (i + 1) % n
            )));
        }
        for j in i + 1..n {
            // Adjacent edges share a vertex by construction.
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            if segments_touch(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]) {
                return Err(SimError::Scenario(format!(
                    "{name}: self-intersecting polygon (edge {i} meets edge {j})"
                )));
            }
        }
    }
    Ok(())
}

/// Even-odd point-in-polygon test (boundary points may go either way).
pub fn point_in_polygon(p: [f64; 2], v: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = v.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (v[i], v[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, SimError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.into(),
            source,
        })?;
        Scenario::from_json(&text)
            .map_err(|e| SimError::Scenario(format!("{}: {e}", path.display())))
    }

    /// Parses and validates scenario JSON; a parse error names the field's path (for
    /// example `moving[0].motion.constant.velocity`) and the line.
    pub fn from_json(text: &str) -> Result<Scenario, SimError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let s: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            match path.as_str() {
                "." | "" => SimError::Scenario(e.into_inner().to_string()),
                _ => SimError::Scenario(format!("{path}: {}", e.into_inner())),
            }
        })?;
        s.validate()?;
        Ok(s)
    }

    /// The scenario as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scenario always serializes")
    }

    /// Writes the scenario as JSON.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), SimError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_json()).map_err(|source| SimError::Io {
            path: path.into(),
            source,
        })
    }

    /// Checks every field: finite numbers, valid polygons, start and targets on the map and
    /// outside obstacles, at least one target, possible vehicle parameters.
    pub fn validate(&self) -> Result<(), SimError> {
        self.world.validate()?;
        self.uav.validate()?;
        for (i, o) in self.obstacles.iter().enumerate() {
            let name = format!("obstacles[{i}]");
            validate_polygon(&name, &o.vertices)?;
            self.world.check_vertices(&name, &o.vertices)?;
        }
        for (i, m) in self.moving.iter().enumerate() {
            m.validate(i, &self.world)?;
        }
        finite("start.x", self.start.x)?;
        finite("start.y", self.start.y)?;
        finite("start.heading_deg", self.start.heading_deg)?;
        finite("start.speed_mps", self.start.speed_mps)?;
        self.check_point("start", self.start.x, self.start.y)?;
        let start = Point::new(self.start.x, self.start.y);
        if !self.moving.is_empty() && Threats::new(self).clearance(start) <= 0.0 {
            return Err(SimError::Scenario(format!(
                "start ({}, {}) is inside a moving obstacle at t = 0",
                self.start.x, self.start.y
            )));
        }
        self.uav
            .check_world("", self.world.cell_m, self.start.speed_mps)?;
        if self.targets.is_empty() {
            return Err(SimError::Scenario(
                "targets: at least one target is needed".into(),
            ));
        }
        let mut lists = vec![("targets".to_string(), &self.targets)];
        let mut last_t = f64::NEG_INFINITY;
        for (k, r) in self.retask.iter().enumerate() {
            finite(&format!("retask[{k}].t_s"), r.t_s)?;
            if r.t_s < last_t {
                return Err(SimError::Scenario(format!(
                    "retask[{k}].t_s: retask times must be in order"
                )));
            }
            last_t = r.t_s;
            if r.targets.is_empty() {
                return Err(SimError::Scenario(format!(
                    "retask[{k}].targets: at least one target is needed"
                )));
            }
            lists.push((format!("retask[{k}].targets"), &r.targets));
        }
        for (name, list) in lists {
            for (i, t) in list.iter().enumerate() {
                for (f, v) in [
                    ("x", t.x),
                    ("y", t.y),
                    ("vx_mps", t.vx_mps),
                    ("vy_mps", t.vy_mps),
                ] {
                    finite(&format!("{name}[{i}].{f}"), v)?;
                }
                self.check_point(&format!("{name}[{i}]"), t.x, t.y)?;
            }
        }
        Ok(())
    }

    fn check_point(&self, name: &str, x: f64, y: f64) -> Result<(), SimError> {
        if let Some(off) = self.world.off_map(x, y) {
            return Err(SimError::Scenario(format!("{name} {off}")));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if point_in_polygon([x, y], &o.vertices) {
                return Err(SimError::Scenario(format!(
                    "{name} ({x}, {y}) is inside obstacles[{i}]"
                )));
            }
        }
        Ok(())
    }

    /// Straight-line length through start and targets in order (m).
    pub fn straight_route_length(&self) -> f64 {
        let mut p = [self.start.x, self.start.y];
        let mut l = 0.0;
        for t in &self.targets {
            l += ((t.x - p[0]).powi(2) + (t.y - p[1]).powi(2)).sqrt();
            p = [t.x, t.y];
        }
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Scenario {
        Scenario::from_json(
            r#"{"world": {"width_m": 500, "height_m": 500},
            "obstacles": [{"vertices": [[100,100],[200,100],[200,200],[100,200]]}],
            "start": {"x": 10, "y": 10, "heading_deg": 45},
            "targets": [{"x": 400, "y": 400}]}"#,
        )
        .unwrap()
    }

    /// The validation error of the base scenario after `edit`.
    fn error_after(edit: impl FnOnce(&mut Scenario)) -> String {
        let mut s = base();
        edit(&mut s);
        s.validate().unwrap_err().to_string()
    }

    #[test]
    fn bad_scenarios_name_the_field() {
        assert_eq!(
            error_after(|s| {
                s.obstacles[0].vertices = vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 5.0]]
            }),
            "obstacles[0]: self-intersecting polygon (edge 0 meets edge 2)"
        );
        let e = error_after(|s| s.obstacles[0].vertices.truncate(2));
        assert!(e.contains("at least 3 vertices"), "{e}");
        let e = error_after(|s| s.obstacles[0].vertices = vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]);
        assert!(e.contains("degenerate"), "{e}");
        assert_eq!(
            error_after(|s| {
                s.targets[0].x = 150.0;
                s.targets[0].y = 150.0;
            }),
            "targets[0] (150, 150) is inside obstacles[0]"
        );
        let e = error_after(|s| s.start.x = 900.0);
        assert!(e.starts_with("start (900, 10) is off the map"), "{e}");
        let e = error_after(|s| s.targets.clear());
        assert!(e.contains("at least one target"), "{e}");
        let e = error_after(|s| s.uav.v_min = 20.0);
        assert!(e.contains("v_min (20) must not exceed v_max (10)"), "{e}");
        let e = error_after(|s| s.uav.tau_v = 0.0);
        assert!(e.contains("tau_v must be a positive number"), "{e}");
        // NaN cannot be written in JSON; a huge number overflows to an error from serde.
        let err =
            Scenario::from_json(r#"{"start": {"x": NaN, "y": 1}, "targets": []}"#).unwrap_err();
        assert!(err.to_string().contains("line 1"), "{err}");
        let err = Scenario::from_json(
            r#"{"start": {"x": 1, "y": 1}, "targets": [{"x": 3, "y": 3}], "uav": {"vmax": 3}}"#,
        )
        .unwrap_err();
        assert!(err.to_string().contains("unknown field `vmax`"), "{err}");
    }
}

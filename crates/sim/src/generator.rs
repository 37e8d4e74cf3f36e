//! Random environments of the paper's three densities (paper 5.1, SPEC section 5).
//!
//! Three obstacle types of fixed shape and size, each about 0.6 km²: a 1000 m x 600 m
//! rectangle, an irregular convex heptagon, and a C shape (1000 m x 900 m outside, 250 m walls,
//! a 750 m x 400 m pocket). Per obstacle the type, the position (centre uniform in the map less
//! a 300 m margin) and a rotation by a multiple of 90° are random. Overlap is allowed; an
//! obstacle that would come within `r_f` of the start is placed again. The area fraction is
//! measured on the grid and the whole draw repeated until it falls in the density's band.
//! Targets are uniform on the map (50 m margin), at least `r_f` from every obstacle and at least
//! 500 m from the start (so that every flight has a route to judge), and must be reachable from
//! the start by a route with at least `r_f / 2` clearance, checked (conservatively) on a 10 m
//! lattice.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::grid::{BitGrid, World};
use crate::math::Point;
use crate::params::UavParams;
use crate::reach::Reachability;
use crate::scenario::{Obstacle, Scenario, Start, Target, WorldSpec};

/// Obstacle density of an environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Density {
    /// 5 obstacles, area below 30 %.
    Simple,
    /// 10 obstacles, area 30-50 %.
    Moderate,
    /// 15 obstacles, area above 50 %.
    Complex,
}

impl Density {
    /// All three, in order.
    pub const ALL: [Density; 3] = [Density::Simple, Density::Moderate, Density::Complex];

    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Density::Simple => "simple",
            Density::Moderate => "moderate",
            Density::Complex => "complex",
        }
    }

    /// Parses a lower-case name.
    pub fn parse(s: &str) -> Result<Density, SimError> {
        match s {
            "simple" => Ok(Density::Simple),
            "moderate" => Ok(Density::Moderate),
            "complex" => Ok(Density::Complex),
            _ => Err(SimError::Params(format!(
                "unknown density `{s}` (expected simple, moderate or complex)"
            ))),
        }
    }

    /// Number of obstacles.
    pub fn n_obstacles(self) -> usize {
        match self {
            Density::Simple => 5,
            Density::Moderate => 10,
            Density::Complex => 15,
        }
    }

    /// The obstacle-area band `[lo, hi)`.
    pub fn band(self) -> (f64, f64) {
        match self {
            Density::Simple => (0.0, 0.30),
            Density::Moderate => (0.30, 0.50),
            Density::Complex => (0.50, 1.0),
        }
    }

    fn code(self) -> u64 {
        match self {
            Density::Simple => 1,
            Density::Moderate => 2,
            Density::Complex => 3,
        }
    }
}

/// Random placements of one draw's obstacles tried before the start clearance is declared
/// impossible (the default study needs a few dozen at most).
const MAX_PLACEMENTS: usize = 100_000;

/// Targets keep this distance from the map's border (m).
const TARGET_MARGIN_M: f64 = 50.0;

/// One obstacle type of the generator: a polygon centred near the origin (metres) and the
/// relative weight with which it is drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleType {
    /// Vertices (at least 3), in order.
    pub vertices: Vec<[f64; 2]>,
    /// Relative probability of this type (positive).
    #[serde(default = "unit_weight")]
    pub weight: f64,
}

fn unit_weight() -> f64 {
    1.0
}

/// Generator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorConfig {
    /// The map.
    pub world: WorldSpec,
    /// Fixed start.
    pub start: Start,
    /// Targets per environment.
    pub n_targets: usize,
    /// Minimum distance of the first target from the start (m).
    pub min_target_distance_m: f64,
    /// Draws tried before giving up.
    pub max_attempts: usize,
    /// The obstacle family (`[[generator.obstacle_types]]`); default: the three shapes of
    /// [`obstacle_types`], equally likely.
    pub obstacle_types: Vec<ObstacleType>,
    /// Least distance of every obstacle from the start (m); default `r_f`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_clearance_m: Option<f64>,
    /// Least distance of every target from every obstacle (m); default `r_f`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_clearance_m: Option<f64>,
    /// Clearance of the route that must join start and targets (m); default `r_f / 2`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub route_clearance_m: Option<f64>,
    /// `obstacle` (default): each obstacle's type is drawn on its own; `environment`: one type
    /// drawn per environment for all its obstacles (the paper's "in each simulation, the
    /// obstacle type", read literally; docs/reproduction.md).
    #[serde(skip_serializing_if = "crate::params::is_default")]
    pub type_per: TypePer,
    /// Redraw until the obstacle area falls in the density's band (default). `false`: keep
    /// the first draw whatever its area (the paper's "the obstacle area was not consistent
    /// ... because ... they overlap", read literally).
    #[serde(skip_serializing_if = "is_true")]
    pub area_band: bool,
}

/// How obstacle types are drawn (`[generator] type_per`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TypePer {
    /// Each obstacle's type on its own.
    #[default]
    Obstacle,
    /// One type for all the obstacles of an environment.
    Environment,
}

fn is_true(b: &bool) -> bool {
    *b
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            world: WorldSpec::default(),
            start: Start {
                x: 100.0,
                y: 100.0,
                heading_deg: 45.0,
                speed_mps: 6.5,
            },
            n_targets: 1,
            min_target_distance_m: 500.0,
            max_attempts: 2000,
            obstacle_types: obstacle_types()
                .into_iter()
                .map(|vertices| ObstacleType {
                    vertices,
                    weight: 1.0,
                })
                .collect(),
            start_clearance_m: None,
            target_clearance_m: None,
            route_clearance_m: None,
            type_per: TypePer::Obstacle,
            area_band: true,
        }
    }
}

impl GeneratorConfig {
    /// Checks every setting: the world (as a scenario's is checked), room for the targets'
    /// 50 m margin, the start on the map, the counts, clearances and the obstacle family.
    pub fn validate(&self) -> Result<(), SimError> {
        let err = |m: String| Err(SimError::Params(format!("generator: {m}")));
        self.world
            .validate()
            .map_err(|e| SimError::Params(format!("generator: {e}")))?;
        let (w, h) = (self.world.width_m, self.world.height_m);
        if w <= 2.0 * TARGET_MARGIN_M || h <= 2.0 * TARGET_MARGIN_M {
            return err(format!(
                "world {w} x {h} m is too small: targets keep {TARGET_MARGIN_M} m from the border, so both sides must exceed {} m",
                2.0 * TARGET_MARGIN_M
            ));
        }
        let st = &self.start;
        for (n, v) in [
            ("start.x", st.x),
            ("start.y", st.y),
            ("start.heading_deg", st.heading_deg),
            ("start.speed_mps", st.speed_mps),
        ] {
            if !v.is_finite() {
                return err(format!("{n} must be a finite number, got {v}"));
            }
        }
        if st.x < 0.0 || st.y < 0.0 || st.x >= w || st.y >= h {
            return err(format!(
                "start ({}, {}) is off the map [0, {w}) x [0, {h})",
                st.x, st.y
            ));
        }
        if self.n_targets == 0 {
            return err("n_targets must be at least 1".into());
        }
        if self.max_attempts == 0 {
            return err("max_attempts must be at least 1".into());
        }
        if !self.min_target_distance_m.is_finite() || self.min_target_distance_m < 0.0 {
            return err(format!(
                "min_target_distance_m must be a non-negative number, got {}",
                self.min_target_distance_m
            ));
        }
        for (name, v) in [
            ("start_clearance_m", self.start_clearance_m),
            ("target_clearance_m", self.target_clearance_m),
            ("route_clearance_m", self.route_clearance_m),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return err(format!("{name} must be a non-negative number, got {v}"));
            }
        }
        if self.obstacle_types.is_empty() {
            return err("obstacle_types must hold at least one type".into());
        }
        for (i, t) in self.obstacle_types.iter().enumerate() {
            if !(t.weight.is_finite() && t.weight > 0.0) {
                return err(format!(
                    "obstacle_types[{i}]: weight must be a positive number, got {}",
                    t.weight
                ));
            }
            crate::scenario::validate_polygon(
                &format!("generator: obstacle_types[{i}]"),
                &t.vertices,
            )?;
        }
        Ok(())
    }

    /// Index of the next obstacle type. With equal weights this is the uniform draw the
    /// default study has always made (so its environments do not change).
    fn draw_type(&self, rng: &mut ChaCha8Rng) -> usize {
        let types = &self.obstacle_types;
        if types.iter().all(|t| t.weight == types[0].weight) {
            return rng.random_range(0..types.len());
        }
        let total: f64 = types.iter().map(|t| t.weight).sum();
        let mut u = rng.random_range(0.0..total);
        for (k, t) in types.iter().enumerate() {
            if u < t.weight {
                return k;
            }
            u -= t.weight;
        }
        types.len() - 1
    }
}

/// The three obstacle shapes, centred near the origin (metres).
pub fn obstacle_types() -> [Vec<[f64; 2]>; 3] {
    let rect = vec![
        [-500.0, -300.0],
        [500.0, -300.0],
        [500.0, 300.0],
        [-500.0, 300.0],
    ];
    let convex = vec![
        [-480.0, -120.0],
        [-250.0, -420.0],
        [180.0, -430.0],
        [470.0, -150.0],
        [420.0, 260.0],
        [60.0, 450.0],
        [-380.0, 300.0],
    ];
    // C opening towards +x.
    let c = vec![
        [-500.0, -450.0],
        [500.0, -450.0],
        [500.0, -200.0],
        [-250.0, -200.0],
        [-250.0, 200.0],
        [500.0, 200.0],
        [500.0, 450.0],
        [-500.0, 450.0],
    ];
    [rect, convex, c]
}

/// The seed of environment `index` of `density` in a study with `master` seed: SplitMix64
/// over the three, so neighbouring indices give unrelated streams.
pub fn env_seed(master: u64, density: Density, index: u64) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    mix(mix(mix(master) ^ density.code()) ^ index)
}

fn place(shape: &[[f64; 2]], cx: f64, cy: f64, quarter_turns: u32) -> Vec<[f64; 2]> {
    shape
        .iter()
        .map(|&[x, y]| {
            let (x, y) = match quarter_turns % 4 {
                0 => (x, y),
                1 => (-y, x),
                2 => (-x, -y),
                _ => (y, -x),
            };
            [cx + x, cy + y]
        })
        .collect()
}

fn polygon_distance(p: [f64; 2], v: &[[f64; 2]]) -> f64 {
    if crate::scenario::point_in_polygon(p, v) {
        return 0.0;
    }
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t =
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            ((a[0] + t * dx - p[0]).powi(2) + (a[1] + t * dy - p[1]).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// A generated environment: the scenario and its rasterized world.
pub struct Generated {
    /// The scenario (JSON-serializable).
    pub scenario: Scenario,
    /// Its grid.
    pub world: World,
    /// Draws rejected before this one.
    pub attempts: usize,
}

/// Generates environment `seed` of `density`.
///
/// ```no_run
/// use fuzzypilot_sim::{generate, Density, GeneratorConfig, UavParams};
/// let g = generate(Density::Moderate, 7, &GeneratorConfig::default(), &UavParams::default()).unwrap();
/// let (lo, hi) = Density::Moderate.band();
/// assert!(g.world.obstacle_area_frac >= lo && g.world.obstacle_area_frac < hi);
/// ```
pub fn generate(
    density: Density,
    seed: u64,
    cfg: &GeneratorConfig,
    uav: &UavParams,
) -> Result<Generated, SimError> {
    uav.validate()?;
    cfg.validate()?;
    uav.check_world("generator: ", cfg.world.cell_m, cfg.start.speed_mps)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start_clearance = cfg.start_clearance_m.unwrap_or(uav.r_f);
    let target_clearance = cfg.target_clearance_m.unwrap_or(uav.r_f);
    let route_clearance = cfg.route_clearance_m.unwrap_or(0.5 * uav.r_f);
    let (w, h) = (cfg.world.width_m, cfg.world.height_m);
    let start = [cfg.start.x, cfg.start.y];
    let margin = 300.0f64.min(0.25 * w.min(h));
    let (lo, hi) = density.band();
    // The grid of the draw kept, allocated before the draws' own buffers: allocated after
    // them, it came from fresh pages for every environment (a page fault every 4 kB).
    let (gw, gh) = cfg.world.cells();
    let mut grid = Some(BitGrid::new(gw, gh));
    for attempt in 0..cfg.max_attempts {
        let mut obstacles = Vec::with_capacity(density.n_obstacles());
        let mut placements = 0usize;
        let one_type = (cfg.type_per == TypePer::Environment).then(|| cfg.draw_type(&mut rng));
        while obstacles.len() < density.n_obstacles() {
            placements += 1;
            if placements > MAX_PLACEMENTS {
                return Err(SimError::Generator(format!(
                    "no placement of an obstacle keeps start_clearance_m = {start_clearance} from the start within {MAX_PLACEMENTS} tries (seed {seed})"
                )));
            }
            let k = match one_type {
                Some(k) => k,
                None => cfg.draw_type(&mut rng),
            };
            let cx = rng.random_range(margin..w - margin);
            let cy = rng.random_range(margin..h - margin);
            let turns = rng.random_range(0..4u32);
            let v = place(&cfg.obstacle_types[k].vertices, cx, cy, turns);
            if polygon_distance(start, &v) >= start_clearance {
                obstacles.push(Obstacle { vertices: v });
            }
        }
        // The obstacles' runs of cells decide a draw, by its area and then by its targets'
        // reachability: the grid and the sensor's structures are built for the one kept.
        let spans =
            World::obstacle_spans(cfg.world, obstacles.iter().map(|o| o.vertices.as_slice()));
        let oa = World::area_frac(cfg.world, &spans);
        if cfg.area_band && (oa < lo || oa >= hi) {
            continue;
        }
        let reach = Reachability::on_spans(
            &spans,
            &cfg.world,
            Point::new(start[0], start[1]),
            route_clearance,
        );
        let mut targets = Vec::new();
        let mut prev = start;
        for _ in 0..50 * cfg.n_targets {
            if targets.len() == cfg.n_targets {
                break;
            }
            let t = [
                rng.random_range(TARGET_MARGIN_M..w - TARGET_MARGIN_M),
                rng.random_range(TARGET_MARGIN_M..h - TARGET_MARGIN_M),
            ];
            let far = ((t[0] - prev[0]).powi(2) + (t[1] - prev[1]).powi(2)).sqrt()
                >= cfg.min_target_distance_m;
            if !far
                || obstacles
                    .iter()
                    .any(|o| polygon_distance(t, &o.vertices) < target_clearance)
            {
                continue;
            }
            if !reach.reachable(Point::new(t[0], t[1])) {
                continue;
            }
            targets.push(Target::at(t[0], t[1]));
            prev = t;
        }
        if targets.len() < cfg.n_targets {
            continue;
        }
        let mut occ = grid.take().unwrap_or_else(|| BitGrid::new(gw, gh));
        World::draw_occupancy(&spans, &mut occ);
        let world = World::from_spans(cfg.world, occ, &spans, oa);
        let scenario = Scenario {
            world: cfg.world,
            obstacles,
            moving: vec![],
            start: cfg.start,
            targets,
            retask: vec![],
            uav: *uav,
        };
        scenario.validate()?;
        return Ok(Generated {
            scenario,
            world,
            attempts: attempt,
        });
    }
    Err(SimError::Generator(format!(
        "no {} environment within {} attempts (seed {seed})",
        density.as_str(),
        cfg.max_attempts
    )))
}

//! The stages of one flight (see [`crate::fly`]): the mission judge (targets, retasking,
//! progress, time), the sensing stage (what the vehicle senses and remembers) and the
//! metrics. Each stage owns its state, so the loop in `flight.rs` reads as the sequence
//! judge, sense, decide, act, record.

use crate::dynamics::State;
use crate::flight::{FlightConfig, Outcome};
use crate::grid::World;
use crate::logodds::MemoryConfig;
use crate::math::Point;
use crate::moving::Threats;
#[cfg(doc)]
use crate::planner::Planner;
use crate::planner::SensorNeeds;
use crate::scenario::{Retask, Scenario, Target};
use crate::sensor::{Aim, MemoryMap, Nearest, Quiet, SensePass, sense_aimed};
use crate::uncertainty::NoiseState;

/// The mission: the active target list, retasking, and the progress and time rules. It owns
/// its lists (a few targets), so that a flight can own its scenario or borrow it.
pub(crate) struct Mission {
    targets: Vec<Target>,
    retask: Vec<Retask>,
    /// Index of the next retask.
    next: usize,
    /// Index of the current target.
    pub idx: usize,
    /// The current target, `targets[idx]`, kept beside the list: reading the list on the heap
    /// was a cache miss per step in a learning batch of many flights.
    current: Target,
    best: f64,
    last_progress: f64,
    limit: f64,
    cfg: FlightConfig,
}

impl Mission {
    pub fn new(s: &Scenario, cfg: &FlightConfig) -> Mission {
        Mission {
            targets: s.targets.clone(),
            retask: s.retask.clone(),
            next: 0,
            idx: 0,
            // A scenario has a target (`Scenario::validate`); NaN would steer nowhere.
            current: s
                .targets
                .first()
                .copied()
                .unwrap_or(Target::at(f64::NAN, f64::NAN)),
            best: f64::INFINITY,
            last_progress: 0.0,
            limit: cfg.time_limit(s),
            cfg: *cfg,
        }
    }

    fn restart_progress(&mut self, t: f64) {
        self.best = f64::INFINITY;
        self.last_progress = t;
    }

    /// The target to steer for at time `t` from `pos`, or how the flight ends: the last target
    /// reached, no progress for the stuck window, or the time limit.
    pub fn judge(&mut self, t: f64, pos: Point) -> Result<Point, Outcome> {
        loop {
            while self.next < self.retask.len() && self.retask[self.next].t_s <= t {
                self.targets = self.retask[self.next].targets.clone();
                self.next += 1;
                self.idx = 0;
                self.current = self.targets[0];
                self.restart_progress(t);
            }
            let target = self.current.position(t);
            let d = (target - pos).norm();
            if d <= self.cfg.target_radius_m {
                self.idx += 1;
                self.restart_progress(t);
                if self.idx == self.targets.len() {
                    return Err(Outcome::Reached);
                }
                self.current = self.targets[self.idx];
                continue;
            }
            if d < self.best - self.cfg.progress_m || self.best.is_infinite() {
                self.best = d;
                self.last_progress = t;
            } else if t - self.last_progress > self.cfg.stuck_window_s {
                return Err(Outcome::Stuck);
            }
            if t >= self.limit {
                return Err(Outcome::Timeout);
            }
            return Ok(target);
        }
    }
}

/// How the sensor reaches the vehicle's memory.
enum SensorPath {
    /// The exact sensor over a static world, skipped while no obstacle can be in range:
    /// `budget` metres may be flown before the next pass, `travelled` have been.
    Exact { budget: f64, travelled: f64 },
    /// Reports: a noisy sensor or position estimate, or moving obstacles. Every update is a
    /// list of points (the static cells in view, then the moving obstacles' cells), through
    /// the noise models when there are any, from which the memory updates. Without noise the
    /// static scan keeps the exact sensor's skip budget (false detections defeat skipping).
    Reports {
        seen: Vec<Point>,
        budget: f64,
        travelled: f64,
    },
}

/// The sensing stage: one pass of the sensor over the world, what the vehicle remembers, and
/// the nearest remembered obstacle in view.
pub(crate) struct Sensing {
    pass: SensePass,
    needs: SensorNeeds,
    /// Sensing may be skipped while no obstacle is within r_s (plus r_f/2 for redefined cells).
    margin: f64,
    path: SensorPath,
    /// What the vehicle remembers (empty for planners that read no memory).
    pub memory: MemoryMap,
    /// Boundary cells in view this step (filled only for planners that ask).
    pub visible: Vec<Point>,
    scratch: Vec<u32>,
    /// Smallest true clearance seen (m), capped at r_s.
    pub min_clear: f64,
    /// The control step (s), for the memory's clock.
    dt: f64,
    /// Did this step's `sense` update the sensor (a pass made, a report received, or a pass
    /// skipped that would have found nothing new)?
    pub updated: bool,
    /// The poses from which the last pass's findings stand (exact path, planners that read
    /// no visible list): a pass from one of them is skipped.
    quiet: Option<Quiet>,
    /// The memory cell of the last nearest answer, which starts the next query.
    hint: Option<u32>,
    /// No static obstacle, nor the outside of the map, lies within this distance of the last
    /// pass's position (its lower bound, less rounding room): while the path flown since is
    /// shorter, the vehicle cannot be in one, and the step's collision check reads no grid.
    free_radius: f64,
    /// The last heading's aim (see [`Sensing::aim`]).
    aim: Aim,
}

impl Sensing {
    /// The stage for a flight of `s`; `noise` (the flight's uncertainty models) makes the
    /// sensor noisy when it perturbs the sensor or the position estimate (wind alone does not).
    pub fn new(
        s: &Scenario,
        world: &World,
        needs: SensorNeeds,
        noise: Option<&NoiseState>,
        memory: &MemoryConfig,
    ) -> Sensing {
        let p = s.uav;
        let reports = !s.moving.is_empty()
            || noise.is_some_and(|n| n.u.sensor_noise.is_some() || n.u.position_noise.is_some());
        Sensing {
            pass: SensePass {
                r_s: p.r_s,
                r_f: p.r_f,
                fov_half: p.fov_half_deg.to_radians(),
                learn: needs.memory,
                clearance_below: f64::INFINITY,
                visible_below: f64::INFINITY,
            },
            needs,
            margin: if needs.memory {
                memory.redefinition.reach(p.r_f, world.spec.cell_m)
            } else {
                0.0
            },
            path: if reports {
                SensorPath::Reports {
                    seen: Vec::new(),
                    budget: 0.0,
                    travelled: 0.0,
                }
            } else {
                SensorPath::Exact {
                    budget: 0.0,
                    travelled: 0.0,
                }
            },
            memory: if needs.memory {
                match reports {
                    true => MemoryMap::with_model(world, memory),
                    false => MemoryMap::new(world).with_redefinition(memory.redefinition),
                }
            } else {
                MemoryMap::empty()
            },
            visible: Vec::new(),
            scratch: Vec::new(),
            min_clear: p.r_s,
            dt: p.dt,
            updated: false,
            quiet: None,
            hint: None,
            free_radius: 0.0,
            aim: Aim::new(f64::NAN, p.fov_half_deg.to_radians().cos()),
        }
    }

    /// Where the sensor looks along `heading`, with the heading's cosine and sine (computed
    /// once for the step's pass, nearest-cell query and motion).
    pub(crate) fn aim(&mut self, heading: f64) -> Aim {
        if self.aim.heading.to_bits() != heading.to_bits() {
            self.aim = Aim::new(heading, self.aim.cos_fov);
        }
        self.aim
    }

    /// Room below a pass's lower bound (m): rounding in the bound and in the path's sum.
    const FREE_ROOM: f64 = 1e-6;

    /// How near an obstacle must come before a pass on the exact path could find anything
    /// the flight uses: the whole range for a memory that learns, and for a planner that
    /// reads no visible list (its quiet box does the rest). A planner that reads the visible
    /// list only within `visible_below` (the APF's `rho0`) uses a pass only for a cell
    /// within that, or one nearer than the least clearance so far, which would lower it:
    /// while every obstacle is farther, a pass would list nothing and change nothing, and is
    /// skipped as one beyond the range is. The margin covers the clearance's rounding (a
    /// pass takes cells up to `1e-12` above it).
    fn skip_radius(pass: &SensePass, needs: &SensorNeeds, min_clear: f64) -> f64 {
        if needs.memory || !needs.visible {
            return pass.r_s;
        }
        pass.visible_below
            .max(min_clear * (1.0 + 1e-9))
            .min(pass.r_s)
    }

    /// Lists in `visible` only the cells nearer than `r` (m) on the exact path (see
    /// [`SensePass::visible_below`], [`Planner::visible_within`]); an `r` that is NaN or
    /// negative lists none.
    pub fn visible_within(&mut self, r: f64) {
        // `sqrt_lt(d2, r)` squares `r`: a negative radius would list the cells within |r|.
        self.pass.visible_below = if r >= 0.0 { r } else { 0.0 };
    }

    /// Is the vehicle surely clear of every static obstacle now (see `free_radius`)?
    pub fn surely_free(&self) -> bool {
        match &self.path {
            SensorPath::Exact { travelled, .. } | SensorPath::Reports { travelled, .. } => {
                *travelled < self.free_radius
            }
        }
    }

    /// Senses from the true `state` at step `steps` and returns the nearest remembered
    /// obstacle in view of the `believed` position (None when the planner keeps no memory,
    /// nothing is in range, or this step has no sensor update).
    pub fn sense(
        &mut self,
        world: &World,
        state: &State,
        believed: Point,
        steps: u64,
        noise: Option<&mut NoiseState>,
        threats: &Threats,
    ) -> Option<Nearest> {
        let pass = self.pass_now();
        // The motion of this step needs it too (`Flight::act`).
        let aim = self.aim(state.heading);
        if let SensorPath::Exact { budget, travelled } = &mut self.path {
            self.updated = *travelled >= *budget;
            if !self.updated {
                self.visible.clear();
                return None;
            }
            if self
                .quiet
                .is_some_and(|q| q.holds(state.pos, state.heading))
            {
                return self.nearest(world, state.pos, state.heading);
            }
            let vis = self.needs.visible.then_some(&mut self.visible);
            let mem = self.needs.memory.then_some(&mut self.memory);
            let s = sense_aimed(world, mem, state.pos, &aim, pass, vis, &mut self.scratch);
            if let Some(c) = s.clearance {
                self.min_clear = self.min_clear.min(c);
            }
            self.free_radius = s.lower_bound - Sensing::FREE_ROOM;
            let reads = Sensing::skip_radius(&self.pass, &self.needs, self.min_clear);
            let far = s.lower_bound - reads - self.margin;
            *budget = far.max(0.0);
            *travelled = 0.0;
            // A pass is skipped only where it could not have started the skip above either
            // (the bound on the nearest obstacle grows at most by the move, so the box ends
            // at `-far`): a vehicle leaving the obstacles behind passes again, and skips on
            // that pass's budget.
            self.quiet = match self.needs.visible {
                false => Quiet::new(
                    state.pos,
                    state.heading,
                    &s.bounds,
                    pass.r_s,
                    self.min_clear,
                    -far,
                ),
                true => None,
            };
            return self.nearest(world, state.pos, state.heading);
        }
        self.updated = noise
            .as_deref()
            .is_none_or(|n| steps.is_multiple_of(n.sense_every));
        if self.updated {
            self.report(world, state, believed, steps, noise, threats);
        }
        self.nearest(world, believed, state.heading)
    }

    /// One update of the reports path: scan, report, remember.
    fn report(
        &mut self,
        world: &World,
        state: &State,
        believed: Point,
        steps: u64,
        noise: Option<&mut NoiseState>,
        threats: &Threats,
    ) {
        let pass = self.pass_now();
        let aim = self.aim(state.heading);
        let SensorPath::Reports {
            seen,
            budget,
            travelled,
        } = &mut self.path
        else {
            unreachable!("report runs on the reports path")
        };
        if noise.is_some() || *travelled >= *budget {
            // Every cell in view: noise may move a reported cell nearer than the planner's
            // radius (`visible_below` applies to true distances, on the exact path only).
            let quiet = SensePass {
                learn: false,
                visible_below: f64::INFINITY,
                ..pass
            };
            let s = sense_aimed(
                world,
                None,
                state.pos,
                &aim,
                quiet,
                Some(seen),
                &mut self.scratch,
            );
            if let Some(c) = s.clearance {
                self.min_clear = self.min_clear.min(c);
            }
            *budget = (s.lower_bound - pass.r_s).max(0.0);
            *travelled = 0.0;
            self.free_radius = s.lower_bound - Sensing::FREE_ROOM;
        } else {
            // Nothing static is within range until the budget is spent.
            seen.clear();
        }
        threats.cells_in_view(state.pos, state.heading, pass.r_s, pass.fov_half, seen);
        let mut reported = std::mem::take(&mut self.visible);
        match noise {
            Some(n) => n.report(
                seen,
                state.pos,
                believed,
                state.heading,
                pass.r_s,
                pass.fov_half,
                world.spec.cell_m,
                &mut reported,
            ),
            // Exact reports are what was seen: hand the list over (the scan clears its
            // buffer before it refills it).
            None => std::mem::swap(&mut reported, seen),
        }
        if self.needs.memory {
            let t = steps as f64 * self.dt;
            self.memory
                .update(world, t, &reported, believed, state.heading, pass);
        }
        self.visible = reported;
        if !self.needs.visible {
            self.visible.clear();
        }
    }

    /// The pass of this step: the flight's options, wanting the clearance only below the
    /// least one seen so far.
    fn pass_now(&self) -> SensePass {
        SensePass {
            clearance_below: self.min_clear,
            ..self.pass
        }
    }

    fn nearest(&mut self, world: &World, pos: Point, heading: f64) -> Option<Nearest> {
        if !self.needs.memory {
            return None;
        }
        let aim = self.aim(heading);
        // The last step's answer bounds this one's search (the same answer, fewer blocks).
        self.memory
            .nearest_aimed(world, pos, &aim, self.pass.r_s, &mut self.hint)
    }

    /// The vehicle moved `ds` metres (spends the exact sensor's skip budget).
    pub fn moved(&mut self, ds: f64) {
        match &mut self.path {
            SensorPath::Exact { travelled, .. } | SensorPath::Reports { travelled, .. } => {
                *travelled += ds
            }
        }
    }
}

/// The running sums of the paper's metrics.
#[derive(Default)]
pub(crate) struct Metrics {
    pub steps: u64,
    pub distance: f64,
    pub effort_sum: f64,
}

impl Metrics {
    /// Adds one step of length `ds` flown at turn rate `omega`.
    pub fn add(&mut self, ds: f64, omega: f64) {
        self.distance += ds;
        self.effort_sum += omega * omega;
        self.steps += 1;
    }

    /// Control effort C: the mean of ω² over the steps.
    pub fn effort(&self) -> f64 {
        if self.steps > 0 {
            self.effort_sum / self.steps as f64
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::sense;
    use crate::{MemoryConfig, Scenario};

    /// A planner that reads the visible list within 30 m flies straight past a square whose
    /// nearest side it passes at 38 m: every pass the exact sensor skips would have listed
    /// nothing within 30 m and lowered no clearance, and some passes are skipped with the
    /// square within the 50 m range (only a radius below the range allows those).
    #[test]
    fn a_visible_radius_planner_skips_only_passes_that_would_find_nothing() {
        let json = r#"{"world": {"width_m": 400, "height_m": 400},
            "obstacles": [{"vertices": [[190,238],[230,238],[230,278],[190,278]]}],
            "start": {"x": 20, "y": 200}, "targets": [{"x": 380, "y": 200}]}"#;
        let s = Scenario::from_json(json).unwrap();
        let w = World::build(&s);
        let needs = SensorNeeds {
            memory: false,
            visible: true,
        };
        let mut sensing = Sensing::new(&s, &w, needs, None, &MemoryConfig::default());
        sensing.visible_within(30.0);
        let threats = Threats::new(&s);
        // A first approach within 30 m of a corner sets the least clearance below 30 m.
        sensing.min_clear = 20.0;
        let (mut skipped_in_range, mut scratch) = (0, Vec::new());
        for k in 0..700u64 {
            let pos = Point::new(30.0 + 0.5 * k as f64, 200.0);
            let state = State {
                pos,
                heading: 0.0,
                speed: 10.0,
                turn_rate: 0.0,
                accel: 0.0,
            };
            let clear = sensing.min_clear;
            sensing.sense(&w, &state, pos, k, None, &threats);
            if !sensing.updated {
                let mut visible = Vec::new();
                let pass = SensePass {
                    clearance_below: clear,
                    ..sensing.pass
                };
                let found = sense(&w, None, pos, 0.0, pass, Some(&mut visible), &mut scratch);
                assert!(
                    visible.is_empty(),
                    "step {k}: a skipped pass lists {visible:?}"
                );
                assert!(found.clearance.is_none(), "step {k}: {:?}", found.clearance);
                if w.nearest_obstacle(pos, 50.0).is_some() {
                    skipped_in_range += 1;
                }
            }
            sensing.moved(0.5);
        }
        assert!(
            skipped_in_range >= 10,
            "{skipped_in_range} skipped in range"
        );
    }
}

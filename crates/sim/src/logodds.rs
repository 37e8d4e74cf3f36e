//! `[memory]`: how the vehicle's memory map believes what its sensor reports.
//!
//! `model = "paper"` (the default) is the paper's append-only memory: a cell once reported is
//! an obstacle for the rest of the flight. `model = "logodds"` keeps a log-odds of occupancy per
//! reported cell, as occupancy grids do (OctoMap's defaults): a report adds
//! `log(p_hit / (1 - p_hit))`, an update that looks at a remembered cell and reports nothing
//! there adds `log(p_miss / (1 - p_miss))`, and the sum is clamped to the log-odds of
//! `[clamp_min, clamp_max]`. A cell is an obstacle while its log-odds is above 0 (p > 0.5).
//! Redefinition runs on the occupied cells: a redefined segment stands while both its ends
//! are occupied, and goes when either is forgotten.
//!
//! With the exact sensor of a static world every remembered cell is reported again on every
//! update that sees it, so nothing is ever missed and the two models give the same flights;
//! log-odds changes flights where the sensor lies (false detections, docs/robustness.md).

// A fast fixed hasher for cell indices: the maps are never iterated, so their order cannot
// reach a result, and SipHash was a tenth of a moving flight.
use rustc_hash::FxHashMap as HashMap;

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// The memory model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MemoryModel {
    /// Append-only (the paper's).
    #[default]
    Paper,
    /// Per-cell log-odds with hits, misses and clamping.
    LogOdds,
}

/// How a newly sensed cell is joined to the memory cells around it (`[memory] redefinition`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Redefinition {
    /// Eq. 10-12 as the study reads them: a newly sensed cell is joined to every *sensed* cell
    /// within `r_f` (and within `r_s` of the vehicle); redefined cells are never joined again.
    #[default]
    Paper,
    /// The paper's "redefine the obstacle and navigate out" read literally: a newly sensed
    /// cell is joined to every memory obstacle cell within `r_f`, redefined ones included, so
    /// redefined segments grow from one another (docs/reproduction.md).
    Chained,
    /// No redefinition: the memory holds what was sensed and nothing more.
    Off,
}

impl Redefinition {
    /// How far a memory cell can lie from the nearest sensed cell (m), for redefinition
    /// distance `r_f` on cells of `cell_m`; sensing may be skipped while every obstacle is
    /// farther than `r_s` plus this. A redefined segment joins two cells at most `r_f` apart,
    /// so its points lie within `r_f / 2` of a sensed end. A chained one may end at a redefined
    /// cell; the bound `D` of its points satisfies `D = (r_f + D) / 2`, that is `r_f`. The
    /// centre of a cell a segment crosses lies within half a diagonal of the segment: one cell
    /// more for a segment, two for a chain (`D = (r_f + D) / 2 + 0.71 cell`).
    pub fn reach(self, r_f: f64, cell_m: f64) -> f64 {
        match self {
            Redefinition::Paper => 0.5 * r_f + cell_m,
            Redefinition::Chained => r_f + 2.0 * cell_m,
            Redefinition::Off => 0.0,
        }
    }
}

/// `[memory]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MemoryConfig {
    /// `paper` or `logodds`.
    pub model: MemoryModel,
    /// Probability of occupancy a report stands for (in (0.5, 1)).
    pub p_hit: f64,
    /// Probability of occupancy an update that reports nothing at a cell stands for (in (0, 0.5)).
    pub p_miss: f64,
    /// The least probability a cell's belief can fall to (in (0, 0.5)).
    pub clamp_min: f64,
    /// The greatest (in (0.5, 1)).
    pub clamp_max: f64,
    /// Forget a sensed cell that no report has confirmed for this long (s), in view or not
    /// (off when absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_s: Option<f64>,
    /// How sensed cells are joined into obstacles (`paper`, `chained` or `off`), for every
    /// planner that keeps the memory map (the FLC; the APF with `[apf] memory = true`).
    #[serde(skip_serializing_if = "crate::params::is_default")]
    pub redefinition: Redefinition,
}

impl Default for MemoryConfig {
    fn default() -> Self {
        MemoryConfig {
            model: MemoryModel::Paper,
            p_hit: 0.7,
            p_miss: 0.4,
            clamp_min: 0.12,
            clamp_max: 0.97,
            decay_s: None,
            redefinition: Redefinition::Paper,
        }
    }
}

fn logit(p: f64) -> f64 {
    (p / (1.0 - p)).ln()
}

impl MemoryConfig {
    /// Checks the probabilities; the message names the key.
    ///
    /// ```
    /// use fuzzypilot_sim::MemoryConfig;
    /// let c = MemoryConfig { clamp_min: 0.9, clamp_max: 0.2, ..MemoryConfig::default() };
    /// assert_eq!(c.validate().unwrap_err().to_string(),
    ///     "memory: clamp_min (0.9) must lie in (0, 0.5) and clamp_max (0.2) in (0.5, 1)");
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |m: String| Err(SimError::Params(format!("memory: {m}")));
        let within = |v: f64, lo: f64, hi: f64| v.is_finite() && v > lo && v < hi;
        if !within(self.p_hit, 0.5, 1.0) {
            return bad(format!("p_hit must lie in (0.5, 1), got {}", self.p_hit));
        }
        if !within(self.p_miss, 0.0, 0.5) {
            return bad(format!("p_miss must lie in (0, 0.5), got {}", self.p_miss));
        }
        if !within(self.clamp_min, 0.0, 0.5) || !within(self.clamp_max, 0.5, 1.0) {
            return bad(format!(
                "clamp_min ({}) must lie in (0, 0.5) and clamp_max ({}) in (0.5, 1)",
                self.clamp_min, self.clamp_max
            ));
        }
        if let Some(d) = self.decay_s
            && !(d.is_finite() && d > 0.0)
        {
            return bad(format!("decay_s must be a positive number, got {d}"));
        }
        if self.redefinition == Redefinition::Chained && self.model == MemoryModel::LogOdds {
            // The log-odds memory holds a segment by its two sensed ends; a chained segment
            // may end at a redefined cell, which no report holds.
            return bad("redefinition = \"chained\" needs model = \"paper\"".into());
        }
        Ok(())
    }

    /// The number of updates that report nothing at a cell reported once, after which it is
    /// forgotten: the least `k` with `l_hit + k l_miss <= 0`.
    ///
    /// ```
    /// assert_eq!(fuzzypilot_sim::MemoryConfig::default().misses_to_forget_one_hit(), 3);
    /// ```
    pub fn misses_to_forget_one_hit(&self) -> u32 {
        let w = LogOdds::new(self);
        let (mut l, mut k) = (w.hit(0.0), 0);
        while l > 0.0 {
            l = w.miss(l);
            k += 1;
        }
        k
    }
}

/// The update arithmetic of one model's parameters, for any memory that keeps log-odds (the
/// FLC's memory map, the local maps of VFH+ and TangentBug).
#[derive(Debug, Clone, Copy)]
pub struct LogOdds {
    hit: f64,
    miss: f64,
    lo: f64,
    hi: f64,
}

impl LogOdds {
    /// The arithmetic of `c`'s probabilities.
    pub fn new(c: &MemoryConfig) -> LogOdds {
        LogOdds {
            hit: logit(c.p_hit),
            miss: logit(c.p_miss),
            lo: logit(c.clamp_min),
            hi: logit(c.clamp_max),
        }
    }

    /// The belief after a report.
    pub fn hit(&self, l: f64) -> f64 {
        (l + self.hit).clamp(self.lo, self.hi)
    }

    /// The belief after an update that saw the cell and reported nothing there.
    pub fn miss(&self, l: f64) -> f64 {
        (l + self.miss).clamp(self.lo, self.hi)
    }
}

/// What the log-odds memory knows of one reported cell.
#[derive(Debug, Clone, Copy, Default)]
struct CellBelief {
    /// Its log-odds of occupancy.
    l: f64,
    /// The update that last reported it.
    seen: u64,
    /// When (s).
    last_t: f64,
}

/// What the log-odds memory keeps beside the cells: each reported cell's belief, how many
/// things hold each memory cell (its own report, and each redefined segment through it), and
/// the segments with their ends.
#[derive(Debug, Clone)]
pub(crate) struct Belief {
    w: LogOdds,
    cells: HashMap<u32, CellBelief>,
    /// The updates so far (the current one's number).
    update: u64,
    /// With a decay time: the reports in time order.
    decay_s: Option<f64>,
    reports: std::collections::VecDeque<(f64, u32)>,
    holds: HashMap<u32, u32>,
    segments: Vec<Option<Vec<u32>>>,
    ends: HashMap<u32, Vec<usize>>,
}

impl Belief {
    pub(crate) fn new(c: &MemoryConfig) -> Belief {
        Belief {
            w: LogOdds::new(c),
            cells: HashMap::default(),
            update: 0,
            decay_s: c.decay_s,
            reports: std::collections::VecDeque::new(),
            holds: HashMap::default(),
            segments: Vec::new(),
            ends: HashMap::default(),
        }
    }

    /// A new sensor update begins; returns its number.
    pub(crate) fn begin_update(&mut self) -> u64 {
        self.update += 1;
        self.update
    }

    /// A report of `c` at time `t` in the current update; returns the cell's log-odds.
    pub(crate) fn hit(&mut self, c: u32, t: f64) -> f64 {
        let e = self.cells.entry(c).or_default();
        e.l = self.w.hit(e.l);
        e.seen = self.update;
        e.last_t = t;
        if self.decay_s.is_some() {
            self.reports.push_back((t, c));
        }
        e.l
    }

    /// Was `c` reported in the current update?
    pub(crate) fn reported_now(&self, c: u32) -> bool {
        self.cells.get(&c).is_some_and(|e| e.seen == self.update)
    }

    /// An update that looked at `c` and reported nothing there; returns its log-odds.
    pub(crate) fn miss(&mut self, c: u32) -> f64 {
        let e = self.cells.entry(c).or_default();
        e.l = self.w.miss(e.l);
        e.l
    }

    /// The cells whose last report is older than the decay time at `t`, oldest first (their
    /// beliefs reset to unknown).
    pub(crate) fn expired(&mut self, t: f64) -> Vec<u32> {
        let Some(decay) = self.decay_s else {
            return Vec::new();
        };
        let mut out = Vec::new();
        while let Some(&(t0, c)) = self.reports.front() {
            if t - t0 <= decay {
                break;
            }
            self.reports.pop_front();
            if self.cells.get(&c).is_some_and(|e| e.last_t == t0) {
                self.cells.remove(&c);
                out.push(c);
            }
        }
        out
    }

    /// A sensed cell now holds itself.
    pub(crate) fn hold(&mut self, c: u32) {
        *self.holds.entry(c).or_default() += 1;
    }

    /// A redefined segment between `a` and `b` through `cells` holds each of them.
    pub(crate) fn add_segment(&mut self, a: u32, b: u32, cells: Vec<u32>) {
        for &c in &cells {
            self.hold(c);
        }
        let id = self.segments.len();
        self.segments.push(Some(cells));
        self.ends.entry(a).or_default().push(id);
        self.ends.entry(b).or_default().push(id);
    }

    /// Sensed cell `c` is forgotten: it and the segments ending at it let go of their cells.
    /// Returns the cells that nothing holds any more (to leave the memory).
    pub(crate) fn release(&mut self, c: u32) -> Vec<u32> {
        let mut gone = Vec::new();
        let mut drop = |holds: &mut HashMap<u32, u32>, x: u32| {
            if let Some(h) = holds.get_mut(&x) {
                *h -= 1;
                if *h == 0 {
                    holds.remove(&x);
                    gone.push(x);
                }
            }
        };
        drop(&mut self.holds, c);
        for id in self.ends.remove(&c).unwrap_or_default() {
            if let Some(cells) = self.segments[id].take() {
                for x in cells {
                    drop(&mut self.holds, x);
                }
            }
        }
        gone
    }
}

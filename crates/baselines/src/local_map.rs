//! A reactive planner's own memory of what its sensor saw: the boundary points in view, kept on
//! a grid of the planner's own cell size with a certainty count per cell (VFH's histogram grid;
//! TangentBug's record of the boundary it follows). It is filled only from
//! `Observation::visible`, never from the true world. With `[memory] model = "logodds"` a
//! cell also keeps a log-odds of occupancy: a sensor update that looks at it and does not
//! report it is a miss, and a cell whose log-odds falls to 0 is forgotten (its count too), as
//! in the FLC's memory map.

use std::cell::RefCell;

use fuzzypilot_sim::math::{Point, Vec2, floor};
use fuzzypilot_sim::{BitGrid, LogOdds, MemoryConfig, MemoryModel, WorldSpec};

/// Cells per bucket side: queries visit the buckets that overlap their disc.
const BUCKET: usize = 8;

/// Sensed points on a grid of `cell_m`, with a saturating count per cell.
#[derive(Debug, Clone)]
pub(crate) struct PointMemory {
    cell_m: f64,
    w: usize,
    h: usize,
    count: Vec<u8>,
    bw: usize,
    bh: usize,
    buckets: Vec<Vec<(u32, Point)>>,
    /// One bit per bucket that holds a cell: a query's disc spans a hundred or more buckets,
    /// most of them empty, and visits only these.
    filled: BitGrid,
    scratch: Vec<u32>,
    /// The log-odds model and each cell's belief (None: counts only, the default).
    belief: Option<(LogOdds, Vec<f32>)>,
}

/// What the sensor looked at in an update: the vehicle's position and heading, the range and
/// the half field of view (radians).
#[derive(Debug, Clone, Copy)]
pub(crate) struct View {
    pub pos: Point,
    pub heading: f64,
    pub r_s: f64,
    pub fov_half: f64,
}

/// The view of an observation whose sensor updated (None otherwise).
pub(crate) fn view(obs: &fuzzypilot_sim::Observation<'_>) -> Option<View> {
    obs.sensed.then(|| View {
        pos: obs.state.pos,
        heading: obs.state.heading,
        r_s: obs.params.r_s,
        fov_half: obs.params.fov_half_deg.to_radians(),
    })
}

impl PointMemory {
    /// An empty memory; it takes the map's size at the first observation.
    pub(crate) fn new(cell_m: f64) -> Self {
        PointMemory {
            cell_m,
            w: 0,
            h: 0,
            count: Vec::new(),
            bw: 0,
            bh: 0,
            buckets: Vec::new(),
            filled: BitGrid::new(0, 0),
            scratch: Vec::new(),
            belief: None,
        }
    }

    /// An empty memory with the model of `[memory]`.
    pub(crate) fn with_model(cell_m: f64, m: &MemoryConfig) -> Self {
        let mut p = PointMemory::new(cell_m);
        if m.model == MemoryModel::LogOdds {
            p.belief = Some((LogOdds::new(m), Vec::new()));
        }
        p
    }

    fn size_to(&mut self, map: &WorldSpec) {
        let w = (map.width_m / self.cell_m).ceil().max(1.0) as usize;
        let h = (map.height_m / self.cell_m).ceil().max(1.0) as usize;
        if (w, h) != (self.w, self.h) {
            self.w = w;
            self.h = h;
            self.bw = w.div_ceil(BUCKET);
            self.bh = h.div_ceil(BUCKET);
            let spare = take_spare(w, h);
            let (count, buckets, belief) = match spare {
                Some(t) => (t.count, t.buckets, t.belief),
                None => (
                    vec![0; w * h],
                    vec![Vec::new(); self.bw * self.bh],
                    Vec::new(),
                ),
            };
            self.count = count;
            self.buckets = buckets;
            self.filled = BitGrid::new(self.bw, self.bh);
            if let Some((_, l)) = self.belief.as_mut() {
                *l = if belief.len() == w * h {
                    belief
                } else {
                    vec![0.0; w * h]
                };
            }
        }
    }

    /// Adds `inc` (saturating at `cap`) to every distinct cell holding one of `points`.
    pub(crate) fn observe(&mut self, map: &WorldSpec, points: &[Point], inc: u8, cap: u8) {
        if points.is_empty() {
            return;
        }
        self.size_to(map);
        self.scratch.clear();
        // A cell already at the cap is in its bucket and stays as it is: without the log-odds
        // model (which wants every reported cell in `scratch`) it need not be sorted in.
        // TangentBug's cap is 1, so nearly every report after the first is such a cell.
        let (skip_full, full) = (self.belief.is_none(), cap.max(1));
        for p in points {
            let (i, j) = (floor(p.x / self.cell_m), floor(p.y / self.cell_m));
            if i >= 0.0 && j >= 0.0 && (i as usize) < self.w && (j as usize) < self.h {
                let c = j as usize * self.w + i as usize;
                if !(skip_full && self.count[c] == full) {
                    self.scratch.push(c as u32);
                }
            }
        }
        self.scratch.sort_unstable();
        self.scratch.dedup();
        for &c in &self.scratch {
            let v = &mut self.count[c as usize];
            if *v == 0 {
                let (i, j) = (c as usize % self.w, c as usize / self.w);
                let q = Point::new(
                    (i as f64 + 0.5) * self.cell_m,
                    (j as f64 + 0.5) * self.cell_m,
                );
                self.buckets[(j / BUCKET) * self.bw + i / BUCKET].push((c, q));
                self.filled.set(i / BUCKET, j / BUCKET);
            }
            *v = v.saturating_add(inc).min(full);
        }
    }

    /// [`PointMemory::observe`], then, on a step whose sensor updated (`view`), the log-odds
    /// update: each reported cell a hit, each remembered cell in view that no report fell on a
    /// miss; a cell whose belief falls to 0 is forgotten. Without the log-odds model this is
    /// `observe`.
    pub(crate) fn observe_in(
        &mut self,
        map: &WorldSpec,
        points: &[Point],
        inc: u8,
        cap: u8,
        view: Option<View>,
    ) {
        self.observe(map, points, inc, cap);
        let Some(v) = view else { return };
        // Sized first, so that the beliefs are sized with the counts.
        self.size_to(map);
        let Some((w, mut l)) = self.belief.take() else {
            return;
        };
        // `observe` left the distinct reported cells, sorted, in `scratch` (it leaves it
        // untouched when nothing was reported).
        if points.is_empty() {
            self.scratch.clear();
        }
        let hits = std::mem::take(&mut self.scratch);
        for &c in &hits {
            l[c as usize] = w.hit(f64::from(l[c as usize])) as f32;
        }
        let (dir, cos_fov) = (
            Vec2::new(v.heading.cos(), v.heading.sin()),
            v.fov_half.cos(),
        );
        let mut in_view = Vec::new();
        self.for_each_within(v.pos, v.r_s, |q, _| {
            let d = q - v.pos;
            let n = d.norm();
            if n > 0.0 && d.dot(&dir) < cos_fov * n {
                return;
            }
            let (i, j) = ((q.x / self.cell_m) as usize, (q.y / self.cell_m) as usize);
            in_view.push((j * self.w + i) as u32);
        });
        for c in in_view {
            if hits.binary_search(&c).is_ok() {
                continue;
            }
            let b = w.miss(f64::from(l[c as usize]));
            l[c as usize] = b as f32;
            if b <= 0.0 {
                self.forget(c);
                l[c as usize] = 0.0;
            }
        }
        self.scratch = hits;
        self.belief = Some((w, l));
    }

    fn forget(&mut self, c: u32) {
        self.count[c as usize] = 0;
        let (i, j) = (c as usize % self.w, c as usize / self.w);
        let bucket = &mut self.buckets[(j / BUCKET) * self.bw + i / BUCKET];
        bucket.retain(|&(k, _)| k != c);
        if bucket.is_empty() {
            self.filled.unset(i / BUCKET, j / BUCKET);
        }
    }

    /// Calls `f(centre, count)` for every remembered cell whose centre is within `r` of `p`, in
    /// bucket order (deterministic).
    pub(crate) fn for_each_within(&self, p: Point, r: f64, mut f: impl FnMut(Point, u8)) {
        if self.buckets.is_empty() {
            return;
        }
        let bs = BUCKET as f64 * self.cell_m;
        let clamp = |v: f64, n: usize| (floor(v).max(0.0) as usize).min(n - 1);
        let (bi0, bi1) = (
            clamp((p.x - r) / bs, self.bw),
            clamp((p.x + r) / bs, self.bw),
        );
        let (bj0, bj1) = (
            clamp((p.y - r) / bs, self.bh),
            clamp((p.y + r) / bs, self.bh),
        );
        let r2 = r * r;
        // The filled buckets in the order of a double loop over rows, then columns.
        self.filled.for_each_set((bi0, bi1, bj0, bj1), |bi, bj| {
            // Each cell with its centre: a query divided every cell back into coordinates
            // (two integer divisions a cell, most of VFH+'s time).
            for &(c, q) in &self.buckets[bj * self.bw + bi] {
                if (q - p).norm_squared() <= r2 {
                    f(q, self.count[c as usize]);
                }
            }
        });
    }
}

/// The tables of a memory that ended, cleared: its counts, its buckets (each empty, its
/// storage freed) and its beliefs (empty when it had none).
struct Spare {
    w: usize,
    h: usize,
    count: Vec<u8>,
    buckets: Vec<Vec<(u32, Point)>>,
    belief: Vec<f32>,
}

/// Tables kept per thread at most: a thread flies one flight at a time, and the six-planner
/// study flies VFH+ and TangentBug, whose cells may differ, one after the other.
const KEPT: usize = 2;

thread_local! {
    static SPARE: RefCell<Vec<Spare>> = const { RefCell::new(Vec::new()) };
}

/// The cleared tables of a `w` x `h` memory kept on this thread, if any.
fn take_spare(w: usize, h: usize) -> Option<Spare> {
    SPARE
        .try_with(|s| {
            let mut s = s.borrow_mut();
            let k = s.iter().position(|t| (t.w, t.h) == (w, h))?;
            Some(s.swap_remove(k))
        })
        .ok()
        .flatten()
}

/// A memory that ends clears the cells it used and leaves its tables to the next memory of
/// its size on the thread. Allocated afresh for every flight (a count a cell: 3 MB on the
/// study's maps at 2 m, and a bucket table of 1.2 MB), they came from fresh pages for
/// every flight, a page fault each 4 kB (docs/performance.md, sixteenth round). Every cell
/// with a count or a belief is in its bucket, so clearing the buckets' cells clears them all.
impl Drop for PointMemory {
    fn drop(&mut self) {
        if self.count.is_empty() {
            return;
        }
        let mut belief = self
            .belief
            .as_mut()
            .map(|(_, l)| std::mem::take(l))
            .unwrap_or_default();
        let (count, buckets) = (&mut self.count, &mut self.buckets);
        let bw = self.bw;
        self.filled
            .for_each_set((0, bw - 1, 0, self.bh - 1), |bi, bj| {
                let bucket = &mut buckets[bj * bw + bi];
                for &(c, _) in bucket.iter() {
                    count[c as usize] = 0;
                    if let Some(l) = belief.get_mut(c as usize) {
                        *l = 0.0;
                    }
                }
                // Freed, not kept: a thread's buckets would otherwise grow to every flight's.
                *bucket = Vec::new();
            });
        let spare = Spare {
            w: self.w,
            h: self.h,
            count: std::mem::take(count),
            buckets: std::mem::take(buckets),
            belief,
        };
        let _ = SPARE.try_with(|s| {
            let mut s = s.borrow_mut();
            if s.len() < KEPT {
                s.push(spare);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzypilot_sim::Scenario;

    /// A scenario of an empty 100 m wide map, `height_m` high.
    fn empty_scenario(height_m: f64) -> Scenario {
        Scenario::from_json(&format!(
            r#"{{"world": {{"width_m": 100, "height_m": {height_m}}}, "obstacles": [],
                "start": {{"x": 1, "y": 1}}, "targets": [{{"x": 90, "y": 90}}]}}"#
        ))
        .unwrap()
    }

    /// The log-odds memory with its default parameters.
    fn log_odds() -> MemoryConfig {
        MemoryConfig {
            model: MemoryModel::LogOdds,
            ..MemoryConfig::default()
        }
    }

    #[test]
    fn counts_saturate_and_queries_see_only_the_disc() {
        let s = Scenario::from_json(
            r#"{"world": {"width_m": 100, "height_m": 100}, "obstacles": [],
                "start": {"x": 1, "y": 1}, "targets": [{"x": 90, "y": 90}]}"#,
        )
        .unwrap();
        let world = s.world;
        let mut m = PointMemory::new(2.0);
        // Two points in one 2 m cell count once per observation.
        let pts = [
            Point::new(10.2, 10.2),
            Point::new(11.5, 10.9),
            Point::new(60.0, 60.0),
        ];
        for _ in 0..5 {
            m.observe(&world, &pts, 1, 3);
        }
        let mut seen = Vec::new();
        m.for_each_within(Point::new(11.0, 11.0), 5.0, |q, c| seen.push((q, c)));
        assert_eq!(seen, vec![(Point::new(11.0, 11.0), 3)]);
        let mut n = 0;
        m.for_each_within(Point::new(50.0, 50.0), 20.0, |_, _| n += 1);
        assert_eq!(n, 1);
        // Points off the map are dropped.
        m.observe(
            &world,
            &[Point::new(-1.0, 5.0), Point::new(5.0, 100.5)],
            1,
            3,
        );
        let mut all = 0;
        m.for_each_within(Point::new(50.0, 50.0), 200.0, |_, _| all += 1);
        assert_eq!(all, 2);
    }

    /// Counts: each distinct cell of an update gains `inc` up to the cap, and the query lists
    /// cells in bucket order, each bucket's in the order first seen (an update's new cells by
    /// index). Reports of cells already at the cap skip the sort; the answers must not move.
    #[test]
    fn counts_and_order_follow_a_plain_model_with_cells_at_the_cap() {
        use rand::{Rng, SeedableRng};
        let s = empty_scenario(102.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        for (inc, cap) in [(1u8, 1u8), (1, 3), (2, 15), (1, 15)] {
            let mut m = PointMemory::new(2.0);
            let mut count = std::collections::BTreeMap::<u32, u8>::new();
            let mut first: Vec<u32> = Vec::new();
            for _ in 0..60 {
                let pts: Vec<Point> = (0..rng.random_range(0..50))
                    .map(|_| Point::new(rng.random_range(30.0..60.0), rng.random_range(30.0..60.0)))
                    .collect();
                m.observe(&s.world, &pts, inc, cap);
                let mut cells: Vec<u32> = pts
                    .iter()
                    .map(|p| ((p.y / 2.0) as u32) * m.w as u32 + (p.x / 2.0) as u32)
                    .collect();
                cells.sort_unstable();
                cells.dedup();
                for c in cells {
                    let v = count.entry(c).or_insert(0);
                    if *v == 0 {
                        first.push(c);
                    }
                    *v = v.saturating_add(inc).min(cap);
                }
            }
            let bucket = |c: u32| {
                let (i, j) = (c as usize % m.w, c as usize / m.w);
                (j / BUCKET) * m.bw + i / BUCKET
            };
            // Bucket order, then first sight within a bucket (a stable sort keeps it).
            let mut want: Vec<(u32, u8)> = first.iter().map(|&c| (c, count[&c])).collect();
            want.sort_by_key(|&(c, _)| bucket(c));
            let mut got = Vec::new();
            m.for_each_within(Point::new(45.0, 45.0), 100.0, |q, n| {
                let c = (q.y / 2.0) as u32 * m.w as u32 + (q.x / 2.0) as u32;
                got.push((c, n));
            });
            assert_eq!(got, want, "inc {inc}, cap {cap}");
        }
    }

    /// A memory that ends leaves its tables cleared, and the next memory of its size on the
    /// thread takes them: it starts empty, its counts and beliefs from zero, and answers as a
    /// memory made afresh does.
    #[test]
    fn a_memory_that_ends_leaves_cleared_tables_to_the_next() {
        let s = empty_scenario(102.0);
        let cfg = log_odds();
        let view = Some(View {
            pos: Point::new(50.0, 50.0),
            heading: 0.0,
            r_s: 45.0,
            fov_half: std::f64::consts::FRAC_PI_2,
        });
        let pts: Vec<Point> = (0..40)
            .map(|k| Point::new(52.0 + (k % 8) as f64 * 5.3, 20.0 + (k / 8) as f64 * 13.1))
            .collect();
        let seen = |m: &PointMemory| {
            let mut v = Vec::new();
            m.for_each_within(Point::new(50.0, 50.0), 60.0, |q, c| v.push((q, c)));
            v
        };
        // Drain what earlier tests on this thread kept.
        while take_spare(50, 51).is_some() {}
        {
            let mut used = PointMemory::with_model(2.0, &cfg);
            for _ in 0..3 {
                used.observe_in(&s.world, &pts, 1, 3, view);
            }
            assert_eq!(seen(&used).len(), 40);
        }
        let kept = |s: &[Spare]| s.iter().filter(|t| (t.w, t.h) == (50, 51)).count();
        assert_eq!(SPARE.with(|s| kept(&s.borrow())), 1);
        let mut next = PointMemory::with_model(2.0, &cfg);
        let mut fresh = PointMemory::with_model(2.0, &cfg);
        // Sized (and so the kept tables taken) by an observation that reports nothing.
        next.observe_in(&s.world, &[], 1, 3, view);
        assert_eq!(SPARE.with(|s| kept(&s.borrow())), 0);
        assert!(next.count.iter().all(|&c| c == 0));
        assert!(next.belief.as_ref().unwrap().1.iter().all(|&l| l == 0.0));
        assert!(seen(&next).is_empty());
        for m in [&mut next, &mut fresh] {
            m.observe_in(&s.world, &pts[..20], 1, 3, view);
            m.observe_in(&s.world, &pts[10..], 1, 3, view);
        }
        assert_eq!(seen(&next), seen(&fresh));
        assert_eq!(
            next.belief.as_ref().unwrap().1,
            fresh.belief.as_ref().unwrap().1
        );
    }

    #[test]
    fn with_log_odds_a_phantom_is_forgotten_after_three_updates_that_miss_it() {
        let s = empty_scenario(100.0);
        let cfg = log_odds();
        let mut m = PointMemory::with_model(2.0, &cfg);
        let view = Some(View {
            pos: Point::new(50.0, 50.0),
            heading: 0.0,
            r_s: 30.0,
            fov_half: std::f64::consts::FRAC_PI_2,
        });
        // In buckets of their own (16 m squares), so that forgetting empties one.
        let (wall, phantom) = (Point::new(70.5, 50.5), Point::new(70.5, 66.5));
        m.observe_in(&s.world, &[wall, phantom], 1, 3, view);
        let remembered = |m: &PointMemory| {
            let mut n = 0;
            m.for_each_within(Point::new(50.0, 50.0), 40.0, |_, _| n += 1);
            n
        };
        assert_eq!(remembered(&m), 2);
        for k in 1..=3 {
            // A step without a sensor update misses nothing.
            m.observe_in(&s.world, &[wall], 1, 3, None);
            m.observe_in(&s.world, &[wall], 1, 3, view);
            assert_eq!(
                remembered(&m),
                if k < 3 { 2 } else { 1 },
                "after {k} misses"
            );
        }
        // Reported again, it is remembered again in its emptied bucket.
        m.observe_in(&s.world, &[wall, phantom], 1, 3, view);
        assert_eq!(remembered(&m), 2);
        // The paper's counts keep it.
        let mut p = PointMemory::with_model(2.0, &MemoryConfig::default());
        p.observe_in(&s.world, &[wall, phantom], 1, 3, view);
        for _ in 0..5 {
            p.observe_in(&s.world, &[wall], 1, 3, view);
        }
        assert_eq!(remembered(&p), 2);
    }
}

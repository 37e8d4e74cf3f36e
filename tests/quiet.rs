//! Skipping quiet sensor passes (`Quiet` in crates/sim/src/sensor.rs): from every pose inside
//! the box a pass foresaw, a real pass teaches the memory nothing and finds no cell nearer
//! than the least clearance, so the skip changes no flight (the study's rows are pinned by
//! tests/pinned.rs as well). And the memory's nearest-cell query started from a hint gives
//! the answer of the query without one.

use fuzzypilot_sim::math::Point;
use fuzzypilot_sim::{MemoryMap, Quiet, Scenario, SensePass, World, sense};
use proptest::prelude::*;

const R_S: f64 = 50.0;

fn world(squares: &[(f64, f64, f64)]) -> World {
    let obstacles: Vec<String> = squares
        .iter()
        .map(|&(x, y, h)| {
            format!(
                r#"{{"vertices": [[{},{}],[{},{}],[{},{}],[{},{}]]}}"#,
                x - h,
                y - h,
                x + h,
                y - h,
                x + h,
                y + h,
                x - h,
                y + h
            )
        })
        .collect();
    let json = format!(
        r#"{{"world": {{"width_m": 300, "height_m": 300}}, "obstacles": [{}],
            "start": {{"x": 2.5, "y": 2.5}}, "targets": [{{"x": 297.5, "y": 297.5}}]}}"#,
        obstacles.join(",")
    );
    World::build(&Scenario::from_json(&json).unwrap())
}

fn pass(clear: f64) -> SensePass {
    SensePass {
        r_s: R_S,
        r_f: 25.0,
        fov_half: std::f64::consts::FRAC_PI_2,
        learn: true,
        clearance_below: clear,
        visible_below: f64::INFINITY,
    }
}

/// Walks `moves` (a step length and a turn each) from the map's centre as a flight senses:
/// a pass where the last box does not hold, and where it holds a check that a real pass
/// (on a copy of the memory) would have found nothing. The passes learn when `learn`, as
/// the FLC's do; otherwise they find only the clearance, as the path follower's do.
/// Returns the steps skipped.
fn walk(w: &World, heading0: f64, moves: &[(f64, f64)], learn: bool) -> Result<usize, String> {
    let pass = |clear: f64| SensePass {
        learn,
        ..pass(clear)
    };
    let mut memory = MemoryMap::new(w);
    let mut scratch = Vec::new();
    let (mut pos, mut heading) = (Point::new(150.0, 150.0), heading0);
    let mut clear = R_S;
    let mut quiet: Option<Quiet> = None;
    let mut skipped = 0;
    for (k, &(ds, turn)) in moves.iter().enumerate() {
        if quiet.is_some_and(|q| q.holds(pos, heading)) {
            let mut copy = memory.clone();
            let before = copy.n_known();
            let s = sense(
                w,
                Some(&mut copy),
                pos,
                heading,
                pass(clear),
                None,
                &mut scratch,
            );
            if copy.n_known() != before {
                return Err(format!("step {k}: a skipped pass would have learnt cells"));
            }
            if let Some(c) = s.clearance.filter(|&c| c < clear) {
                return Err(format!(
                    "step {k}: a skipped pass would have lowered {clear} to {c}"
                ));
            }
            skipped += 1;
        } else {
            let s = sense(
                w,
                Some(&mut memory),
                pos,
                heading,
                pass(clear),
                None,
                &mut scratch,
            );
            if let Some(c) = s.clearance {
                clear = clear.min(c);
            }
            quiet = Quiet::new(pos, heading, &s.bounds, R_S, clear, f64::INFINITY);
        }
        heading += turn;
        pos += ds * fuzzypilot_sim::math::Vec2::new(heading.cos(), heading.sin());
    }
    Ok(skipped)
}

fn squares() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    proptest::collection::vec((30.0f64..270.0, 30.0f64..270.0, 2.0f64..25.0), 1..10)
}

proptest! {
    // A fixed seed: the same cases on every run.
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(23),
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_skipped_pass_would_have_found_nothing(
        obstacles in squares(),
        heading in -3.2f64..3.2,
        // Up to the vehicle's limits a step (0.5 m, 0.13 rad at dt 0.05) and beyond them.
        moves in proptest::collection::vec((0.0f64..1.5, -0.4f64..0.4), 1..150),
    ) {
        let w = world(&obstacles);
        prop_assert_eq!(walk(&w, heading, &moves, true).map(|_| ()), Ok(()));
        prop_assert_eq!(walk(&w, heading, &moves, false).map(|_| ()), Ok(()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        rng_seed: proptest::test_runner::RngSeed::Fixed(27),
        ..ProptestConfig::default()
    })]

    /// The nearest remembered cell in view is the brute force's, hinted or not.
    #[test]
    fn a_nearest_query_answers_as_brute_force_hinted_or_not(
        obstacles in squares(),
        heading0 in -3.2f64..3.2,
        moves in proptest::collection::vec((0.0f64..1.5, -0.4f64..0.4, any::<u32>()), 1..120),
    ) {
        let w = world(&obstacles);
        let mut memory = MemoryMap::new(&w);
        let mut scratch = Vec::new();
        let (mut pos, mut heading) = (Point::new(150.0, 150.0), heading0);
        let mut last = None;
        for &(ds, turn, pick) in &moves {
            sense(&w, Some(&mut memory), pos, heading, pass(R_S), None, &mut scratch);
            let plain = memory.nearest_in_view(&w, pos, heading, R_S, std::f64::consts::FRAC_PI_2);
            // The least (squared distance, cell) over every memory cell in view, by brute
            // force: the blocks' order and cut-offs lose no cell and break ties alike.
            let (sin, cos) = heading.sin_cos();
            let cos_fov = std::f64::consts::FRAC_PI_2.cos();
            let brute = memory
                .obstacle_cells()
                .iter()
                .filter_map(|&c| {
                    let v = w.center(c) - pos;
                    let d2 = v.norm_squared();
                    let dot = v.dot(&fuzzypilot_sim::math::Vec2::new(cos, sin));
                    let seen = d2 == 0.0 || dot >= cos_fov * d2.sqrt();
                    (d2 <= R_S * R_S && seen).then_some((d2, c))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            prop_assert_eq!(
                plain.map(|n| (n.distance.to_bits(), n.point)),
                brute.map(|(d2, c)| (d2.sqrt().to_bits(), w.center(c)))
            );
            // The last answer (as a flight hints), and any memory cell or none.
            let cells = memory.obstacle_cells();
            let any = (!cells.is_empty()).then(|| cells[pick as usize % cells.len()]);
            for hint in [last, any, None] {
                let mut h = hint;
                let hinted = memory.nearest_in_view_hinted(
                    &w, pos, heading, R_S, std::f64::consts::FRAC_PI_2, &mut h,
                );
                prop_assert_eq!(hinted, plain);
                prop_assert_eq!(h.is_some(), plain.is_some());
            }
            last = plain.map(|n| {
                let (i, j) = w.cell_of(n.point);
                (j as usize * w.w() + i as usize) as u32
            });
            heading += turn;
            pos += ds * fuzzypilot_sim::math::Vec2::new(heading.cos(), heading.sin());
        }
    }
}

/// The skip is taken on an ordinary approach (the property above is not vacuous): a vehicle
/// flying straight past two obstacles at its top speed skips a quarter of its passes (while
/// it closes in, each pass lowers the least clearance and none is skipped).
#[test]
fn a_straight_flight_past_obstacles_skips_passes() {
    let w = world(&[(200.0, 175.0, 10.0), (120.0, 110.0, 6.0)]);
    let moves = vec![(0.5, 0.0); 240];
    let skipped = walk(&w, 0.0, &moves, true).unwrap();
    assert!(skipped >= 60, "{skipped} of 240 passes skipped");
}

/// The least distance from `p` to an occupied cell's square of `w` (the map's outside
/// included: its border ring is occupied), by brute force over every cell.
fn distance_to_occupied(w: &World, p: Point) -> f64 {
    let c = w.spec.cell_m;
    let mut best = f64::INFINITY;
    for j in 0..w.h() {
        for i in 0..w.w() {
            if w.occ.get(i as i64, j as i64) {
                let dx = (i as f64 * c - p.x).max(p.x - (i + 1) as f64 * c).max(0.0);
                let dy = (j as f64 * c - p.y).max(p.y - (j + 1) as f64 * c).max(0.0);
                best = best.min((dx * dx + dy * dy).sqrt());
            }
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(31),
        ..ProptestConfig::default()
    })]

    /// A pass's lower bound is one: no occupied cell lies nearer, so a flight that has moved
    /// less since its last pass needs no collision check against the grid (the stepper's
    /// `Sensing::surely_free`).
    #[test]
    fn no_occupied_cell_lies_within_a_passes_lower_bound(
        obstacles in squares(),
        x in 2.0f64..298.0,
        y in 2.0f64..298.0,
        heading in -3.2f64..3.2,
        clear in 1.0f64..60.0,
    ) {
        let w = world(&obstacles);
        let p = Point::new(x, y);
        prop_assume!(!w.blocked(p));
        let mut memory = MemoryMap::new(&w);
        let s = sense(&w, Some(&mut memory), p, heading, pass(clear), None, &mut Vec::new());
        let d = distance_to_occupied(&w, p);
        prop_assert!(s.lower_bound <= d, "bound {} above the distance {}", s.lower_bound, d);
        // Not vacuous: the bound is short of the distance by at most a block's diagonal (it
        // is a distance to a block of 16 cells holding an occupied one), or is the range.
        let diag = 16.0 * std::f64::consts::SQRT_2;
        prop_assert!(
            s.lower_bound >= (d - diag).min(R_S) - 1e-9,
            "bound {} for distance {}", s.lower_bound, d
        );
    }
}

/// What a pass that neither learns nor foresees must give, by brute force over every block
/// of the world: the cells in view nearer than `vis` in block order (rows of blocks, then each
/// block's list), the clearance below `clear`, and the lower bound from every boundary block.
fn reference_view(
    w: &World,
    p: Point,
    heading: f64,
    vis: f64,
    clear: f64,
) -> (Vec<Point>, Option<f64>, f64) {
    let (dir, cos_fov) = (
        fuzzypilot_sim::math::Vec2::new(heading.cos(), heading.sin()),
        std::f64::consts::FRAC_PI_2.cos(),
    );
    let reach = R_S + fuzzypilot_sim::BLOCK as f64 * w.spec.cell_m;
    let (mut visible, mut least2, mut lower2) = (Vec::new(), f64::INFINITY, f64::INFINITY);
    for bj in 0..w.bh {
        for bi in 0..w.bw {
            let centers = w.block_boundary_centers(bj * w.bw + bi);
            if centers.is_empty() {
                continue;
            }
            lower2 = lower2.min(w.block_distance2(p, bi, bj));
            for &c in centers {
                let v = c - p;
                let d2 = v.norm_squared();
                if d2 > R_S * R_S {
                    continue;
                }
                least2 = least2.min(d2);
                let d = d2.sqrt();
                if (d2 == 0.0 || v.dot(&dir) >= cos_fov * d) && d < vis {
                    visible.push(c);
                }
            }
        }
    }
    let below = clear * (1.0 + 1e-12);
    let clearance = (least2 < below * below).then(|| least2.sqrt());
    (visible, clearance, reach.min(lower2.sqrt()))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(37),
        ..ProptestConfig::default()
    })]

    /// A pass that lists what is in view and learns nothing (the APF's, DWA's) scans only the
    /// blocks nearer than its visible radius or the clearance wanted, and the farther ones
    /// only for their distance: it gives what every block gives, bit for bit.
    #[test]
    fn a_pass_that_lists_the_view_gives_what_every_block_gives(
        obstacles in squares(),
        x in 2.0f64..298.0,
        y in 2.0f64..298.0,
        heading in -3.2f64..3.2,
        clear in 1.0f64..70.0,
        vis in prop_oneof![0.0f64..70.0, Just(f64::INFINITY)],
    ) {
        let w = world(&obstacles);
        let p = Point::new(x, y);
        let opts = SensePass { learn: false, visible_below: vis, ..pass(clear) };
        let mut visible = Vec::new();
        let s = sense(&w, None, p, heading, opts, Some(&mut visible), &mut Vec::new());
        let (want, clearance, lower) = reference_view(&w, p, heading, vis, clear);
        prop_assert_eq!(visible, want);
        prop_assert_eq!(s.clearance.map(f64::to_bits), clearance.map(f64::to_bits));
        prop_assert_eq!(s.lower_bound.to_bits(), lower.to_bits());
    }
}

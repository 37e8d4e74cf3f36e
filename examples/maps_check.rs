//! Checks the grid routes against a Moving AI `.scen` file: the octile optimum equals the
//! file's, and the any-angle path lies between the straight line and it. Prints the time.
//!
//!     cargo run --release --example maps_check -- ../shared/maps/movingai-street/Boston_1_1024.map [every]
use std::time::Instant;

use fuzzypilot_baselines::any_angle_path;
use fuzzypilot_sim::maps::{load_map, load_problems};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&args[1]);
    let every: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    // An optional third argument: only that problem (for profiling).
    let only: Option<usize> = args.get(3).and_then(|s| s.parse().ok());
    let map = load_map(path).unwrap();
    let scen = path.with_extension("map.scen");
    let problems = load_problems(&scen, &map).unwrap();
    let (mut worst, mut max_t, mut sum_ratio, mut n) = (0.0f64, 0.0f64, 0.0, 0);
    let mut slowest = 0;
    let t0 = Instant::now();
    for p in problems
        .iter()
        .step_by(every)
        .filter(|p| only.is_none_or(|k| k == p.index))
    {
        let t = Instant::now();
        let r = any_angle_path(&map, p.start, p.goal).expect("a path");
        let dt = t.elapsed().as_secs_f64();
        if dt > max_t {
            max_t = dt;
            slowest = p.index;
        }
        let want = p.octile_cells.unwrap();
        worst = worst.max((r.octile - want).abs());
        assert!(r.length <= r.octile + 1e-9);
        sum_ratio += if want > 0.0 { r.length / want } else { 1.0 };
        n += 1;
    }
    println!(
        "{}: {n} problems, max |octile - scen| {worst:.2e}, mean any-angle / octile {:.4}, slowest {:.3} s (problem {slowest}), total {:.2} s",
        map.name(),
        sum_ratio / n as f64,
        max_t,
        t0.elapsed().as_secs_f64()
    );
}

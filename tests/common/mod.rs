//! Scene helpers and the vehicle-limit check shared by the flight tests.
#![allow(dead_code)] // each test crate uses its own part

use fuzzypilot_sim::{FlightResult, Scenario};

/// A study of `runs` environments per density of every density, seed `seed`, on a pool of
/// `threads` threads.
pub fn study_on(
    cfg: &fuzzypilot::StudyConfig,
    runs: usize,
    seed: u64,
    threads: usize,
    planners: &[fuzzypilot::PlannerKind],
) -> Vec<fuzzypilot::RunRow> {
    let spec = fuzzypilot::StudySpec {
        runs,
        densities: fuzzypilot_sim::Density::ALL.to_vec(),
        planners: planners.to_vec(),
        seed,
        first: 0,
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| fuzzypilot::run_study(&spec, cfg, &Default::default(), |_| Ok(())))
        .unwrap()
}

/// A 1.5 km map with the given obstacle, start and target JSON.
pub fn scenario(obstacles: &str, start: &str, targets: &str) -> Scenario {
    Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 1500, "height_m": 1500}}, "obstacles": [{obstacles}], "start": {start}, "targets": [{targets}]}}"#
    ))
    .unwrap()
}

/// An axis-aligned rectangle's obstacle JSON.
pub fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> String {
    format!(r#"{{"vertices": [[{x0},{y0}],[{x1},{y0}],[{x1},{y1}],[{x0},{y1}]]}}"#)
}

/// Every recorded step within the vehicle's limits: turn rate, speed, heading change per step,
/// acceleration.
pub fn assert_limits(r: &FlightResult, s: &Scenario) {
    let p = s.uav;
    let t = &r.trajectory;
    assert!(t.len() > 10);
    for k in 0..t.len() {
        assert!(
            t.turn_rate_rad_s[k].abs() <= p.omega_max + 1e-12,
            "{}",
            r.planner
        );
        assert!(t.speed_mps[k] >= p.v_min - 1e-12 && t.speed_mps[k] <= p.v_max + 1e-12);
        let dh = (t.heading_cmd_deg[k] - t.heading_deg[k] + 540.0).rem_euclid(360.0) - 180.0;
        assert!(
            dh.abs() <= p.theta_max_deg + 1e-9,
            "{}: heading change {dh} at {k}",
            r.planner
        );
        if k + 1 < t.len() {
            assert!(((t.speed_mps[k + 1] - t.speed_mps[k]) / p.dt).abs() <= p.a_max + 1e-9);
        }
    }
}

//! The tuning set shared by `tune_apf` and `tune_flc`: 30 environments per density from master
//! seed 1000 (the study uses seed 0), and one score per planner configuration.
use fuzzypilot_sim::*;
use rayon::prelude::*;

/// The tuning environments.
pub fn tuning_set() -> Vec<Generated> {
    let uav = UavParams::default();
    Density::ALL
        .iter()
        .flat_map(|&d| (0..30u64).map(move |i| (d, i)))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(d, i)| generate(d, env_seed(1000, d, i), &GeneratorConfig::default(), &uav).unwrap())
        .collect()
}

/// Flies a fresh planner from `make` on every environment (default flight rules, no
/// trajectory recorded): (failures, mean D / straight line over the reached flights).
pub fn score<P: Planner>(envs: &[Generated], make: impl Fn() -> P + Sync) -> (usize, f64) {
    let fc = FlightConfig {
        record: false,
        ..Default::default()
    };
    let out: Vec<(bool, f64)> = envs
        .par_iter()
        .map(|g| {
            let r = fly(&g.scenario, &g.world, &mut make(), &fc).unwrap();
            (
                r.outcome == Outcome::Reached,
                r.distance_m / g.scenario.straight_route_length(),
            )
        })
        .collect();
    let ok: Vec<f64> = out.iter().filter(|o| o.0).map(|o| o.1).collect();
    (
        out.len() - ok.len(),
        ok.iter().sum::<f64>() / ok.len().max(1) as f64,
    )
}

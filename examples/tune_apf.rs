//! The APF gain sweep of docs/baselines.md: every (k_rep, rho0) on the tuning environments
//! (master seed 1000, disjoint from the study's seed 0), ranked by failures, then mean
//! D / straight line. Run: `cargo run --release --example tune_apf`.
#[path = "common/tuning.rs"]
mod tuning;

use fuzzypilot_baselines::{ApfConfig, ApfPlanner};

fn main() {
    let envs = tuning::tuning_set();
    let mut results = Vec::new();
    for &k_rep in &[1.0, 5.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 5000.0] {
        for &rho0 in &[20.0, 30.0, 40.0, 50.0] {
            let cfg = ApfConfig {
                k_att: 1.0,
                k_rep,
                rho0_m: rho0,
                ..ApfConfig::default()
            };
            let (fails, mean) = tuning::score(&envs, || ApfPlanner::new(cfg).unwrap());
            println!(
                "k_rep {k_rep:>6} rho0 {rho0:>4}: failures {fails:>3}/{}  mean D/straight {mean:.3}",
                envs.len()
            );
            results.push((fails, mean, k_rep, rho0));
        }
    }
    results.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let best = results[0];
    println!(
        "best: k_rep {} rho0 {} ({} failures of {})",
        best.2,
        best.3,
        best.0,
        envs.len()
    );
}

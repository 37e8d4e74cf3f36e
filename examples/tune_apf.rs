//! The APF gain sweep of docs/baselines.md: every (k_rep, rho0) on a tuning set of
//! environments (master seed 1000, disjoint from the study's seed 0), ranked by failure rate,
//! then mean optimality. Run: `cargo run --release --example tune_apf`.
use fuzzypilot_baselines::{ApfConfig, ApfPlanner};
use fuzzypilot_sim::*;
use rayon::prelude::*;

fn main() {
    let per_density = 30u64;
    let uav = UavParams::default();
    let envs: Vec<Generated> = Density::ALL
        .iter()
        .flat_map(|&d| (0..per_density).map(move |i| (d, i)))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(d, i)| generate(d, env_seed(1000, d, i), &GeneratorConfig::default(), &uav).unwrap())
        .collect();
    let fc = FlightConfig {
        record: false,
        ..Default::default()
    };
    let mut results = Vec::new();
    for &k_rep in &[1.0, 5.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 5000.0] {
        for &rho0 in &[20.0, 30.0, 40.0, 50.0] {
            let cfg = ApfConfig {
                k_att: 1.0,
                k_rep,
                rho0_m: rho0,
            };
            let out: Vec<(bool, f64)> = envs
                .par_iter()
                .map(|g| {
                    let r = fly(
                        &g.scenario,
                        &g.world,
                        &mut ApfPlanner::new(cfg).unwrap(),
                        &fc,
                    )
                    .unwrap();
                    (
                        r.outcome == Outcome::Reached,
                        r.distance_m / g.scenario.straight_route_length(),
                    )
                })
                .collect();
            let fails = out.iter().filter(|o| !o.0).count();
            let ok: Vec<f64> = out.iter().filter(|o| o.0).map(|o| o.1).collect();
            let mean = ok.iter().sum::<f64>() / ok.len().max(1) as f64;
            println!(
                "k_rep {k_rep:>6} rho0 {rho0:>4}: failures {fails:>3}/{}  mean D/straight {mean:.3}",
                out.len()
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

//! Generates one environment per density and flies the FLC (a quick manual check).
use fuzzypilot_sim::*;
fn main() {
    let cfg = GeneratorConfig::default();
    let uav = UavParams::default();
    for d in Density::ALL {
        for i in 0..5u64 {
            let t0 = std::time::Instant::now();
            let g = generate(d, env_seed(0, d, i), &cfg, &uav).unwrap();
            let tg = t0.elapsed();
            let t1 = std::time::Instant::now();
            let fc = FlightConfig {
                record: false,
                ..Default::default()
            };
            let r = fly(&g.scenario, &g.world, &mut FlcPlanner::paper(), &fc).unwrap();
            println!(
                "{:?} {i} oa={:.3} attempts={} gen={:?} fly={:?} outcome={:?} steps={} D={:.0} straight={:.0} C={:.4} clear={:.1}",
                d,
                g.world.obstacle_area_frac,
                g.attempts,
                tg,
                t1.elapsed(),
                r.outcome,
                r.steps,
                r.distance_m,
                g.scenario.straight_route_length(),
                r.control_effort,
                r.min_clearance_m
            );
        }
    }
}

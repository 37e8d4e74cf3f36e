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
            let t2 = std::time::Instant::now();
            let opt = fuzzypilot_baselines::optimal_path(&g.scenario).unwrap();
            let topt = t2.elapsed();
            let ro = fly(
                &g.scenario,
                &g.world,
                &mut fuzzypilot_baselines::PathFollower::new(&opt.path, 15.0),
                &fc,
            )
            .unwrap();
            let ra = fly(
                &g.scenario,
                &g.world,
                &mut fuzzypilot_baselines::ApfPlanner::new(Default::default()).unwrap(),
                &fc,
            )
            .unwrap();
            println!(
                "   opt L={:.0} nodes={} t={:?} follow={:?} D={:.0} C={:.4} | apf {:?} D={:.0} C={:.4}",
                opt.length,
                opt.path.len(),
                topt,
                ro.outcome,
                ro.distance_m,
                ro.control_effort,
                ra.outcome,
                ra.distance_m,
                ra.control_effort
            );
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

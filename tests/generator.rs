//! The environment generator over many seeds: bands, safe start and targets, solvability,
//! determinism.

use fuzzypilot_baselines::optimal_path;
use fuzzypilot_sim::{Density, GeneratorConfig, UavParams, env_seed, generate};

#[test]
fn many_seeds_fall_in_their_band_and_are_solvable() {
    let (cfg, uav) = (GeneratorConfig::default(), UavParams::default());
    for d in Density::ALL {
        let (lo, hi) = d.band();
        for i in 0..20 {
            let g = generate(d, env_seed(7, d, i), &cfg, &uav).unwrap();
            let s = &g.scenario;
            assert_eq!(s.obstacles.len(), d.n_obstacles());
            assert!(g.world.obstacle_area_frac >= lo && g.world.obstacle_area_frac < hi);
            let start = fuzzypilot_sim::math::Point::new(s.start.x, s.start.y);
            assert!(
                g.world
                    .nearest_obstacle(start, uav.r_f)
                    .is_none_or(|c| c >= uav.r_f - 1.0)
            );
            for t in &s.targets {
                let p = fuzzypilot_sim::math::Point::new(t.x, t.y);
                assert!(!g.world.blocked(p));
                assert!(
                    g.world
                        .nearest_obstacle(p, uav.r_f)
                        .is_none_or(|c| c >= uav.r_f - 1.0),
                    "{d:?} {i}"
                );
            }
            assert!(optimal_path(s).is_ok(), "{d:?} {i} has no route");
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_scenario() {
    let (cfg, uav) = (GeneratorConfig::default(), UavParams::default());
    let a = generate(Density::Complex, 99, &cfg, &uav).unwrap().scenario;
    let b = generate(Density::Complex, 99, &cfg, &uav).unwrap().scenario;
    assert_eq!(a.to_json(), b.to_json());
    let c = generate(Density::Complex, 100, &cfg, &uav)
        .unwrap()
        .scenario;
    assert_ne!(a.to_json(), c.to_json());
}

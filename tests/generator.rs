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

#[test]
fn the_obstacle_family_and_clearances_are_configurable() {
    use fuzzypilot_sim::ObstacleType;
    let uav = UavParams::default();
    let square = |half: f64, weight: f64| ObstacleType {
        vertices: vec![[-half, -half], [half, -half], [half, half], [-half, half]],
        weight,
    };
    // One square type: every obstacle is that square (translated), and the start keeps the
    // asked clearance.
    let cfg = GeneratorConfig {
        obstacle_types: vec![square(400.0, 1.0)],
        start_clearance_m: Some(300.0),
        target_clearance_m: Some(100.0),
        ..GeneratorConfig::default()
    };
    for i in 0..5 {
        let g = generate(
            Density::Moderate,
            env_seed(3, Density::Moderate, i),
            &cfg,
            &uav,
        )
        .unwrap();
        for o in &g.scenario.obstacles {
            let xs: Vec<f64> = o.vertices.iter().map(|v| v[0]).collect();
            let w = xs.iter().cloned().fold(f64::MIN, f64::max)
                - xs.iter().cloned().fold(f64::MAX, f64::min);
            assert_eq!(o.vertices.len(), 4);
            assert!((w - 800.0).abs() < 1e-9);
        }
        // Distance to the polygons themselves (the border ring is no obstacle here).
        let dist = |p: [f64; 2]| {
            g.scenario
                .obstacles
                .iter()
                .flat_map(|o| {
                    let v = &o.vertices;
                    (0..v.len()).map(move |k| (v[k], v[(k + 1) % v.len()]))
                })
                .map(|(a, b)| {
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy))
                        .clamp(0.0, 1.0);
                    (a[0] + t * dx - p[0]).hypot(a[1] + t * dy - p[1])
                })
                .fold(f64::INFINITY, f64::min)
        };
        assert!(dist([100.0, 100.0]) >= 300.0);
        for t in &g.scenario.targets {
            assert!(dist([t.x, t.y]) >= 100.0);
        }
    }
    // Weights: a type of weight 0.01 beside one of weight 100 is (almost) never drawn.
    let cfg = GeneratorConfig {
        obstacle_types: vec![
            square(400.0, 100.0),
            ObstacleType {
                vertices: vec![[-500.0, -300.0], [500.0, -300.0], [0.0, 400.0]],
                weight: 0.01,
            },
        ],
        ..GeneratorConfig::default()
    };
    let triangles: usize = (0..5)
        .map(|i| {
            let g = generate(Density::Simple, env_seed(4, Density::Simple, i), &cfg, &uav).unwrap();
            g.scenario
                .obstacles
                .iter()
                .filter(|o| o.vertices.len() == 3)
                .count()
        })
        .sum();
    assert_eq!(triangles, 0);
}

#[test]
fn bad_generator_settings_are_named() {
    use fuzzypilot_sim::ObstacleType;
    let uav = UavParams::default();
    let err = |cfg: GeneratorConfig| {
        generate(Density::Simple, 1, &cfg, &uav)
            .err()
            .unwrap()
            .to_string()
    };
    let bad_weight = GeneratorConfig {
        obstacle_types: vec![ObstacleType {
            vertices: vec![[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]],
            weight: 0.0,
        }],
        ..GeneratorConfig::default()
    };
    assert_eq!(
        err(bad_weight),
        "generator: obstacle_types[0]: weight must be a positive number, got 0"
    );
    let flat = GeneratorConfig {
        obstacle_types: vec![ObstacleType {
            vertices: vec![[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]],
            weight: 1.0,
        }],
        ..GeneratorConfig::default()
    };
    assert!(err(flat).contains("generator: obstacle_types[0]: degenerate polygon"));
    let none = GeneratorConfig {
        obstacle_types: vec![],
        ..GeneratorConfig::default()
    };
    assert_eq!(
        err(none),
        "generator: obstacle_types must hold at least one type"
    );
    let clear = GeneratorConfig {
        route_clearance_m: Some(f64::NAN),
        ..GeneratorConfig::default()
    };
    assert_eq!(
        err(clear),
        "generator: route_clearance_m must be a non-negative number, got NaN"
    );
}

//! The uncertainty models: off or at zero they change nothing; wind drifts the track by its
//! mean times the time; with noise the vehicle's limits still hold; levels out of range are
//! named; a wrong map with a margin and no error does not collide; noisy studies stay
//! deterministic whatever the thread count.

mod common;

use fuzzypilot::{PlannerKind, StudyConfig};
use fuzzypilot_sim::{
    Command, Density, FlcPlanner, FlightConfig, GeneratorConfig, Observation, Outcome, Planner,
    PositionNoise, Scenario, SensorNeeds, SensorNoise, UavParams, Uncertainty, Wind, World,
    env_seed, fly_uncertain, generate, math::wrap_angle,
};

fn study(
    cfg: &StudyConfig,
    runs: usize,
    threads: usize,
    planners: &[PlannerKind],
) -> Vec<fuzzypilot::RunRow> {
    common::study_on(cfg, runs, 21, threads, planners)
}

fn config(text: &str) -> StudyConfig {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("u.toml");
    std::fs::write(&p, text).unwrap();
    StudyConfig::load(&p).unwrap()
}

#[test]
fn zero_noise_changes_nothing_and_noise_is_deterministic_across_threads() {
    let all = PlannerKind::PAPER.to_vec();
    let base = study(&StudyConfig::default(), 3, 2, &all);
    let zero = config(
        "[sensor_noise]\nrange_sigma_m = 0.0\n[position_noise]\nsigma_m = 0.0\n[wind]\nmean_mps = 0.0\n",
    );
    assert_eq!(study(&zero, 3, 2, &all), base);
    let noisy = config(
        "[sensor_noise]\nrange_sigma_m = 2.0\nbearing_sigma_deg = 2.0\nmiss_prob = 0.3\nfalse_prob = 0.001\nrate_hz = 10.0\n\
         [position_noise]\nsigma_m = 2.0\nbias_walk_m_per_sqrt_s = 0.2\n\
         [wind]\nmean_mps = 2.0\ndirection_deg = 30.0\ngust_sigma_mps = 1.0\ngust_tau_s = 5.0\n\
         [map_error]\noffset_sigma_m = 10.0\nscale_sigma = 0.05\nmissing_prob = 0.1\n",
    );
    let a = study(&noisy, 2, 1, &all);
    let b = study(&noisy, 2, 2, &all);
    assert_eq!(a, b);
    assert_ne!(a, study(&StudyConfig::default(), 2, 2, &all));
}

/// Holds its start heading and speed: the drift is all the wind's.
struct Straight;
impl Planner for Straight {
    fn name(&self) -> &str {
        "straight"
    }
    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: false,
        }
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        Command {
            speed: obs.state.speed,
            heading: obs.state.heading,
        }
    }
}

#[test]
fn wind_drifts_a_straight_flight_by_its_mean_times_the_time() {
    let s = Scenario::from_json(
        r#"{"world": {"width_m": 3000, "height_m": 3000}, "obstacles": [],
        "start": {"x": 100, "y": 1500, "heading_deg": 0, "speed_mps": 10}, "targets": [{"x": 2900, "y": 2900}]}"#,
    )
    .unwrap();
    let cfg = FlightConfig {
        time_limit_s: Some(100.0),
        ..FlightConfig::default()
    };
    let world = World::build(&s);
    let still = fly_uncertain(&s, &world, &mut Straight, &cfg, &Uncertainty::default(), 1)
        .unwrap()
        .0;
    let wind = Uncertainty {
        wind: Some(Wind {
            mean_mps: 3.0,
            direction_deg: 90.0,
            ..Wind::default()
        }),
        ..Uncertainty::default()
    };
    let blown = fly_uncertain(&s, &world, &mut Straight, &cfg, &wind, 1)
        .unwrap()
        .0;
    let (n, m) = (still.trajectory.len(), blown.trajectory.len());
    assert_eq!(n, m);
    let t = blown.trajectory.t[m - 1];
    let dy = blown.trajectory.y[m - 1] - still.trajectory.y[n - 1];
    let dx = blown.trajectory.x[m - 1] - still.trajectory.x[n - 1];
    assert!((dy - 3.0 * t).abs() < 1e-6, "drift {dy} after {t} s");
    assert!(dx.abs() < 1e-6);
}

#[test]
fn under_noise_and_wind_the_vehicle_limits_hold_on_every_step() {
    let uav = UavParams::default();
    let g = generate(
        Density::Moderate,
        env_seed(3, Density::Moderate, 1),
        &GeneratorConfig::default(),
        &uav,
    )
    .unwrap();
    let u = Uncertainty {
        sensor_noise: Some(SensorNoise {
            range_sigma_m: 3.0,
            bearing_sigma_deg: 3.0,
            miss_prob: 0.4,
            false_prob: 0.002,
            rate_hz: Some(5.0),
        }),
        position_noise: Some(PositionNoise {
            sigma_m: 3.0,
            bias_walk_m_per_sqrt_s: 0.5,
        }),
        wind: Some(Wind {
            mean_mps: 4.0,
            direction_deg: 200.0,
            gust_sigma_mps: 2.0,
            gust_tau_s: 3.0,
        }),
        ..Uncertainty::default()
    };
    let mut planners: Vec<Box<dyn Planner>> = vec![
        Box::new(FlcPlanner::paper()),
        Box::new(fuzzypilot_baselines::ApfPlanner::new(Default::default()).unwrap()),
    ];
    for p in planners.iter_mut() {
        let r = fly_uncertain(
            &g.scenario,
            &g.world,
            p.as_mut(),
            &FlightConfig::default(),
            &u,
            9,
        )
        .unwrap()
        .0;
        assert!(matches!(
            r.outcome,
            Outcome::Reached | Outcome::Collision | Outcome::Stuck | Outcome::Timeout
        ));
        let tr = &r.trajectory;
        assert!(tr.len() > 100);
        for k in 0..tr.len() {
            let v = tr.speed_mps[k];
            assert!(v >= uav.v_min - 1e-9 && v <= uav.v_max + 1e-9);
            assert!(tr.turn_rate_rad_s[k].abs() <= uav.omega_max + 1e-9);
            let dh = wrap_angle((tr.heading_cmd_deg[k] - tr.heading_deg[k]).to_radians());
            assert!(dh.abs() <= uav.theta_max_deg.to_radians() + 1e-9);
            if k + 1 < tr.len() {
                assert!(((tr.speed_mps[k + 1] - v) / uav.dt).abs() <= uav.a_max + 1e-6);
            }
        }
    }
}

#[test]
fn levels_out_of_range_name_the_section_the_key_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for (text, want) in [
        (
            "[sensor_noise]\nrange_sigma_m = -1.0\n",
            "sensor_noise: range_sigma_m must be a non-negative number, got -1",
        ),
        (
            "[sensor_noise]\nfalse_prob = 1.5\n",
            "sensor_noise: false_prob must be between 0 and 1, got 1.5",
        ),
        (
            "[sensor_noise]\nrate_hz = 0.0\n",
            "sensor_noise: rate_hz must be a positive number, got 0",
        ),
        (
            "[position_noise]\nsigma_m = nan\n",
            "position_noise: sigma_m must be a non-negative number, got NaN",
        ),
        (
            "[wind]\ngust_sigma_mps = 1.0\ngust_tau_s = 0.0\n",
            "wind: gust_tau_s must be a positive number, got 0",
        ),
        (
            "[map_error]\nmissing_prob = 2.0\n",
            "map_error: missing_prob must be between 0 and 1, got 2",
        ),
    ] {
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, text).unwrap();
        let e = StudyConfig::load(&p).unwrap_err().to_string();
        assert!(e.ends_with(&format!("bad.toml: {want}")), "{e}");
    }
}

#[test]
fn a_wrong_map_with_no_error_and_the_margin_does_not_collide() {
    let cfg = config("[map_error]\n");
    let rows = study(&cfg, 10, 2, &[PlannerKind::Optimal]);
    assert_eq!(rows.len(), 30);
    assert!(
        rows.iter().all(|r| r.flight.outcome != Outcome::Collision),
        "{rows:?}"
    );
    // With errors it is judged, and can fail.
    let bad = config("[map_error]\noffset_sigma_m = 40.0\nmissing_prob = 0.3\nmargin_m = 0.0\n");
    let rows = study(&bad, 10, 2, &[PlannerKind::Optimal]);
    assert!(rows.iter().any(|r| r.flight.outcome != Outcome::Reached));
}

#[test]
fn a_speed_floor_keeps_the_flc_above_the_wind_and_a_bad_one_is_named() {
    let dir = std::env::temp_dir().join(format!("fp-floor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("floor.toml");
    std::fs::write(
        &path,
        "[wind]\nmean_mps = 3.0\ndirection_deg = 90.0\n\n[flc]\nspeed_floor_mps = 5.0\n",
    )
    .unwrap();
    let cfg = fuzzypilot::StudyConfig::load(&path).unwrap();
    let s = fuzzypilot_sim::c_pocket(300.0, 100.0);
    let r = fuzzypilot::Planners::new(&cfg)
        .unwrap()
        .fly(fuzzypilot::PlannerKind::Flc, &s, &World::build(&s), None)
        .unwrap();
    let least = r
        .trajectory
        .speed_cmd_mps
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert!(least >= 5.0, "{least}");
    // The paper's FLC commands "very slow", v_min, in the same flight.
    let paper = fuzzypilot::StudyConfig {
        flc: Default::default(),
        ..cfg
    };
    let r = fuzzypilot::Planners::new(&paper)
        .unwrap()
        .fly(fuzzypilot::PlannerKind::Flc, &s, &World::build(&s), None)
        .unwrap();
    assert!(r.trajectory.speed_cmd_mps.iter().any(|&v| v < 5.0));
    std::fs::write(&path, "[flc]\nspeed_floor_mps = 50.0\n").unwrap();
    let e = fuzzypilot::StudyConfig::load(&path)
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with(
            "floor.toml: flc: speed_floor_mps must lie within [0, v_max] = [0, 10], got 50"
        ),
        "{e}"
    );
}

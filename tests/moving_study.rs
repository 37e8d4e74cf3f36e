//! Moving obstacles in studies (issue 25): the preset's planners avoid a 25 m disc that crosses
//! or meets their route; `[moving]` draws threats that start clear of the vehicle and leave the
//! static environment as it was; the column `min_moving_clearance_m` appears only in such
//! studies, is read back, and the study stays the same whatever the thread count.

mod common;

use std::path::Path;

use fuzzypilot::output::{parse_rows, write_rows};
use fuzzypilot::{PlannerKind, Planners, RunRow, StudyConfig};
use fuzzypilot_sim::{Density, Outcome, Scenario, World, env_seed};

fn preset() -> StudyConfig {
    StudyConfig::load(Path::new("examples/moving.toml")).unwrap()
}

fn scene(moving: &str) -> Scenario {
    Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 1000, "height_m": 1000}}, "moving": [{moving}],
        "start": {{"x": 100, "y": 500, "heading_deg": 0}}, "targets": [{{"x": 900, "y": 500}}]}}"#
    ))
    .unwrap()
}

/// When a planner's undisturbed flight passes x = 500.
fn time_at_500(planners: &Planners, kind: PlannerKind) -> f64 {
    let s = scene("");
    let r = planners.fly(kind, &s, &World::build(&s), None).unwrap();
    let tr = &r.trajectory;
    let k = tr.x.iter().position(|&x| x >= 500.0).unwrap();
    tr.t[k]
}

#[test]
fn preset_planners_avoid_a_disc_timed_to_meet_them_head_on_or_crossing() {
    // The disc is first sensed at r_s = 50 m from its edge, closing at up to 13 m/s: about
    // 4 s, enough for every planner's turn radius (v / omega_max, about 20 m) to clear 25 m.
    let local = &PlannerKind::ALL[1..];
    assert!(!local.contains(&PlannerKind::Optimal));
    avoid_timed_discs(&preset(), local);
    // The FLC with the closing-speed rules too.
    let closing = StudyConfig::load(Path::new("examples/moving_closing.toml")).unwrap();
    let flc = closing.flc(closing.engine().unwrap()).unwrap();
    assert!(
        flc.input_names().contains(&"closing_speed"),
        "{:?}",
        flc.input_names()
    );
    avoid_timed_discs(&closing, &[PlannerKind::Flc]);
}

fn avoid_timed_discs(cfg: &StudyConfig, kinds: &[PlannerKind]) {
    let planners = Planners::new(cfg).unwrap();
    for &kind in kinds {
        let t = time_at_500(&planners, kind);
        for v in [2.0, 3.0] {
            let head_on = format!(
                r#"{{"circle_m": 25, "start": [{}, 500], "motion": {{"constant": {{"velocity": [{}, 0]}}}}}}"#,
                500.0 + v * t,
                -v
            );
            let crossing = format!(
                r#"{{"circle_m": 25, "start": [500, {}], "motion": {{"constant": {{"velocity": [0, {v}]}}}}}}"#,
                500.0 - v * t
            );
            for m in [head_on, crossing] {
                let s = scene(&m);
                let r = planners.fly(kind, &s, &World::build(&s), None).unwrap();
                assert_eq!(
                    r.outcome,
                    Outcome::Reached,
                    "{kind:?} {m}: {:?}",
                    r.failure_mode
                );
                let c = r.min_moving_clearance_m.unwrap();
                assert!(c > 0.0, "{kind:?} {m}: closest approach {c}");
                // Undisturbed, it would have met the disc: the test is not vacuous.
                assert!(t > 10.0, "{kind:?} reaches x = 500 at {t} s");
            }
        }
    }
}

fn study(cfg: &StudyConfig, threads: usize) -> Vec<RunRow> {
    common::study_on(cfg, 2, 9, threads, &PlannerKind::ALL)
}

#[test]
fn a_moving_study_has_its_column_reads_back_and_ignores_the_thread_count() {
    let cfg = preset();
    let rows = study(&cfg, 1);
    assert_eq!(rows, study(&cfg, 2));
    assert!(rows.iter().all(|r| r.flight.moving_columns));
    assert!(
        rows.iter()
            .all(|r| r.flight.min_moving_clearance_m.is_some())
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    write_rows(&path, &rows).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .contains(",min_moving_clearance_m,")
    );
    assert_eq!(
        parse_rows::<fuzzypilot::rows::EnvKey>(&text, "runs.csv").unwrap(),
        rows
    );
    // A static study writes no such column.
    let plain = study(&StudyConfig::default(), 2);
    write_rows(&path, &plain).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.contains("moving"));
}

#[test]
fn drawn_threats_start_clear_of_the_vehicle_and_leave_the_static_world_alone() {
    let cfg = preset();
    let m = cfg.moving.unwrap();
    for d in Density::ALL {
        for i in 0..5 {
            let seed = env_seed(3, d, i);
            let with = cfg.generate(d, seed).unwrap();
            let without = StudyConfig::default().generate(d, seed).unwrap();
            assert_eq!(with.scenario.obstacles, without.scenario.obstacles);
            assert_eq!(with.scenario.moving.len(), m.count(d));
            let s = &with.scenario;
            for t in &s.moving {
                let r = t.circle_m.unwrap();
                let d0 = (t.start[0] - s.start.x).hypot(t.start[1] - s.start.y);
                assert!(d0 >= m.keep_clear_m + r, "{d0}");
            }
        }
    }
}

#[test]
fn bad_moving_sections_are_named() {
    let bad = |text: &str| {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(&p, text).unwrap();
        StudyConfig::load(&p).unwrap_err().to_string()
    };
    let e =
        bad("[moving]\ncount = { simple = 1, moderate = 1, complex = 1 }\nspeed_mps = [5, 2]\n");
    assert!(e.contains("moving: speed_mps must be [lo, hi]"), "{e}");
    let e = bad(
        "[moving]\ncount = { simple = 1, moderate = 1, complex = 1 }\nmix = { constant = 0, waypoints = 0, random_walk = 0 }\n",
    );
    assert!(e.contains("mix weights"), "{e}");
    let e = bad("[moving]\ncount = { simple = 1, moderate = 1 }\n");
    assert!(e.contains("missing field `complex`"), "{e}");
    let e = bad("[moving]\ncount = { simple = 1, moderate = 1, complex = 1 }\nkeep_clear_m = -1\n");
    assert!(e.contains("keep_clear_m"), "{e}");
    let e = bad(
        "[moving]\ncount = { simple = 1, moderate = 1, complex = 1 }\nplacement = \"crossing\"\ncrossing_speed_mps = 0\n",
    );
    assert!(e.contains("moving: crossing_speed_mps"), "{e}");
    let e = bad(
        "[moving]\ncount = { simple = 1, moderate = 1, complex = 1 }\nplacement = \"diagonal\"\n",
    );
    assert!(e.contains("unknown variant `diagonal`"), "{e}");
}

#[test]
fn crossing_threats_meet_the_route_when_a_cruising_vehicle_does() {
    let cfg = StudyConfig::load(Path::new("examples/moving_crossing.toml")).unwrap();
    let m = cfg.moving.unwrap();
    for i in 0..3 {
        let g = cfg
            .generate(Density::Moderate, env_seed(5, Density::Moderate, i))
            .unwrap();
        let s = &g.scenario;
        let (a, b) = ([s.start.x, s.start.y], [s.targets[0].x, s.targets[0].y]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let dir = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        // Signed distance from the route's line, and the distance along it.
        let off = |p: [f64; 2]| (p[0] - a[0]) * dir[1] - (p[1] - a[1]) * dir[0];
        let along = |p: [f64; 2]| (p[0] - a[0]) * dir[0] + (p[1] - a[1]) * dir[1];
        for (k, t) in s.moving.iter().enumerate() {
            let fuzzypilot_sim::Motion::Waypoints {
                points, speed_mps, ..
            } = &t.motion
            else {
                panic!("a crossing threat patrols");
            };
            // A patrol across the route, at right angles, span to either side.
            let x = along(t.start);
            assert!((along(points[0]) - x).abs() < 1e-6 && (along(points[1]) - x).abs() < 1e-6);
            assert!(off(points[0]).abs() <= m.crossing_span_m + 1e-6);
            assert!(
                off(points[0]) * off(points[1]) < 0.0,
                "one point on each side"
            );
            assert!(x >= 0.2 * len - 1e-6 && x <= 0.8 * len + 1e-6);
            // On the route when a vehicle cruising from the start reaches the same point.
            let one = Scenario {
                moving: vec![t.clone()],
                ..s.clone()
            };
            let mut th = fuzzypilot_sim::Threats::new(&one);
            let steps = (x / m.crossing_speed_mps / 0.05).round() as usize;
            for _ in 0..steps {
                th.step(0.05, [0.0, 0.0].into());
            }
            let p = th.position(0);
            let d = off([p.x, p.y]).abs();
            assert!(
                d <= speed_mps * 0.05 + 1e-6,
                "threat {k}: {d} m off the route"
            );
        }
    }
}

/// Every step of a recorded flight within the vehicle's limits.
fn within_limits(
    r: &fuzzypilot_sim::FlightResult,
    p: &fuzzypilot_sim::UavParams,
) -> Result<(), String> {
    let tr = &r.trajectory;
    for k in 0..tr.len() {
        let v = tr.speed_mps[k];
        if !(v >= p.v_min - 1e-9 && v <= p.v_max + 1e-9) {
            return Err(format!("{}: speed {v} at step {k}", r.planner));
        }
        if tr.turn_rate_rad_s[k].abs() > p.omega_max + 1e-9 {
            return Err(format!("{}: turn rate at step {k}", r.planner));
        }
        if k + 1 < tr.len() && ((tr.speed_mps[k + 1] - v) / p.dt).abs() > p.a_max + 1e-6 {
            return Err(format!("{}: acceleration at step {k}", r.planner));
        }
    }
    Ok(())
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 16,
        rng_seed: proptest::test_runner::RngSeed::Fixed(25),
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// A generated environment with the preset's threats (any density, any seed) flies within
    /// the vehicle's limits for every planner, ends in one of the four outcomes, and has a
    /// threat track per obstacle on every recorded row.
    #[test]
    fn generated_moving_worlds_fly_within_the_vehicle_limits(d in 0usize..3, seed in proptest::prelude::any::<u64>()) {
        let mut cfg = preset();
        cfg.flight.time_limit_s = Some(60.0);
        let density = Density::ALL[d];
        let g = cfg.generate(density, seed).unwrap();
        let planners = Planners::new(&cfg).unwrap();
        for &kind in &PlannerKind::ALL[1..] {
            let r = planners.fly(kind, &g.scenario, &g.world, None).unwrap();
            proptest::prop_assert!(within_limits(&r, &g.scenario.uav).is_ok(), "{:?}", within_limits(&r, &g.scenario.uav));
            proptest::prop_assert_eq!(r.moving.len(), g.scenario.moving.len());
            for t in &r.moving {
                proptest::prop_assert_eq!(t.x.len(), r.trajectory.len());
            }
            if r.failure_mode == Some(fuzzypilot_sim::FailureMode::Moving) {
                proptest::prop_assert_eq!(r.outcome, Outcome::Collision);
                proptest::prop_assert_eq!(r.min_moving_clearance_m, Some(0.0));
            }
        }
    }
}

//! Moving obstacles with known answers (issue 25): a head-on course and a right-angle crossing
//! that a straight flight meets at a computable time, a faster pursuer that catches it at the
//! right step, a fast obstacle that a point test would miss, the reflection at the border, the
//! random walk's determinism, what the sensor reports of a moving shape, and every bad input
//! named by its field's path.

use fuzzypilot_sim::{
    Command, FailureMode, FlightConfig, FlightResult, MemoryConfig, MemoryModel, Observation,
    Outcome, Planner, Scenario, SensorNeeds, Threats, Uncertainty, World, fly, fly_uncertain,
    fly_with_memory,
};

/// Holds its start heading and speed, and may ask for a memory.
struct Straight {
    memory: bool,
}
impl Planner for Straight {
    fn name(&self) -> &str {
        "straight"
    }
    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: self.memory,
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

/// A 1 km map, the vehicle at (100, 500) heading east at 6.5 m/s, the target at (900, 500).
fn scene(moving: &str) -> Scenario {
    Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 1000, "height_m": 1000}}, "moving": [{moving}],
        "start": {{"x": 100, "y": 500, "heading_deg": 0, "speed_mps": 6.5}},
        "targets": [{{"x": 900, "y": 500}}]}}"#
    ))
    .unwrap()
}

fn straight(s: &Scenario) -> FlightResult {
    fly(
        s,
        &World::build(s),
        &mut Straight { memory: false },
        &FlightConfig::default(),
    )
    .unwrap()
}

/// The flight ends on a moving obstacle at the first step whose end is at or past `t_hit`.
fn assert_hit_at(r: &FlightResult, t_hit: f64) {
    assert_eq!(r.outcome, Outcome::Collision, "{r:?}");
    assert_eq!(r.failure_mode, Some(FailureMode::Moving));
    assert_eq!(r.min_moving_clearance_m, Some(0.0));
    let step = (t_hit / 0.05).ceil();
    assert_eq!(r.steps as f64, step, "contact at {t_hit} s");
}

#[test]
fn a_head_on_obstacle_is_hit_when_the_gap_closes() {
    // Gap 300 - 10 m closing at 6.5 + 5 m/s.
    let s = scene(
        r#"{"circle_m": 10, "start": [400, 500], "motion": {"constant": {"velocity": [-5, 0]}}}"#,
    );
    assert_hit_at(&straight(&s), 290.0 / 11.5);
}

#[test]
fn a_crossing_obstacle_is_hit_where_the_routes_meet() {
    // The vehicle reaches x = 360 at 40 s; the disc (radius 10) reaches y = 490 at 40 s, but
    // touches the vehicle's line before the vehicle is under it: solve the contact exactly.
    let s = scene(
        r#"{"circle_m": 10, "start": [360, 410], "motion": {"constant": {"velocity": [0, 2]}}}"#,
    );
    // |(100 + 6.5 t - 360, 500 - 410 - 2 t)| = 10: the first root.
    let (a, b, c) = (
        6.5f64 * 6.5 + 4.0,
        2.0 * (-260.0 * 6.5 - 90.0 * 2.0),
        260.0f64 * 260.0 + 8100.0 - 100.0,
    );
    let t = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert!((t - 40.0).abs() < 3.0, "{t}");
    assert_hit_at(&straight(&s), t);
}

#[test]
fn a_faster_pursuer_catches_the_vehicle_at_the_right_step() {
    // Behind it on its line: 50 - 5 m closing at 10 - 6.5 m/s.
    let s =
        scene(r#"{"circle_m": 5, "start": [50, 500], "motion": {"pursuit": {"speed_mps": 10}}}"#);
    assert_hit_at(&straight(&s), 45.0 / 3.5);
    // A slower one never does.
    let s =
        scene(r#"{"circle_m": 5, "start": [50, 500], "motion": {"pursuit": {"speed_mps": 6}}}"#);
    let r = straight(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    // It falls back by 0.5 m/s from a 45 m gap.
    assert!(
        (r.min_moving_clearance_m.unwrap() - 45.0).abs() < 1e-6,
        "{r:?}"
    );
}

#[test]
fn a_fast_obstacle_cannot_jump_over_the_vehicle_between_steps() {
    // A 2 m disc at 400 m/s moves 20 m a step, ten times its diameter: it crosses the
    // vehicle's line between two poses, and only the swept test sees the contact.
    let s = scene(
        // At 1.225 s, between two steps, the disc is on the vehicle's line (y = 500) and at the
        // vehicle's x (100 + 6.5 * 1.225); at the steps before and after it is 10 m away.
        r#"{"circle_m": 2, "start": [107.9625, 10], "motion": {"constant": {"velocity": [0, 400]}}}"#,
    );
    let r = straight(&s);
    assert_eq!(r.failure_mode, Some(FailureMode::Moving), "{:?}", r.outcome);
    // No recorded pose lies within the disc: a test of poses alone would have missed it.
    let tr = &r.moving[0];
    for k in 0..r.trajectory.len() {
        let d = (r.trajectory.x[k] - tr.x[k]).hypot(r.trajectory.y[k] - tr.y[k]);
        assert!(d > 2.0, "pose {k} is {d} m from the centre");
    }
}

#[test]
fn tracks_are_aligned_with_the_trajectory_and_reflect_at_the_border() {
    let s = scene(
        r#"{"circle_m": 10, "start": [900, 100], "motion": {"constant": {"velocity": [20, 0]}}}"#,
    );
    let r = straight(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    let tr = &r.moving[0];
    assert_eq!(tr.x.len(), r.trajectory.len());
    // Its edge reaches x = 1000 at 4.5 s, then it comes back: at t it is at 990 - 20 (t - 4.5)
    // until its edge reaches x = 0 at 53.5 s, and from there 10 + 20 (t - 53.5).
    for (k, &t) in r.trajectory.t.iter().enumerate() {
        let want = match t {
            t if t <= 4.5 => 900.0 + 20.0 * t,
            t if t <= 53.5 => 990.0 - 20.0 * (t - 4.5),
            t if t <= 102.5 => 10.0 + 20.0 * (t - 53.5),
            _ => break,
        };
        assert!(
            (tr.x[k] - want).abs() < 1e-6,
            "t = {t}: {} vs {want}",
            tr.x[k]
        );
        assert_eq!(tr.y[k], 100.0);
    }
}

#[test]
fn a_patrol_visits_its_points_and_stops_at_the_last_without_loop() {
    let s = scene(
        r#"{"vertices": [[-5,-5],[5,-5],[5,5],[-5,5]], "start": [500, 100],
            "motion": {"waypoints": {"points": [[600, 100], [600, 200]], "speed_mps": 10}}}"#,
    );
    let mut th = Threats::new(&s);
    let at = |th: &Threats| (th.position(0).x, th.position(0).y);
    for _ in 0..200 {
        th.step(0.05, [0.0, 0.0].into()); // 10 s: the first point
    }
    let (x, y) = at(&th);
    assert!(
        (x - 600.0).abs() < 1e-9 && (y - 100.0).abs() < 1e-9,
        "{x} {y}"
    );
    for _ in 0..400 {
        th.step(0.05, [0.0, 0.0].into()); // 20 s more: stopped at the last
    }
    assert_eq!(at(&th), (600.0, 200.0));
}

#[test]
fn the_random_walk_is_determined_by_its_seed() {
    let walk = |seed: u64| {
        let s = scene(&format!(
            r#"{{"circle_m": 10, "start": [500, 800],
                "motion": {{"random_walk": {{"speed_mps": 5, "turn_sigma_deg": 30, "seed": {seed}}}}}}}"#
        ));
        let mut th = Threats::new(&s);
        (0..2000)
            .map(|_| {
                th.step(0.05, [0.0, 0.0].into());
                (th.position(0).x, th.position(0).y)
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(walk(3), walk(3));
    assert_ne!(walk(3), walk(4));
    // 100 s at 5 m/s stays on the map and moves 0.25 m a step.
    let w = walk(3);
    for p in w.windows(2) {
        let d = (p[1].0 - p[0].0).hypot(p[1].1 - p[0].1);
        assert!(d <= 0.25 + 1e-9, "{d}");
        assert!(p[1].0 >= 10.0 && p[1].0 <= 990.0 && p[1].1 >= 10.0 && p[1].1 <= 990.0);
    }
}

#[test]
fn the_sensor_reports_a_moving_shape_in_view_and_the_paper_memory_keeps_its_trail() {
    // A disc crossing ahead and to the right (in view from about 20 s to 26 s, never nearer
    // than 23 m): it is sensed and, in the paper's memory, stays.
    let s = scene(
        r#"{"circle_m": 8, "start": [260, 400], "motion": {"constant": {"velocity": [0, 3]}}}"#,
    );
    let cfg = FlightConfig {
        time_limit_s: Some(40.0),
        ..FlightConfig::default()
    };
    let mut p = Straight { memory: true };
    let (_, paper) = fly_with_memory(&s, &World::build(&s), &mut p, &cfg).unwrap();
    assert!(paper.n_known() > 20, "{}", paper.n_known());
    // Behind the vehicle it is never seen.
    let behind = scene(
        r#"{"circle_m": 8, "start": [60, 440], "motion": {"constant": {"velocity": [0, 3]}}}"#,
    );
    let (_, m) = fly_with_memory(&behind, &World::build(&behind), &mut p, &cfg).unwrap();
    assert_eq!(m.n_known(), 0);
    // The log-odds memory forgets the cells the disc has left.
    let u = Uncertainty {
        memory: MemoryConfig {
            model: MemoryModel::LogOdds,
            ..MemoryConfig::default()
        },
        ..Uncertainty::default()
    };
    let (_, lo) = fly_uncertain(&s, &World::build(&s), &mut p, &cfg, &u, 0).unwrap();
    eprintln!("known: paper {} log-odds {}", paper.n_known(), lo.n_known());
    assert!(
        lo.n_known() < paper.n_known() / 2,
        "{} vs {}",
        lo.n_known(),
        paper.n_known()
    );
}

fn error(moving: &str) -> String {
    Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 1000, "height_m": 1000}}, "moving": [{moving}],
        "start": {{"x": 100, "y": 500}}, "targets": [{{"x": 900, "y": 500}}]}}"#
    ))
    .unwrap_err()
    .to_string()
}

#[test]
fn bad_moving_obstacles_are_named_by_their_field_path() {
    let c = r#""circle_m": 10, "start": [500, 500]"#;
    let cases = [
        (
            format!(r#"{{{c}, "motion": {{"constant": {{"velocity": [1e999, 0]}}}}}}"#),
            "moving[0].motion.constant.velocity",
        ),
        (
            format!(r#"{{{c}, "motion": {{"pursuit": {{"speed_mps": -3}}}}}}"#),
            "moving[0].motion.pursuit.speed_mps: must not be negative, got -3",
        ),
        (
            format!(r#"{{{c}, "motion": {{"waypoints": {{"points": [[1, 1]], "speed_mps": 3}}}}}}"#),
            "moving[0].motion.waypoints.points: a patrol needs at least two waypoints, got 1",
        ),
        (
            format!(r#"{{{c}, "motion": {{"teleport": {{}}}}}}"#),
            "moving[0].motion: unknown variant `teleport`",
        ),
        (
            r#"{"vertices": [[0,0],[1,1],[2,2]], "start": [500, 500], "motion": {"pursuit": {"speed_mps": 3}}}"#.into(),
            "moving[0].vertices: degenerate polygon (zero area)",
        ),
        (
            r#"{"circle_m": 10, "start": [1500, 500], "motion": {"pursuit": {"speed_mps": 3}}}"#.into(),
            "moving[0].start: (1500, 500) is off the map",
        ),
        (
            r#"{"circle_m": 10, "vertices": [[0,0],[1,0],[0,1]], "start": [500, 500], "motion": {"pursuit": {"speed_mps": 3}}}"#.into(),
            "moving[0]: give exactly one shape",
        ),
        (
            r#"{"circle_m": 30, "start": [110, 500], "motion": {"pursuit": {"speed_mps": 3}}}"#.into(),
            "start (100, 500) is inside a moving obstacle at t = 0",
        ),
    ];
    for (m, want) in cases {
        let e = error(&m);
        assert!(e.contains(want), "{m}\n  gave: {e}\n  want: {want}");
    }
    // A second obstacle is named by its index.
    let e = error(&format!(
        r#"{{{c}, "motion": {{"pursuit": {{"speed_mps": 3}}}}}}, {{{c}, "motion": {{"pursuit": {{"speed_mps": "fast"}}}}}}"#
    ));
    assert!(
        e.starts_with("moving[1].motion.pursuit.speed_mps: invalid type"),
        "{e}"
    );
}

#[test]
fn a_static_scenario_writes_no_moving_fields() {
    let s = scene("");
    assert!(!s.to_json().contains("moving"));
    let r = straight(&s);
    let json = serde_json::to_string(&r).unwrap();
    assert!(!json.contains("moving"), "{json}");
}

#[test]
fn the_tracker_estimates_a_threat_velocity_from_sensed_cells_alone() {
    use fuzzypilot_baselines::{Tracker, TrackerConfig, View};
    // The sensor's report of a disc moving at (1.5, -2) m/s, wholly in view of a vehicle at
    // (100, 500) facing east: the tracker sees only those cells.
    let s = scene(
        r#"{"circle_m": 8, "start": [130, 520], "motion": {"constant": {"velocity": [1.5, -2]}}}"#,
    );
    let mut threats = Threats::new(&s);
    let view = View {
        pos: [100.0, 500.0].into(),
        heading: 0.0,
        r_s: 50.0,
        fov_half: std::f64::consts::FRAC_PI_2,
    };
    let mut tracker = Tracker::new(TrackerConfig::default());
    let mut cells = Vec::new();
    for k in 0..60 {
        cells.clear();
        threats.cells_in_view(view.pos, view.heading, view.r_s, view.fov_half, &mut cells);
        tracker.update(k as f64 * 0.05, &cells, view);
        threats.step(0.05, view.pos);
    }
    let (disc,) = (&tracker.clusters()[0],);
    assert_eq!(tracker.clusters().len(), 1);
    let v = tracker.reported_velocity(disc);
    // Cells move in whole cells: within a quarter of a metre per second.
    assert!((v.x - 1.5).abs() < 0.25 && (v.y + 2.0).abs() < 0.25, "{v}");
}

//! Behaviour of whole flights: limits, straight lines, U-turns, targets, redefinition.

use fuzzypilot_baselines::{ApfConfig, ApfPlanner};
use fuzzypilot_sim::{
    Density, FlcPlanner, FlightConfig, GeneratorConfig, Outcome, Planner, RouteConfig, Scenario,
    Target, World, c_pocket, fly, fly_with_memory, generate,
};

mod common;
use common::{assert_limits, rect, scenario};

fn flc(s: &Scenario) -> fuzzypilot_sim::FlightResult {
    fly(
        s,
        &World::build(s),
        &mut FlcPlanner::paper(),
        &FlightConfig::default(),
    )
    .unwrap()
}

/// The FLC with the route extension on (`[flc_route] enabled = true`).
fn routed() -> FlcPlanner {
    FlcPlanner::paper()
        .with_route(RouteConfig {
            enabled: true,
            ..RouteConfig::default()
        })
        .unwrap()
}

fn flc_routed(s: &Scenario) -> fuzzypilot_sim::FlightResult {
    fly(s, &World::build(s), &mut routed(), &FlightConfig::default()).unwrap()
}

#[test]
fn straight_flight_distance_is_the_line_less_the_target_radius() {
    let s = scenario(
        "",
        r#"{"x": 100, "y": 700, "heading_deg": 0, "speed_mps": 10}"#,
        r#"{"x": 1300, "y": 700}"#,
    );
    let r = flc(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    assert!((r.distance_m - 1190.0).abs() < 0.6, "{}", r.distance_m);
    assert!(r.control_effort < 1e-20);
    assert_limits(&r, &s);
}

#[test]
fn u_turn_to_a_target_behind_keeps_every_limit() {
    let s = scenario(
        "",
        r#"{"x": 700, "y": 700, "heading_deg": 0, "speed_mps": 10}"#,
        r#"{"x": 200, "y": 700}"#,
    );
    let r = flc(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    assert!(r.trajectory.turn_rate_rad_s.iter().any(|w| w.abs() > 0.5));
    assert_limits(&r, &s);
}

#[test]
fn several_targets_are_visited_in_order() {
    let s = scenario(
        "",
        r#"{"x": 100, "y": 100, "heading_deg": 45}"#,
        r#"{"x": 600, "y": 600}, {"x": 1200, "y": 200}, {"x": 300, "y": 1200}"#,
    );
    let r = flc(&s);
    assert_eq!((r.outcome, r.targets_reached), (Outcome::Reached, 3));
    let t = &r.trajectory;
    let near = |x: f64, y: f64| {
        (0..t.len())
            .position(|k| ((t.x[k] - x).powi(2) + (t.y[k] - y).powi(2)).sqrt() <= 10.0)
            .unwrap()
    };
    assert!(near(600.0, 600.0) < near(1200.0, 200.0) && near(1200.0, 200.0) < near(300.0, 1200.0));
}

#[test]
fn a_moving_target_is_caught_and_retasking_changes_course() {
    let mut s = scenario(
        "",
        r#"{"x": 100, "y": 100, "heading_deg": 0}"#,
        r#"{"x": 1000, "y": 300}"#,
    );
    s.targets[0] = Target {
        x: 1000.0,
        y: 300.0,
        vx_mps: 0.0,
        vy_mps: 2.0,
    };
    let r = flc(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    let k = r.trajectory.len() - 1;
    assert!((r.trajectory.y[k] - (300.0 + 2.0 * r.time_s)).abs() <= 10.5);
    let mut s = scenario(
        "",
        r#"{"x": 100, "y": 100, "heading_deg": 0}"#,
        r#"{"x": 1400, "y": 100}"#,
    );
    s.retask = vec![fuzzypilot_sim::Retask {
        t_s: 30.0,
        targets: vec![Target::at(100.0, 1400.0)],
    }];
    let r = flc(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    let k = r.trajectory.len() - 1;
    assert!((r.trajectory.x[k] - 100.0).abs() < 11.0 && (r.trajectory.y[k] - 1400.0).abs() < 11.0);
}

/// Two 40 m thick walls across the direct line with a gap from `lo` to `hi` (y); the FLC
/// flies it once. Returns where it crossed the walls' line (y) and whether its memory closed
/// the gap.
fn gap_flight(lo: f64, hi: f64) -> (fuzzypilot_sim::FlightResult, f64, bool) {
    let obs = format!(
        "{}, {}",
        rect(600.0, 400.0, 640.0, lo),
        rect(600.0, hi, 640.0, 1100.0)
    );
    let s = scenario(
        &obs,
        r#"{"x": 100, "y": 750, "heading_deg": 0}"#,
        r#"{"x": 1300, "y": 750}"#,
    );
    let (r, mem) = fly_with_memory(
        &s,
        &World::build(&s),
        &mut FlcPlanner::paper(),
        &FlightConfig::default(),
    )
    .unwrap();
    let t = &r.trajectory;
    let crossing = t.y[(0..t.len()).find(|&k| t.x[k] >= 620.0).unwrap()];
    let closed = (lo as i64 + 1..hi as i64).all(|j| (600..640).any(|i| mem.is_obstacle(i, j)));
    (r, crossing, closed)
}

#[test]
fn two_obstacles_20m_apart_are_flown_around_as_one() {
    // A 20 m gap on the direct line; r_f = 25 m closes it.
    let (r, y, closed) = gap_flight(740.0, 760.0);
    assert_eq!(r.outcome, Outcome::Reached);
    assert!(
        !(400.0..=1100.0).contains(&y),
        "went through the gap at y = {y}"
    );
    assert!(closed, "gap not closed in memory");
}

#[test]
fn a_40m_gap_stays_open_and_is_flown_through() {
    let (r, y, closed) = gap_flight(730.0, 770.0);
    assert!(!closed, "a 40 m gap was closed");
    assert_eq!(r.outcome, Outcome::Reached);
    assert!(y > 730.0 && y < 770.0, "y = {y}");
}

/// The large pocket: 600 m wide, 100 m deep (docs/simulation.md's table, last column).
fn large_c_pocket() -> Scenario {
    c_pocket(600.0, 100.0)
}

#[test]
fn flc_escapes_a_c_pocket_wider_than_twice_r_f_entered_head_on() {
    // 60 m wide: redefinition (r_f = 25 m) cannot close the mouth from outside, so the vehicle
    // ventures in (the paper's "large enough to venture into"), turns at the back wall and
    // flies out and around. `examples/pocket.rs` maps which sizes are escaped.
    let s = c_pocket(60.0, 100.0);
    let r = flc(&s);
    assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.outcome);
    assert!(
        r.trajectory.x.iter().any(|x| *x > 960.0),
        "never went deep into the pocket"
    );
    assert_limits(&r, &s);
}

#[test]
fn the_paper_flc_patrols_a_large_c_pocket_until_the_stuck_rule_ends_it() {
    // The known gap of the paper's controller (docs/simulation.md): the 600 m mouth is far
    // wider than redefinition can close, and the target behind the back wall pulls it back in.
    let s = large_c_pocket();
    let r = flc(&s);
    assert_eq!(r.outcome, Outcome::Stuck, "{:?}", r.outcome);
    assert!(r.trajectory.x.iter().any(|x| *x > 880.0));
    assert!(
        r.trajectory.x.iter().all(|x| *x < 1000.0),
        "it left the pocket"
    );
}

#[test]
fn flc_with_the_route_escapes_a_large_c_pocket_entered_head_on() {
    let s = large_c_pocket();
    let r = flc_routed(&s);
    assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.outcome);
    assert!(
        r.trajectory.x.iter().any(|x| *x > 880.0),
        "never entered the pocket"
    );
    assert_limits(&r, &s);
}

#[test]
fn flc_with_the_route_escapes_pockets_of_every_width_from_55_to_600_m() {
    // The band the paper's FLC escapes alone is 50-65 m (examples/pocket.rs).
    for (mouth, depth) in [(55.0, 200.0), (80.0, 100.0), (150.0, 60.0), (300.0, 200.0)] {
        let s = c_pocket(mouth, depth);
        let r = flc_routed(&s);
        assert_eq!(r.outcome, Outcome::Reached, "{mouth} x {depth} m");
        assert!(r.trajectory.x.iter().any(|x| *x > 900.0 + depth / 2.0));
        assert_limits(&r, &s);
    }
}

#[test]
fn the_route_changes_nothing_while_the_target_is_in_sight() {
    // Open sky, and a block beside the line that is sensed but never hides the target: the
    // inputs are the paper's, bit for bit.
    for obstacles in ["".to_string(), rect(600.0, 740.0, 700.0, 900.0)] {
        let s = scenario(
            &obstacles,
            r#"{"x": 100, "y": 700, "heading_deg": 0, "speed_mps": 10}"#,
            r#"{"x": 1300, "y": 700}"#,
        );
        let world = World::build(&s);
        let fc = FlightConfig::default();
        let (a, mem) = fly_with_memory(&s, &world, &mut FlcPlanner::paper(), &fc).unwrap();
        let mut p = routed();
        let b = fly(&s, &world, &mut p, &fc).unwrap();
        assert_eq!(a.trajectory, b.trajectory);
        assert_eq!(mem.n_known() > 0, !obstacles.is_empty());
        assert_eq!(p.route().unwrap().waypoints().len(), 1);
    }
}

#[test]
fn the_route_keeps_targets_in_order_a_moving_target_and_retasking() {
    let s = scenario(
        &rect(700.0, 300.0, 760.0, 1100.0),
        r#"{"x": 100, "y": 700, "heading_deg": 0}"#,
        r#"{"x": 1200, "y": 700}, {"x": 300, "y": 1300}"#,
    );
    let r = flc_routed(&s);
    assert_eq!((r.outcome, r.targets_reached), (Outcome::Reached, 2));
    assert_limits(&r, &s);
    let mut s = scenario(
        &rect(700.0, 300.0, 760.0, 1100.0),
        r#"{"x": 100, "y": 700, "heading_deg": 0}"#,
        r#"{"x": 1200, "y": 700}"#,
    );
    s.targets[0].vy_mps = 1.5;
    s.retask = vec![fuzzypilot_sim::Retask {
        t_s: 60.0,
        targets: vec![Target::at(200.0, 1400.0)],
    }];
    let r = flc_routed(&s);
    assert_eq!(r.outcome, Outcome::Reached);
    let k = r.trajectory.len() - 1;
    assert!((r.trajectory.x[k] - 200.0).abs() < 11.0 && (r.trajectory.y[k] - 1400.0).abs() < 11.0);
}

#[test]
fn apf_is_trapped_in_the_c_pocket_and_reports_a_failure() {
    let s = large_c_pocket();
    let mut apf = ApfPlanner::new(ApfConfig::default()).unwrap();
    assert_eq!(apf.name(), "apf");
    let r = fly(&s, &World::build(&s), &mut apf, &FlightConfig::default()).unwrap();
    assert!(
        matches!(
            r.outcome,
            Outcome::Stuck | Outcome::Timeout | Outcome::Collision
        ),
        "{:?}",
        r.outcome
    );
}

#[test]
fn apf_reaches_an_open_target() {
    let s = scenario(
        &rect(600.0, 100.0, 700.0, 500.0),
        r#"{"x": 100, "y": 750, "heading_deg": 0}"#,
        r#"{"x": 1300, "y": 750}"#,
    );
    let r = fly(
        &s,
        &World::build(&s),
        &mut ApfPlanner::new(ApfConfig::default()).unwrap(),
        &FlightConfig::default(),
    )
    .unwrap();
    assert_eq!(r.outcome, Outcome::Reached);
    assert_limits(&r, &s);
}

#[test]
fn an_empty_memory_remembers_nothing_in_any_world() {
    let s = large_c_pocket();
    let w = World::build(&s);
    let m = fuzzypilot_sim::MemoryMap::empty();
    let pos = fuzzypilot_sim::math::Point::new(950.0, 750.0);
    assert!(m.nearest_in_view(&w, pos, 0.0, 50.0, 1.5).is_none());
    assert!(!m.is_obstacle(950, 750));
    assert_eq!(m.n_known(), 0);
    assert!(m.redefined_cells().is_empty());
}

#[test]
fn the_tie_break_rules_turn_away_from_a_wall_square_ahead() {
    // Simple environment 191 of seed 0: the vehicle starts 50 m from a wall square to its
    // heading; the paper's FLC flies into it (the opposite turns cancel), the tie-break file's
    // added rules turn it to the target's side.
    use fuzzypilot_sim::{Density, GeneratorConfig, UavParams, env_seed, generate};
    let g = generate(
        Density::Simple,
        env_seed(0, Density::Simple, 191),
        &GeneratorConfig::default(),
        &UavParams::default(),
    )
    .unwrap();
    let cfg = FlightConfig::default();
    let paper = fly(&g.scenario, &g.world, &mut FlcPlanner::paper(), &cfg).unwrap();
    assert_eq!(paper.outcome, Outcome::Collision);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/flc_tiebreak.fll");
    let fis = fuzzypilot_fuzzy::load(std::path::Path::new(path)).unwrap();
    assert_eq!(fis.rule_blocks[0].rules.len(), 46);
    let engine = std::sync::Arc::new(fuzzypilot_fuzzy::Engine::new(fis).unwrap());
    let tie = fly(
        &g.scenario,
        &g.world,
        &mut FlcPlanner::new(engine).unwrap(),
        &cfg,
    )
    .unwrap();
    assert_eq!(tie.outcome, Outcome::Reached);
}

/// The APF with every cell in view listed: its own radius left at the default.
struct EveryCell(ApfPlanner);

impl Planner for EveryCell {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn needs(&self) -> fuzzypilot_sim::SensorNeeds {
        self.0.needs()
    }
    fn command(&mut self, obs: &fuzzypilot_sim::Observation<'_>) -> fuzzypilot_sim::Command {
        self.0.command(obs)
    }
}

#[test]
fn apf_flies_the_same_with_the_visible_list_cut_at_rho0_as_with_every_cell_in_view() {
    let cfg = FlightConfig {
        record: true,
        ..FlightConfig::default()
    };
    let uav = fuzzypilot_sim::UavParams::default();
    let mut scenes = vec![large_c_pocket()];
    for (d, seed) in [(Density::Moderate, 3), (Density::Complex, 4)] {
        scenes.push(
            generate(d, seed, &GeneratorConfig::default(), &uav)
                .unwrap()
                .scenario,
        );
    }
    for s in &scenes {
        let w = World::build(s);
        let mut apf = ApfPlanner::new(ApfConfig::default()).unwrap();
        assert_eq!(apf.visible_within(), ApfConfig::default().rho0_m);
        let cut = fly(s, &w, &mut apf, &cfg).unwrap();
        let mut every = EveryCell(ApfPlanner::new(ApfConfig::default()).unwrap());
        assert!(every.visible_within().is_infinite());
        let all = fly(s, &w, &mut every, &cfg).unwrap();
        assert_eq!(cut, all);
        assert!(cut.steps > 100, "a real flight: {} steps", cut.steps);
    }
}

/// Records the farthest visible cell any observation listed.
struct Farthest {
    within: f64,
    farthest: f64,
    listed: usize,
}

impl Planner for Farthest {
    fn name(&self) -> &str {
        "farthest"
    }
    fn needs(&self) -> fuzzypilot_sim::SensorNeeds {
        fuzzypilot_sim::SensorNeeds {
            memory: false,
            visible: true,
        }
    }
    fn visible_within(&self) -> f64 {
        self.within
    }
    fn command(&mut self, obs: &fuzzypilot_sim::Observation<'_>) -> fuzzypilot_sim::Command {
        for q in obs.visible {
            self.farthest = self.farthest.max((*q - obs.state.pos).norm());
        }
        self.listed += obs.visible.len();
        fuzzypilot_sim::Command {
            speed: obs.params.v_max,
            heading: obs.state.heading,
        }
    }
}

#[test]
fn a_planner_s_visible_radius_keeps_farther_cells_out_of_its_list() {
    // Straight at a wall: the cells come into view at 50 m and are passed until impact.
    let s = scenario(
        &rect(600.0, 100.0, 700.0, 1400.0),
        r#"{"x": 100, "y": 750, "heading_deg": 0}"#,
        r#"{"x": 1300, "y": 750}"#,
    );
    let w = World::build(&s);
    let far = |within| {
        let mut p = Farthest {
            within,
            farthest: 0.0,
            listed: 0,
        };
        fly(&s, &w, &mut p, &FlightConfig::default()).unwrap();
        (p.farthest, p.listed)
    };
    let (all, n_all) = far(f64::INFINITY);
    let (cut, n_cut) = far(20.0);
    assert!(all > 45.0 && all <= 50.0, "every cell in range: {all}");
    assert!(
        cut < 20.0 && cut > 15.0,
        "only those nearer than 20 m: {cut}"
    );
    assert!(n_cut > 0 && n_cut < n_all, "{n_cut} of {n_all}");
    // A radius that is NaN or negative lists nothing (not the cells within |r|).
    assert_eq!(far(-20.0).1, 0);
    assert_eq!(far(f64::NAN).1, 0);
}

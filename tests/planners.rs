//! The local planners beyond the paper (DWA, VFH+, TangentBug) on hand-made scenes: an open
//! flight, a wall, the vehicle's limits, the 20 m gap, and each method's known character in a
//! deep C pocket.

use fuzzypilot_baselines::{
    DwaConfig, DwaPlanner, TangentBugConfig, TangentBugPlanner, VfhConfig, VfhPlanner,
};
use fuzzypilot_sim::{
    FlightConfig, FlightResult, Outcome, Planner, Scenario, World, c_pocket, fly,
};

mod common;
use common::{assert_limits, rect, scenario};

fn planners() -> Vec<Box<dyn Planner>> {
    vec![
        Box::new(DwaPlanner::new(DwaConfig::default()).unwrap()),
        Box::new(VfhPlanner::new(VfhConfig::default()).unwrap()),
        Box::new(TangentBugPlanner::new(TangentBugConfig::default()).unwrap()),
    ]
}

fn fly_rec(s: &Scenario, p: &mut dyn Planner) -> FlightResult {
    fly(s, &World::build(s), p, &FlightConfig::default()).unwrap()
}

#[test]
fn each_flies_straight_to_an_open_target() {
    let s = scenario(
        "",
        r#"{"x": 100, "y": 750, "heading_deg": 0}"#,
        r#"{"x": 1300, "y": 750}"#,
    );
    for mut p in planners() {
        let r = fly_rec(&s, p.as_mut());
        assert_eq!(r.outcome, Outcome::Reached, "{}", p.name());
        // The line less the target radius, plus the speed-up: no wandering.
        assert!(r.distance_m < 1200.0, "{}: {}", p.name(), r.distance_m);
        let t = &r.trajectory;
        assert!(
            t.y.iter().all(|y| (y - 750.0).abs() < 1e-6),
            "{} left the line",
            p.name()
        );
        assert_limits(&r, &s);
    }
}

#[test]
fn each_flies_around_a_wall_within_its_limits() {
    let s = scenario(
        &rect(600.0, 550.0, 650.0, 950.0),
        r#"{"x": 100, "y": 760, "heading_deg": 0}"#,
        r#"{"x": 1300, "y": 750}"#,
    );
    for mut p in planners() {
        let r = fly_rec(&s, p.as_mut());
        assert_eq!(r.outcome, Outcome::Reached, "{}: {:?}", p.name(), r.outcome);
        assert!(r.distance_m > 1200.0, "{}: {}", p.name(), r.distance_m);
        assert!(r.min_clearance_m > 0.0);
        assert_limits(&r, &s);
    }
}

/// Two 40 m thick walls across the direct line with a gap from `lo` to `hi` (y).
fn gap_scene(lo: f64, hi: f64) -> Scenario {
    let obs = format!(
        "{}, {}",
        rect(600.0, 400.0, 640.0, lo),
        rect(600.0, hi, 640.0, 1100.0)
    );
    scenario(
        &obs,
        r#"{"x": 100, "y": 750, "heading_deg": 0}"#,
        r#"{"x": 1300, "y": 750}"#,
    )
}

#[test]
fn none_flies_through_a_20m_gap() {
    // Two 40 m thick walls across the direct line, 20 m apart: each planner's safety radius
    // (r_f / 2 = 12.5 m) closes the gap as the FLC's redefinition does.
    let s = gap_scene(740.0, 760.0);
    for mut p in planners() {
        let r = fly_rec(&s, p.as_mut());
        let t = &r.trajectory;
        let through = (0..t.len())
            .any(|k| t.x[k] >= 600.0 && t.x[k] <= 640.0 && t.y[k] > 740.0 && t.y[k] < 760.0);
        assert!(
            !through,
            "{} flew through the gap ({:?})",
            p.name(),
            r.outcome
        );
        assert_ne!(r.outcome, Outcome::Collision, "{}", p.name());
        eprintln!("{}: {:?} {:.0} m", p.name(), r.outcome, r.distance_m);
    }
}

#[test]
fn a_40m_gap_is_flown_through() {
    // 40 m leaves 15 m beyond both safety radii: the gap is the shortest way, and taken.
    let s = gap_scene(730.0, 770.0);
    for mut p in planners() {
        let r = fly_rec(&s, p.as_mut());
        assert_eq!(r.outcome, Outcome::Reached, "{}", p.name());
        assert!(r.distance_m < 1200.0, "{}: {}", p.name(), r.distance_m);
    }
}

/// The deep pocket: 300 m wide, 400 m deep, entered head-on with the target behind it.
fn deep_pocket() -> Scenario {
    c_pocket(300.0, 400.0)
}

#[test]
fn dwa_without_memory_is_trapped_in_a_deep_c_pocket() {
    let s = deep_pocket();
    let r = fly_rec(&s, &mut DwaPlanner::new(DwaConfig::default()).unwrap());
    // Trapped: it patrols the pocket until the stuck rule or the time limit ends the flight.
    assert!(
        matches!(r.outcome, Outcome::Stuck | Outcome::Timeout),
        "{:?}",
        r.outcome
    );
    // It went in to the back wall and never got behind the pocket (x > 1350 m).
    let t = &r.trajectory;
    assert!(t.x.iter().any(|x| *x > 1200.0), "never went deep");
    assert!(t.x.iter().all(|x| *x < 1350.0), "got behind the pocket");
    assert_limits(&r, &s);
}

#[test]
fn tangentbug_follows_the_boundary_out_of_the_same_pocket() {
    let s = deep_pocket();
    let r = fly_rec(
        &s,
        &mut TangentBugPlanner::new(TangentBugConfig::default()).unwrap(),
    );
    assert_eq!(r.outcome, Outcome::Reached);
    let t = &r.trajectory;
    // In to the back wall (x = 1300 m, grown by 12.5 m), out through the mouth, around.
    assert!(t.x.iter().any(|x| *x > 1250.0));
    let deep = t.x.iter().position(|x| *x > 1250.0).unwrap();
    assert!(
        t.x[deep..].iter().any(|x| *x < 900.0),
        "never left through the mouth"
    );
    assert!(r.min_clearance_m > 2.0, "{}", r.min_clearance_m);
    assert_limits(&r, &s);
}

#[test]
fn vfh_keeps_its_histogram_grid_and_is_deterministic() {
    let s = deep_pocket();
    let a = fly_rec(&s, &mut VfhPlanner::new(VfhConfig::default()).unwrap());
    let b = fly_rec(&s, &mut VfhPlanner::new(VfhConfig::default()).unwrap());
    assert_eq!(a.trajectory.x, b.trajectory.x);
    assert_eq!(a.outcome, b.outcome);
    assert_limits(&a, &s);
}

//! Maps that leave no way through end every flight in a named outcome, never a hang: random
//! small maps up to nearly all blocked, a start and a goal kept free, every planner (issue 28).

use std::path::Path;

use fuzzypilot::maps_study::{MapRunSpec, ProblemSelect, run_problem};
use fuzzypilot::{PlannerKind, Planners, StudyConfig};
use fuzzypilot_sim::maps::{parse_movingai, parse_scen};
use fuzzypilot_sim::{FailureMode, Outcome};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// An 8 x 8 map from `blocked` (row-major, 64 cells), with the cells of the start (1, 1) and the
/// goal (6, 6) kept free.
fn map_text(blocked: &[bool]) -> String {
    let mut rows = String::new();
    for j in 0..8 {
        for i in 0..8 {
            let free = (i, j) == (1, 1) || (i, j) == (6, 6);
            rows.push(if blocked[j * 8 + i] && !free {
                '@'
            } else {
                '.'
            });
        }
        rows.push('\n');
    }
    format!("type octile\nheight 8\nwidth 8\nmap\n{rows}")
}

fn fly_all(blocked: &[bool]) -> Vec<fuzzypilot::MapRow> {
    let path = Path::new("random.map");
    let map = parse_movingai(path, &map_text(blocked)).unwrap();
    let scen = "version 1\n0\trandom.map\t8\t8\t1\t1\t6\t6\t7.1\n";
    let problems = parse_scen(Path::new("random.map.scen"), scen, &map).unwrap();
    let mut cfg = StudyConfig::default();
    // A flight that cannot get through ends by its stuck window or this limit.
    cfg.flight.time_limit_s = Some(200.0);
    cfg.flight.stuck_window_s = 60.0;
    let spec = MapRunSpec {
        map: path.into(),
        problems_file: None,
        select: ProblemSelect::default(),
        cell_m: 12.0,
        planners: PlannerKind::ALL.to_vec(),
    };
    run_problem(&map, &problems[0], &spec, &Planners::new(&cfg).unwrap()).unwrap()
}

/// Every row of a problem is bounded in steps and carries a named outcome: a reached flight no
/// failure mode, any other flight one, and the optimal reference `NoRoute` when it has no route.
fn check_named(rows: &[fuzzypilot::MapRow]) -> Result<(), TestCaseError> {
    prop_assert_eq!(rows.len(), PlannerKind::ALL.len());
    for r in rows {
        let f = &r.flight;
        // Bounded: 200 s at dt = 0.05 s.
        prop_assert!(f.steps <= 4000, "{:?}", r);
        match (r.planner, f.outcome) {
            (_, Outcome::Reached) => prop_assert!(f.failure_mode.is_none(), "{:?}", r),
            (PlannerKind::Optimal, _) => {
                prop_assert_eq!(f.failure_mode, Some(FailureMode::NoRoute));
            }
            (_, _) => prop_assert!(f.failure_mode.is_some(), "{:?}", r),
        }
    }
    Ok(())
}

proptest! {
    // A fixed seed: the same maps on every run, so that CI cannot fail on a draw nobody saw.
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: RngSeed::Fixed(28),
        .. ProptestConfig::default()
    })]

    #[test]
    fn every_planner_ends_in_a_named_outcome(
        density in 0.3f64..1.0,
        draws in proptest::collection::vec(0.0f64..1.0, 64),
    ) {
        let blocked: Vec<bool> = draws.iter().map(|&u| u < density).collect();
        check_named(&fly_all(&blocked))?;
    }
}

/// A goal cell walled in on four sides, open only through two corners that touch: the optimal
/// reference has no route to the goal point, yet a flight may end within the goal radius from
/// the next cell and count as reached (DWA does). A random draw found this; an earlier version
/// of the property wrongly asserted that no flight reaches where no route goes.
#[test]
fn a_goal_behind_touching_corners_has_no_route_but_may_be_reached_within_its_radius() {
    let rows_text = [
        "@.......", "@S......", "@@@..@..", "@@.....@", "@.......", "@..@@.@@", "@@...@G.",
        ".@@@..@.",
    ];
    let blocked: Vec<bool> = rows_text
        .iter()
        .flat_map(|r| r.chars().map(|c| c == '@'))
        .collect();
    let rows = fly_all(&blocked);
    assert_eq!(rows[0].flight.failure_mode, Some(FailureMode::NoRoute));
    check_named(&rows).unwrap();
}

#[test]
fn all_blocked_but_the_start_and_the_goal_fails_every_flight_by_name() {
    let rows = fly_all(&[true; 64]);
    assert_eq!(rows[0].flight.failure_mode, Some(FailureMode::NoRoute));
    for r in &rows[1..] {
        assert_ne!(r.flight.outcome, Outcome::Reached, "{r:?}");
        assert!(r.flight.failure_mode.is_some(), "{r:?}");
    }
}

//! Real maps: parsing errors that name file, line and column; the exact any-angle route
//! against the Moving AI `.scen` optima (when ../shared/maps or $FUZZYPILOT_MAPS is there); the
//! world a map problem becomes; and the `maps` runner.

use std::path::{Path, PathBuf};

use fuzzypilot::PlannerKind;
use fuzzypilot::StudyConfig;
use fuzzypilot::maps_study::{MapRunSpec, ProblemSelect, map_route, run_map};
use fuzzypilot_baselines::{any_angle_path, line_of_sight};
use fuzzypilot_sim::maps::{load_map, load_problems, parse_movingai, parse_scen};
use fuzzypilot_sim::{Outcome, World};

fn shared() -> Option<PathBuf> {
    let dir = std::env::var_os("FUZZYPILOT_MAPS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/maps"));
    if dir.join("movingai-street").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "{}: not found; the checks on the shared maps are skipped (set FUZZYPILOT_MAPS)",
            dir.display()
        );
        None
    }
}

fn map_text(rows: &[&str]) -> String {
    format!(
        "type octile\nheight {}\nwidth {}\nmap\n{}\n",
        rows.len(),
        rows[0].len(),
        rows.join("\n")
    )
}

#[test]
fn bad_maps_are_named_by_file_line_and_column() {
    let p = Path::new("city.map");
    let e = |t: &str| parse_movingai(p, t).unwrap_err().to_string();
    assert_eq!(
        e("type octile\nheight x\nwidth 3\nmap\n"),
        "city.map:2: height must be a whole number from 1 to 16384, got `x`"
    );
    assert_eq!(
        e("type hex\n"),
        "city.map:1: unknown map type `hex` (expected octile)"
    );
    assert_eq!(
        e("type octile\nwidth 3\n"),
        "city.map:2: expected `height ...`, got `width 3`"
    );
    assert_eq!(
        e("type octile\nheight 3\nwidth 3\nmap\n...\n..\n...\n"),
        "city.map:6: row 2 has 2 characters, expected 3"
    );
    assert_eq!(
        e("type octile\nheight 3\nwidth 3\nmap\n...\n...\n"),
        "city.map:6: the map is truncated: 2 of 3 rows"
    );
    assert_eq!(
        e("type octile\nheight 2\nwidth 3\nmap\n...\n..?\n"),
        "city.map:6:3: unknown map character `?` (passable: . G S; blocked: @ O T W)"
    );
    assert_eq!(
        e("type octile\nheight 1\nwidth 3\nmap\n...\n@@@\n"),
        "city.map:6: more than the 1 rows the header gives"
    );
}

#[test]
fn a_start_or_goal_on_a_blocked_cell_is_an_error_naming_line_and_column() {
    let m = parse_movingai(Path::new("c.map"), &map_text(&["....", ".@..", "...."])).unwrap();
    let scen =
        |line: &str| parse_scen(Path::new("c.map.scen"), &format!("version 1\n{line}\n"), &m);
    // (1, 1) from the top is the blocked cell.
    let e = scen("0\tc.map\t4\t3\t1\t1\t3\t2\t2.0")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "c.map.scen:2:13: the start (1, 1) is on a blocked cell");
    let e = scen("0\tc.map\t4\t3\t0\t0\t1\t1\t2.0")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "c.map.scen:2:17: the goal (1, 1) is on a blocked cell");
    let e = scen("0\tc.map\t5\t3\t0\t0\t1\t1\t2.0")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("c.map.scen:2:9: the problem is for a 5 x 3 map"),
        "{e}"
    );
    let e = scen("0\tc.map\t4\t3\t0\t0").unwrap_err().to_string();
    assert_eq!(e, "c.map.scen:2: expected 9 tab-separated fields, got 6");
    let ok = scen("7\tc.map\t4\t3\t0\t0\t3\t2\t3.41421356").unwrap();
    assert_eq!((ok[0].bucket, ok[0].start, ok[0].goal), (7, (0, 2), (3, 0)));
}

#[test]
fn a_map_problem_becomes_a_world_at_its_scale() {
    let m = parse_movingai(
        Path::new("c.map"),
        &map_text(&["........", "..@@....", "..@@....", "........"]),
    )
    .unwrap();
    let scen = parse_scen(
        Path::new("c.scen"),
        "version 1\n0\tc.map\t8\t4\t0\t1\t7\t2\t7.4\n",
        &m,
    )
    .unwrap();
    let s = m.scenario(&scen[0], 5.0).unwrap();
    assert_eq!(
        (s.world.width_m, s.world.height_m, s.world.cell_m),
        (40.0, 20.0, 1.0)
    );
    assert_eq!((s.start.x, s.start.y), (2.5, 12.5));
    assert_eq!((s.targets[0].x, s.targets[0].y), (37.5, 7.5));
    let w = World::build(&s);
    // The 2 x 2 block spans x 10-20 m, y 5-15 m: 100 simulator cells.
    assert!(w.blocked(fuzzypilot_sim::math::Point::new(15.0, 10.0)));
    assert!(!w.blocked(fuzzypilot_sim::math::Point::new(9.5, 10.0)));
    assert_eq!((w.obstacle_area_frac * 800.0).round(), 100.0);
    // The route: around the block's corners, exact.
    let r = map_route(&m, &scen[0], 5.0).unwrap();
    assert!(r.length > 35.0 && r.length < 7.4 * 5.0, "{}", r.length);
}

#[test]
fn octile_optima_match_the_scen_files_and_routes_hold_their_bounds() {
    let Some(dir) = shared() else { return };
    for name in ["Denver_1_256", "Berlin_0_256"] {
        let path = dir.join(format!("movingai-street/{name}.map"));
        let map = load_map(&path).unwrap();
        let problems = load_problems(&path.with_extension("map.scen"), &map).unwrap();
        for p in problems.iter().step_by(7) {
            let r = any_angle_path(&map, p.start, p.goal).unwrap();
            let want = p.octile_cells.unwrap();
            // The file rounds to 8 decimals.
            assert!(
                (r.octile - want).abs() < 1e-6,
                "{name} problem {}: {} vs {want}",
                p.index,
                r.octile
            );
            let (s, g) = (p.start, p.goal);
            let straight =
                ((g.0 as f64 - s.0 as f64).powi(2) + (g.1 as f64 - s.1 as f64).powi(2)).sqrt();
            assert!(
                r.length <= want + 1e-6 && r.length >= straight - 1e-9,
                "{name} problem {}",
                p.index
            );
            for w in r.points.windows(2) {
                let a = (
                    (2.0 * w[0][0]).round() as i64,
                    (2.0 * w[0][1]).round() as i64,
                );
                let b = (
                    (2.0 * w[1][0]).round() as i64,
                    (2.0 * w[1][1]).round() as i64,
                );
                assert!(
                    line_of_sight(&map, a, b),
                    "{name} problem {}: leg {a:?}-{b:?}",
                    p.index
                );
            }
        }
    }
}

#[test]
fn mrpb_maps_and_poses_load_and_fly() {
    let Some(dir) = shared() else { return };
    let yaml = dir.join("mrpb/maze/map.yaml");
    let map = load_map(&yaml).unwrap();
    assert_eq!(
        (map.width, map.height, map.resolution_m),
        (380, 380, Some(0.1))
    );
    assert_eq!(map.origin, [-19.0, -19.0]);
    let problems = load_problems(&yaml.with_file_name("config.txt"), &map).unwrap();
    assert_eq!(problems.len(), 3);
    // Test 1 starts at (8.671, -12.264) in the map frame: cell (276, 67), facing +y.
    assert_eq!(problems[0].start, (276, 67));
    assert!((problems[0].heading.unwrap() - 1.571).abs() < 1e-12);
    let spec = MapRunSpec {
        map: yaml.clone(),
        problems_file: None,
        select: ProblemSelect::default(),
        cell_m: 4.0,
        planners: vec![PlannerKind::Optimal, PlannerKind::TangentBug],
    };
    let (_, rows) = run_map(&spec, &StudyConfig::default(), &Default::default(), |_| {
        Ok(())
    })
    .unwrap();
    assert_eq!(rows.len(), 6);
    for r in rows.iter().filter(|r| r.planner == PlannerKind::Optimal) {
        assert_eq!(r.flight.outcome, Outcome::Reached);
        assert!(r.flight.optimal_length_m.unwrap() > 0.0);
    }
}

//! Issue 26's readings of the memory and the APF (docs/reproduction.md): redefinition chained
//! or off, the FLC without memory, the APF with the FLC's memory, and the APF's repulsion from
//! the nearest cell of each obstacle.

use std::collections::BTreeSet;

use fuzzypilot::{FlcObstacles, PlannerKind, StudyConfig, StudySpec, run_study};
use fuzzypilot_baselines::{ApfConfig, ApfPlanner, Repulsion};
use fuzzypilot_sim::math::Point;
use fuzzypilot_sim::{
    Density, MemoryConfig, MemoryMap, MemoryModel, Observation, Redefinition, Scenario, State,
    UavParams, World, WorldSpec,
};

/// A small xorshift stream in [0, 1): random enough for test points, and no dependency.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn flc_rows(cfg: &StudyConfig, runs: usize) -> Vec<fuzzypilot::RunRow> {
    let spec = StudySpec {
        runs,
        densities: Density::ALL.to_vec(),
        planners: vec![PlannerKind::Flc],
        seed: 77,
        first: 0,
    };
    run_study(&spec, cfg, &BTreeSet::new(), |_| Ok(())).unwrap()
}

#[test]
fn without_redefinition_the_memory_is_what_is_in_view_and_the_flc_flies_the_same() {
    // The sensor sees every boundary cell in range and view, and the world stands still: a
    // memory without redefinition holds, in view, exactly what is in view now.
    let mut off = StudyConfig::default();
    off.memory.redefinition = Redefinition::Off;
    let mut view = StudyConfig::default();
    view.flc.obstacles = FlcObstacles::View;
    let (a, b) = (flc_rows(&off, 4), flc_rows(&view, 4));
    assert_eq!(a, b);
    // Redefinition is what the memory adds: with it, some flight differs.
    assert_ne!(a, flc_rows(&StudyConfig::default(), 4));
}

#[test]
fn chained_redefinition_needs_the_paper_memory_and_names_the_keys() {
    let cfg = MemoryConfig {
        model: MemoryModel::LogOdds,
        redefinition: Redefinition::Chained,
        ..MemoryConfig::default()
    };
    assert_eq!(
        cfg.validate().unwrap_err().to_string(),
        "memory: redefinition = \"chained\" needs model = \"paper\""
    );
    let err = toml::from_str::<StudyConfig>("[memory]\nredefinition = \"loop\"\n").unwrap_err();
    assert!(err.to_string().contains("paper`, `chained`"), "{err}");
    let err = toml::from_str::<StudyConfig>("[flc]\nobstacles = \"lidar\"\n").unwrap_err();
    assert!(err.to_string().contains("`memory` or `view`"), "{err}");
}

#[test]
fn a_view_only_flc_refuses_a_controller_that_scans_the_memory() {
    let text = "[flc]\nobstacles = \"view\"\n[flc_route]\nenabled = true\n";
    let cfg: StudyConfig = toml::from_str(text).unwrap();
    let err = cfg.flc(cfg.engine().unwrap()).err().unwrap().to_string();
    assert!(err.contains("no memory for the route extension"), "{err}");
    let cfg = StudyConfig {
        controller: Some(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/flc_gap.fll").into()),
        flc: fuzzypilot::FlcConfig {
            obstacles: FlcObstacles::View,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = cfg.flc(cfg.engine().unwrap()).err().unwrap().to_string();
    assert!(err.contains("read the memory map"), "{err}");
    assert!(err.contains("goal_gap_angle"), "{err}");
}

fn open_world() -> World {
    let s = Scenario::from_json(
        r#"{"world": {"width_m": 400, "height_m": 400}, "obstacles": [],
            "start": {"x": 10, "y": 10, "heading_deg": 0, "speed_mps": 10},
            "targets": [{"x": 390, "y": 390}]}"#,
    )
    .unwrap();
    World::build(&s)
}

/// A memory of `mode` that learnt `points` in order, seen from `vehicle`.
fn learnt(world: &World, mode: Redefinition, points: &[Point], vehicle: Point) -> MemoryMap {
    let mut m = MemoryMap::new(world).with_redefinition(mode);
    for &p in points {
        m.learn_point(world, p, vehicle, 50.0, 25.0);
    }
    m
}

#[test]
fn every_memory_cell_lies_within_its_redefinitions_reach_of_a_sensed_cell() {
    // The sensing stage skips passes while every obstacle is farther than r_s plus the
    // redefinition's reach: that is exact only if no memory cell lies farther from the sensed
    // ones. Random clusters of sensed points, each mode.
    let world = open_world();
    let mut rng = Stream(0x9e37_79b9_7f4a_7c15);
    let mut grew = false;
    for trial in 0..20 {
        let vehicle = Point::new(200.0, 200.0);
        let pts: Vec<Point> = (0..60)
            .map(|_| {
                let a = rng.next() * std::f64::consts::TAU;
                let r = 10.0 + 38.0 * rng.next();
                Point::new(200.0 + r * a.cos(), 200.0 + r * a.sin())
            })
            .collect();
        let mut counts = Vec::new();
        for mode in [
            Redefinition::Off,
            Redefinition::Paper,
            Redefinition::Chained,
        ] {
            let m = learnt(&world, mode, &pts, vehicle);
            // A sensed cell may have been redefined before it was sensed: take the points.
            let sensed: Vec<u32> = pts
                .iter()
                .map(|&p| {
                    let (i, j) = world.cell_of(p);
                    (j * 400 + i) as u32
                })
                .collect();
            let reach = mode.reach(25.0, 1.0);
            for &c in m.redefined_cells() {
                let p = world.center(c);
                let d = sensed
                    .iter()
                    .map(|&s| (world.center(s) - p).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d <= reach, "trial {trial} {mode:?}: cell {c} is {d} m away");
            }
            counts.push(m.redefined_cells().len());
        }
        assert_eq!(counts[0], 0, "trial {trial}: no redefinition when off");
        grew |= counts[2] > counts[1];
    }
    assert!(grew, "chaining added nothing in any trial");
}

#[test]
fn chained_redefinition_grows_from_redefined_cells() {
    // A and B, 24 m apart, are joined; C is 26.8 m from both (more than r_f = 25 m), so the
    // paper joins it to nothing, while chaining joins it to the middle of A-B, 24 m away.
    let world = open_world();
    let pts = [
        Point::new(100.5, 100.5),
        Point::new(124.5, 100.5),
        Point::new(112.5, 124.5),
    ];
    let v = Point::new(112.5, 112.5);
    let paper = learnt(&world, Redefinition::Paper, &pts, v);
    // From B, sensed last of the two, towards A.
    let row: Vec<u32> = (101..124).rev().map(|i| 100 * 400 + i).collect();
    assert_eq!(paper.redefined_cells(), row.as_slice());
    let chained = learnt(&world, Redefinition::Chained, &pts, v);
    assert_eq!(&chained.redefined_cells()[..row.len()], row.as_slice());
    // Segments from C down to A-B cross the band between them, which the paper leaves empty.
    assert!(chained.redefined_cells().len() > row.len() + 20);
    let band = |m: &MemoryMap| {
        (100..125)
            .flat_map(|i| (108..118).map(move |j| (i, j)))
            .filter(|&(i, j)| m.is_obstacle(i, j))
            .count()
    };
    assert_eq!(band(&paper), 0);
    assert!(band(&chained) >= 10, "{}", band(&chained));
}

fn observation<'a>(
    state: &'a State,
    params: &'a UavParams,
    visible: &'a [Point],
    memory: &'a MemoryMap,
) -> Observation<'a> {
    Observation {
        t: 0.0,
        state,
        target: Point::new(300.0, 0.0),
        target_index: 0,
        params,
        nearest: None,
        visible,
        sensed: true,
        memory,
        bounds: WorldSpec {
            width_m: 1000.0,
            height_m: 1000.0,
            cell_m: 1.0,
        },
    }
}

#[test]
fn nearest_per_obstacle_repulsion_is_one_term_per_group_of_touching_cells() {
    let params = UavParams::default();
    let state = State {
        pos: Point::new(0.5, 0.5),
        heading: 0.0,
        speed: params.v_max,
        turn_rate: 0.0,
        accel: 0.0,
    };
    // A wall of 11 touching cells 10 m ahead, and one cell 20 m to the left: two obstacles.
    let mut cells: Vec<Point> = (-5..=5).map(|j| Point::new(10.5, 0.5 + j as f64)).collect();
    cells.push(Point::new(0.5, 20.5));
    let memory = MemoryMap::empty();
    let obs = observation(&state, &params, &cells, &memory);
    let cfg = ApfConfig {
        repulsion: Repulsion::NearestPerObstacle,
        ..ApfConfig::default()
    };
    let (f, nearest) = ApfPlanner::new(cfg).unwrap().force(&obs);
    // By hand: attraction (300 - 0.5, -0.5) * k_att; the wall's nearest cell (10.5, 0.5) at
    // 10 m pushes (-10, 0) * 100 * (30 - 10) / 10; the single cell at 20 m pushes
    // (0, -20) * 100 * (30 - 20) / 20.
    let want = Point::new(299.5 - 2000.0, -0.5 - 1000.0);
    assert!(
        (f.x - want.x).abs() < 1e-9 && (f.y - want.y).abs() < 1e-9,
        "{f:?}"
    );
    assert_eq!(nearest, 10.0);
    // The study's APF sums every cell of the wall: far more push along x.
    let (g, _) = ApfPlanner::new(ApfConfig::default()).unwrap().force(&obs);
    assert!(g.x < f.x - 1000.0, "{g:?} vs {f:?}");
}

#[test]
fn an_apf_with_memory_reads_the_memory_in_view_and_not_the_view() {
    let world = open_world();
    let params = UavParams::default();
    let state = State {
        pos: Point::new(100.5, 100.5),
        heading: 0.0,
        speed: params.v_max,
        turn_rate: 0.0,
        accel: 0.0,
    };
    let memory = learnt(
        &world,
        Redefinition::Paper,
        // 30 m apart: more than r_f, so no segment joins them.
        &[Point::new(115.5, 100.5), Point::new(85.5, 100.5)],
        state.pos,
    );
    let ghost = [Point::new(100.5, 110.5)];
    let obs = observation(&state, &params, &ghost, &memory);
    let cfg = ApfConfig {
        memory: true,
        ..ApfConfig::default()
    };
    let mut apf = ApfPlanner::new(cfg).unwrap();
    let (f, nearest) = apf.force(&obs);
    // Only the remembered cell ahead is in view (the one behind is not); the visible list is
    // ignored.
    let want_x = 300.0 - 100.5 - 15.0 * 100.0 * 15.0 / 15.0;
    assert!((f.x - want_x).abs() < 1e-9, "{f:?}");
    assert!((f.y - (0.0 - 100.5)).abs() < 1e-9, "{f:?}");
    assert_eq!(nearest, 15.0);
    use fuzzypilot_sim::Planner;
    assert!(apf.needs().memory && !apf.needs().visible);
}

//! The FLC adapter's vocabulary of sensed inputs (docs/controller.md), on hand-built scenes whose
//! values are known: a wall to the left only, a wall ahead, a wedge, a free sector.

use fuzzypilot_sim::{
    FlcPlanner, Inputs, MemoryMap, Observation, Scenario, SensePass, State, UavParams, World, sense,
};

/// A 200 m square world with rectangles, the vehicle at (100, 100) heading east at 10 m/s.
fn scene(rects: &[[f64; 4]]) -> (Scenario, World) {
    let obs: Vec<String> = rects
        .iter()
        .map(|&[x0, y0, x1, y1]| {
            format!(r#"{{"vertices": [[{x0},{y0}],[{x1},{y0}],[{x1},{y1}],[{x0},{y1}]]}}"#)
        })
        .collect();
    let s = Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 200, "height_m": 200}}, "obstacles": [{}],
            "start": {{"x": 100, "y": 100, "heading_deg": 0, "speed_mps": 10}},
            "targets": [{{"x": 190, "y": 100}}]}}"#,
        obs.join(",")
    ))
    .unwrap();
    let w = World::build(&s);
    (s, w)
}

const NAMES: [&str; 14] = [
    "obstacle_distance",
    "obstacle_angle",
    "left_distance",
    "left_angle",
    "right_distance",
    "right_angle",
    "free_ahead",
    "widest_gap_angle",
    "goal_gap_angle",
    "time_to_collision",
    "closing_speed",
    "goal_distance",
    "goal_angle",
    "target_distance",
];

/// The inputs at `x` (the vehicle at (x, 100) heading east) after the sensor has looked once
/// from there, at time `t`.
struct Probe {
    world: World,
    memory: MemoryMap,
    inputs: Inputs,
    params: UavParams,
}

impl Probe {
    fn new(rects: &[[f64; 4]]) -> Probe {
        let (_, world) = scene(rects);
        let memory = MemoryMap::new(&world);
        let inputs = Inputs::new(NAMES.iter().map(|&n| (n, 100.0))).unwrap();
        Probe {
            world,
            memory,
            inputs,
            params: UavParams::default(),
        }
    }

    fn at(&mut self, x: f64, t: f64) -> Vec<f64> {
        let p = self.params;
        let state = State {
            pos: fuzzypilot_sim::math::Point::new(x, 100.0),
            heading: 0.0,
            speed: 10.0,
            turn_rate: 0.0,
            accel: 0.0,
        };
        let pass = SensePass {
            r_s: p.r_s,
            r_f: p.r_f,
            fov_half: p.fov_half_deg.to_radians(),
            learn: true,
            clearance_below: f64::INFINITY,
            visible_below: f64::INFINITY,
        };
        let mut scratch = Vec::new();
        sense(
            &self.world,
            Some(&mut self.memory),
            state.pos,
            0.0,
            pass,
            None,
            &mut scratch,
        );
        let nearest =
            self.memory
                .nearest_in_view(&self.world, state.pos, 0.0, p.r_s, pass.fov_half);
        let obs = Observation {
            t,
            state: &state,
            target: fuzzypilot_sim::math::Point::new(190.0, 100.0),
            target_index: 0,
            params: &p,
            nearest,
            visible: &[],
            sensed: true,
            memory: &self.memory,
            bounds: self.world.spec,
        };
        let mut x = vec![0.0; NAMES.len()];
        let goal = obs.target;
        self.inputs.fill(&obs, goal, 90.0, &mut x);
        x
    }
}

fn value(x: &[f64], name: &str) -> f64 {
    x[NAMES.iter().position(|n| *n == name).unwrap()]
}

#[test]
fn a_wall_to_the_left_only() {
    // A wall 20 m to the north (the vehicle's left), from x = 90 to 130.
    let x = Probe::new(&[[90.0, 120.0, 130.0, 122.0]]).at(100.0, 0.0);
    let (ld, la) = (value(&x, "left_distance"), value(&x, "left_angle"));
    // The nearest boundary cell centre is (100.5, 120.5): 20.51 m at 88.6 degrees.
    assert!((ld - (0.25f64 + 420.25).sqrt()).abs() < 1e-9, "{ld}");
    assert!((la - 20.5f64.atan2(0.5).to_degrees()).abs() < 1e-9, "{la}");
    assert_eq!(value(&x, "obstacle_distance"), ld);
    // Nothing on the right: very far (the variable's top) at 0 degrees.
    assert_eq!(
        (value(&x, "right_distance"), value(&x, "right_angle")),
        (100.0, 0.0)
    );
    // Nothing along the heading: the range, and five seconds at 10 m/s.
    assert_eq!(value(&x, "free_ahead"), 50.0);
    assert_eq!(value(&x, "time_to_collision"), 5.0);
    // The wall fills bearings from atan(20.5 / 29.5) = 34.8 degrees up: the widest free run
    // is the sectors from -90 to 30 degrees, whose middle is -30.
    assert!((value(&x, "widest_gap_angle") + 30.0).abs() < 1e-9);
    // The target dead ahead lies in that gap, more than 10 degrees inside its edge: itself.
    assert_eq!(value(&x, "goal_gap_angle"), 0.0);
    assert_eq!(value(&x, "goal_distance"), 90.0);
    assert_eq!(value(&x, "goal_angle"), 0.0);
    assert_eq!(value(&x, "closing_speed"), 0.0, "no earlier step");
}

#[test]
fn a_wall_ahead_gives_the_free_distance_and_the_time_to_reach_it() {
    // A wall across the heading at x = 130, from y = 60 to 140.
    let mut p = Probe::new(&[[130.0, 60.0, 132.0, 140.0]]);
    let x = p.at(100.0, 0.0);
    // The boundary cells nearest the heading line have centres at x = 130.5.
    assert_eq!(value(&x, "free_ahead"), 30.5);
    assert!((value(&x, "time_to_collision") - 3.05).abs() < 1e-12);
    // The wall spans ±atan(39.5 / 30.5) = ±52.3 degrees (within r_s = 50 m, less): the free
    // sectors are the two outer runs, equally wide; the tie goes to the one found first.
    let gap = value(&x, "widest_gap_angle");
    assert!((60.0..=80.0).contains(&gap.abs()), "{gap}");
    // The target behind the wall: the nearest open bearing is a gap's inner edge (55 degrees,
    // the sector boundary past 52.3) moved inside by the angle that clears the blocked
    // sector's nearest cell, (130.5, 63.5), by 10 m; the tie goes to the right gap.
    let edge = -55.0 - (10.0 / 30.5f64.hypot(36.5)).asin().to_degrees();
    let gap = value(&x, "goal_gap_angle");
    assert!((gap - edge).abs() < 1e-9, "{gap} against {edge}");
    // Flying at it, a static wall closes at no speed of its own.
    let y = p.at(100.5, 0.05);
    let closing = value(&y, "closing_speed");
    assert!(closing.abs() < 0.05, "{closing}");
    assert_eq!(value(&y, "free_ahead"), 30.0);
}

#[test]
fn a_wedge_has_one_wall_on_each_side() {
    // Two walls 15 m to each side of the heading line, from x = 105 to 140: 31 m apart, more
    // than r_f, so redefinition does not join them into one wall across the heading.
    let x = Probe::new(&[[105.0, 115.0, 140.0, 117.0], [105.0, 83.0, 140.0, 85.0]]).at(100.0, 0.0);
    let (ld, rd) = (value(&x, "left_distance"), value(&x, "right_distance"));
    let (la, ra) = (value(&x, "left_angle"), value(&x, "right_angle"));
    // The nearest cells: (105.5, 115.5) and (105.5, 84.5), mirror images.
    assert!(
        (ld - (5.5f64.powi(2) + 15.5f64.powi(2)).sqrt()).abs() < 1e-9,
        "{ld}"
    );
    assert_eq!(ld, rd);
    assert_eq!(la, -ra);
    assert!((la - 15.5f64.atan2(5.5).to_degrees()).abs() < 1e-9, "{la}");
    assert_eq!(value(&x, "obstacle_distance"), ld);
    // Between the walls the heading is free to the range.
    assert_eq!(value(&x, "free_ahead"), 50.0);
}

#[test]
fn a_controller_naming_an_input_outside_the_vocabulary_is_refused_by_name() {
    // The paper's file with its target angle renamed, in the variable and in the rules.
    let fll = fuzzypilot_sim::PAPER_FLL.replace("target_angle", "wind_speed");
    let fis = fuzzypilot_fuzzy::fll::parse_str(&fll, "mine.fll").unwrap();
    let engine = std::sync::Arc::new(fuzzypilot_fuzzy::Engine::new(fis).unwrap());
    let e = FlcPlanner::new(engine).err().unwrap().to_string();
    assert!(
        e.contains("input variable `wind_speed` is not a sensed input"),
        "{e}"
    );
    assert!(
        e.contains(
            "obstacle_distance, obstacle_angle, target_distance, target_angle, left_distance"
        ),
        "{e}"
    );
    // Outputs by name.
    let fll = fuzzypilot_sim::PAPER_FLL.replace("heading_change", "turn");
    let engine =
        fuzzypilot_fuzzy::Engine::new(fuzzypilot_fuzzy::fll::parse_str(&fll, "t.fll").unwrap())
            .unwrap();
    let e = FlcPlanner::new(std::sync::Arc::new(engine))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("needs the outputs `speed` (a fraction of v_max) and `heading_change` (deg); it has speed, turn"), "{e}");
}

#[test]
fn the_paper_controller_reads_the_paper_s_four_in_order() {
    assert_eq!(
        FlcPlanner::paper().input_names(),
        [
            "obstacle_distance",
            "obstacle_angle",
            "target_distance",
            "target_angle"
        ]
    );
}

#[test]
fn the_closing_speed_follows_a_point_that_approaches() {
    // A nearest point that comes 1 m nearer every 0.1 s (10 m/s) reads, smoothed over
    // CLOSING_TAU_S = 1 s, 0 on the first step, then 1.0, then 1.9 m/s; a jump of more than
    // CLOSING_JUMP_M is another obstacle and reads as no motion.
    use fuzzypilot_sim::math::Point;
    use fuzzypilot_sim::{CLOSING_JUMP_M, CLOSING_TAU_S, Nearest};
    assert_eq!((CLOSING_TAU_S, CLOSING_JUMP_M), (1.0, 1.5));
    let (_, world) = scene(&[]);
    let memory = MemoryMap::empty();
    let params = UavParams::default();
    let state = State {
        pos: Point::new(100.0, 100.0),
        heading: 0.0,
        speed: 0.0,
        turn_rate: 0.0,
        accel: 0.0,
    };
    let mut inputs = Inputs::new([("closing_speed", 20.0)]).unwrap();
    let mut read = |t: f64, x: f64| {
        let obs = Observation {
            t,
            state: &state,
            target: Point::new(190.0, 100.0),
            target_index: 0,
            params: &params,
            nearest: Some(Nearest {
                distance: x - 100.0,
                bearing: 0.0,
                point: Point::new(x, 100.0),
            }),
            visible: &[],
            sensed: true,
            memory: &memory,
            bounds: world.spec,
        };
        let mut v = [0.0];
        inputs.fill(&obs, obs.target, 90.0, &mut v);
        v[0]
    };
    assert_eq!(read(0.0, 130.0), 0.0);
    assert!((read(0.1, 129.0) - 1.0).abs() < 1e-12);
    assert!((read(0.2, 128.0) - 1.9).abs() < 1e-12);
    // Another obstacle 5 m nearer: no motion this step, the estimate decays by a tenth.
    assert!((read(0.3, 123.0) - 1.71).abs() < 1e-12);
}

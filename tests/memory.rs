//! The log-odds memory (`[memory] model = "logodds"`, crates/sim/src/logodds.rs): a phantom
//! report is forgotten after the number of misses its parameters imply, with the redefined
//! segments it anchored; a cell reported on every update stays; bad parameters are named.

use fuzzypilot::StudyConfig;
use fuzzypilot_sim::math::Point;
use fuzzypilot_sim::{MemoryConfig, MemoryMap, MemoryModel, Scenario, SensePass, World};

fn world() -> World {
    let s = Scenario::from_json(
        r#"{"world": {"width_m": 200, "height_m": 200}, "obstacles": [],
            "start": {"x": 100, "y": 100}, "targets": [{"x": 190, "y": 100}]}"#,
    )
    .unwrap();
    World::build(&s)
}

const PASS: SensePass = SensePass {
    r_s: 50.0,
    r_f: 25.0,
    fov_half: std::f64::consts::FRAC_PI_2,
    learn: true,
    clearance_below: f64::INFINITY,
    visible_below: f64::INFINITY,
};

fn logodds() -> MemoryConfig {
    MemoryConfig {
        model: MemoryModel::LogOdds,
        ..MemoryConfig::default()
    }
}

#[test]
fn a_phantom_is_forgotten_after_the_misses_its_parameters_imply() {
    let w = world();
    let cfg = logodds();
    // log(0.7/0.3) = 0.847 after one report; each miss adds log(0.4/0.6) = -0.405: three.
    assert_eq!(cfg.misses_to_forget_one_hit(), 3);
    let mut m = MemoryMap::with_model(&w, &cfg);
    let (v, heading) = (Point::new(100.0, 100.0), 0.0);
    // A real wall cell reported on every update, and a phantom 10 m from it reported once:
    // within r_f, so redefinition joins them.
    let wall = Point::new(130.5, 100.5);
    let phantom = Point::new(130.5, 110.5);
    m.update(&w, 0.0, &[wall, phantom], v, heading, PASS);
    assert!(
        m.is_obstacle(130, 110) && m.is_obstacle(130, 105),
        "joined by redefinition"
    );
    for k in 1..=3 {
        m.update(&w, 0.0, &[wall], v, heading, PASS);
        let gone = !m.is_obstacle(130, 110);
        assert_eq!(gone, k == 3, "after {k} misses");
    }
    // Its segment went with it; the wall cell stays.
    assert!(!m.is_obstacle(130, 105));
    assert!(m.is_obstacle(130, 100));
    // The paper's memory keeps the phantom for ever.
    let mut p = MemoryMap::with_model(&w, &MemoryConfig::default());
    p.update(&w, 0.0, &[wall, phantom], v, heading, PASS);
    for _ in 0..10 {
        p.update(&w, 0.0, &[wall], v, heading, PASS);
    }
    assert!(p.is_obstacle(130, 110) && p.is_obstacle(130, 105));
}

#[test]
fn only_what_the_sensor_looks_at_is_missed() {
    let w = world();
    let mut m = MemoryMap::with_model(&w, &logodds());
    let v = Point::new(100.0, 100.0);
    m.update(&w, 0.0, &[Point::new(130.5, 100.5)], v, 0.0, PASS);
    // Facing away (heading west), the cell is behind the field of view: no miss.
    for _ in 0..10 {
        m.update(&w, 0.0, &[], v, std::f64::consts::PI, PASS);
    }
    assert!(m.is_obstacle(130, 100));
    // Reported again after a forgetting, a cell comes back.
    for _ in 0..3 {
        m.update(&w, 0.0, &[], v, 0.0, PASS);
    }
    assert!(!m.is_obstacle(130, 100));
    m.update(&w, 0.0, &[Point::new(130.5, 100.5)], v, 0.0, PASS);
    assert!(m.is_obstacle(130, 100));
}

#[test]
fn bad_memory_parameters_are_named_with_the_file() {
    let dir = std::env::temp_dir().join(format!("fp-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (body, message) in [
        (
            "model = \"logodds\"\np_hit = 1.2",
            "memory: p_hit must lie in (0.5, 1), got 1.2",
        ),
        (
            "p_miss = 0.6",
            "memory: p_miss must lie in (0, 0.5), got 0.6",
        ),
        (
            "clamp_min = 0.9\nclamp_max = 0.2",
            "memory: clamp_min (0.9) must lie in (0, 0.5) and clamp_max (0.2) in (0.5, 1)",
        ),
        ("model = \"octomap\"", "unknown variant `octomap`"),
    ] {
        let path = dir.join("m.toml");
        std::fs::write(&path, format!("[memory]\n{body}\n")).unwrap();
        let e = StudyConfig::load(&path).unwrap_err().to_string();
        assert!(e.contains("m.toml") && e.contains(message), "{e}");
    }
}

#[test]
fn with_a_decay_time_an_unconfirmed_cell_is_forgotten_even_out_of_view() {
    let w = world();
    let cfg = MemoryConfig {
        decay_s: Some(2.0),
        ..logodds()
    };
    let mut m = MemoryMap::with_model(&w, &cfg);
    let v = Point::new(100.0, 100.0);
    m.update(&w, 0.0, &[Point::new(130.5, 100.5)], v, 0.0, PASS);
    // Facing away: no misses, but no report either.
    m.update(&w, 1.9, &[], v, std::f64::consts::PI, PASS);
    assert!(m.is_obstacle(130, 100));
    m.update(&w, 2.1, &[], v, std::f64::consts::PI, PASS);
    assert!(!m.is_obstacle(130, 100));
    // Confirmed in time, it stays.
    m.update(&w, 3.0, &[Point::new(130.5, 100.5)], v, 0.0, PASS);
    m.update(&w, 4.5, &[Point::new(130.5, 100.5)], v, 0.0, PASS);
    m.update(&w, 6.0, &[], v, std::f64::consts::PI, PASS);
    assert!(m.is_obstacle(130, 100));
    let bad = MemoryConfig {
        decay_s: Some(-1.0),
        ..logodds()
    };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "memory: decay_s must be a positive number, got -1"
    );
}

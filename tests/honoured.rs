//! What the simulation can honour (docs/simulation.md): each bound is accepted at its value and
//! refused just past it, with an error naming the field and the bound, on every path that
//! builds a flight (scenario JSON, study config, generator).

use fuzzypilot::StudyConfig;
use fuzzypilot_sim::{Density, GeneratorConfig, Scenario, UavParams, generate};

fn scenario(start: &str, world: &str, uav: &str) -> Result<Scenario, String> {
    Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 1000, "height_m": 1000{world}}}, "obstacles": [],
            "start": {{"x": 100, "y": 500{start}}}, "targets": [{{"x": 900, "y": 500}}],
            "uav": {{{uav}}}}}"#
    ))
    .map_err(|e| e.to_string())
}

#[test]
fn the_start_speed_must_lie_within_the_speed_band() {
    for ok in ["3", "10", "6.5"] {
        scenario(&format!(r#", "speed_mps": {ok}"#), "", "").unwrap();
    }
    for (bad, shown) in [
        ("-5", "-5"),
        ("0", "0"),
        ("2.999", "2.999"),
        ("1000", "1000"),
        ("10.001", "10.001"),
    ] {
        let e = scenario(&format!(r#", "speed_mps": {bad}"#), "", "").unwrap_err();
        assert!(
            e.ends_with(&format!(
                "start.speed_mps ({shown}) must lie within [v_min, v_max] = [3, 10]"
            )),
            "{e}"
        );
    }
}

#[test]
fn a_step_may_cover_at_most_a_quarter_of_r_f() {
    // v_max 10 m/s, r_f 25 m: dt up to 0.625 s.
    scenario("", "", r#""dt": 0.625"#).unwrap();
    let e = scenario("", "", r#""dt": 0.63"#).unwrap_err();
    assert!(
        e.contains("uav: dt (0.63) moves the vehicle 6.3 m a step at v_max (10); at most r_f / 4 = 6.25 m is honoured (dt <= 0.625 s)"),
        "{e}"
    );
    let e = scenario("", "", r#""dt": 10"#).unwrap_err();
    assert!(
        e.contains("uav: dt (10) moves the vehicle 100 m a step"),
        "{e}"
    );
}

#[test]
fn cells_may_be_at_most_half_of_r_f() {
    scenario("", r#", "cell_m": 12.5"#, "").unwrap();
    let e = scenario("", r#", "cell_m": 12.6"#, "").unwrap_err();
    assert!(
        e.contains("world.cell_m (12.6) is too coarse for the sensor to resolve r_f (25): at most r_f / 2 = 12.5 m"),
        "{e}"
    );
    let e = scenario("", r#", "cell_m": 100"#, "").unwrap_err();
    assert!(e.contains("world.cell_m (100) is too coarse"), "{e}");
}

#[test]
fn r_f_may_not_exceed_r_s() {
    scenario("", "", r#""r_f": 50, "r_s": 50"#).unwrap();
    let e = scenario("", "", r#""r_f": 50.01, "r_s": 50"#).unwrap_err();
    assert!(
        e.contains("uav: r_f (50.01) must not exceed r_s (50)"),
        "{e}"
    );
    let e = scenario("", "", r#""r_f": 80"#).unwrap_err();
    assert!(e.contains("uav: r_f (80) must not exceed r_s (50)"), "{e}");
}

#[test]
fn a_heading_of_any_size_is_wrapped() {
    // 1e6 degrees is 280 degrees past a whole number of turns: the flight starts heading -80.
    let s = scenario(r#", "heading_deg": 1e6"#, "", "").unwrap();
    let world = fuzzypilot_sim::World::build(&s);
    let r = fuzzypilot_sim::fly(
        &s,
        &world,
        &mut fuzzypilot_sim::FlcPlanner::paper(),
        &fuzzypilot_sim::FlightConfig::default(),
    )
    .unwrap();
    let h0 = r.trajectory.heading_deg[0];
    let turns = (h0 - 1e6) / 360.0;
    assert!((turns - turns.round()).abs() < 1e-9, "{h0}");
    assert_eq!(r.outcome, fuzzypilot_sim::Outcome::Reached);
}

#[test]
fn the_study_config_and_the_generator_check_the_same_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.toml");
    for (text, msg) in [
        (
            "[uav]\nv_max = 5.0\n",
            "generator: start.speed_mps (6.5) must lie within [v_min, v_max] = [3, 5]",
        ),
        (
            "[generator.world]\nwidth_m = 3500.0\nheight_m = 3500.0\ncell_m = 13.0\n",
            "generator: world.cell_m (13) is too coarse",
        ),
        (
            "[uav]\ndt = 1.0\n",
            "uav: dt (1) moves the vehicle 10 m a step",
        ),
    ] {
        std::fs::write(&p, text).unwrap();
        let e = StudyConfig::load(&p).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{}: ", p.display())) && e.contains(msg),
            "{e}"
        );
    }
    // The generator called directly (fp.generate's path) refuses the same start speed.
    let uav = UavParams {
        v_max: 5.0,
        ..UavParams::default()
    };
    let e = generate(Density::Simple, 1, &GeneratorConfig::default(), &uav)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("generator: start.speed_mps (6.5)"), "{e}");
    // Every preset in examples/ still validates.
    for f in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/examples")).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e == "toml") {
            StudyConfig::load(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        }
    }
}

#![no_main]
// Scenario JSON with moving obstacles -> validation -> a short flight of every planner among
// the threats: never a panic, never a hang, and a collision with a threat is named `moving`.
use fuzzypilot::{PlannerKind, Planners, StudyConfig};
use fuzzypilot_sim::{FailureMode, FlightConfig, Outcome, Scenario, World};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(s) = Scenario::from_json(text) else { return };
    // Keep each input cheap: small worlds only, a few seconds of flight.
    if s.world.width_m * s.world.height_m / (s.world.cell_m * s.world.cell_m) > 4e6 {
        return;
    }
    let world = World::build(&s);
    let cfg = StudyConfig {
        flight: FlightConfig { time_limit_s: Some(5.0), ..FlightConfig::default() },
        ..StudyConfig::default()
    };
    let planners = Planners::new(&cfg).expect("the default config is valid");
    for kind in PlannerKind::ALL {
        let Ok(r) = planners.fly(kind, &s, &world, None) else { continue };
        assert!(r.steps <= 101, "{kind:?} flew {} steps in 5 s", r.steps);
        if r.failure_mode == Some(FailureMode::Moving) {
            assert_eq!(r.outcome, Outcome::Collision);
        }
        assert_eq!(r.min_moving_clearance_m.is_some(), !s.moving.is_empty());
    }
});

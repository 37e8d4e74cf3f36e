#![no_main]
// Scenario JSON -> validation -> World::build -> a short flight per planner: never a panic,
// and every flight ends in one of the four outcomes.
use fuzzypilot::{PlannerKind, Planners, StudyConfig};
use fuzzypilot_sim::{FlightConfig, Scenario, World};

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
    for kind in [PlannerKind::Flc, PlannerKind::Apf, PlannerKind::Optimal] {
        let _ = planners.fly(kind, &s, &world, None);
    }
});

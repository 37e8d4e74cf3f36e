#![no_main]
// A controller file (FLL) flown by the FLC adapter, which reads its inputs by name from the
// sensed-input vocabulary: an unknown name, missing outputs or odd ranges are errors, never a
// panic, and a controller that loads flies a short flight.
use std::sync::Arc;

use fuzzypilot_sim::{FlcPlanner, FlightConfig, World, c_pocket, fly};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(fis) = fuzzypilot_fuzzy::fll::parse_str(text, "c.fll") else { return };
    let Ok(engine) = fuzzypilot_fuzzy::Engine::new(fis) else { return };
    let Ok(mut flc) = FlcPlanner::new(Arc::new(engine)) else { return };
    let s = c_pocket(60.0, 40.0);
    let cfg = FlightConfig { time_limit_s: Some(3.0), ..FlightConfig::default() };
    let _ = fly(&s, &World::build(&s), &mut flc, &cfg);
});

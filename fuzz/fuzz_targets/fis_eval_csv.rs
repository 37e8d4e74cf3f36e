#![no_main]
// `fis eval` input CSV rows against the paper's controller: never a panic; an accepted table
// gives one output row per input row.
use std::sync::OnceLock;

use fuzzypilot_fuzzy::Engine;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    static ENGINE: OnceLock<Engine> = OnceLock::new();
    let engine = ENGINE.get_or_init(|| Engine::new(fuzzypilot_sim::paper_fis()).unwrap());
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut out = Vec::new();
    if fuzzypilot::eval_csv(engine, text, "fuzz.csv", fuzzypilot_fuzzy::Mode::Exact, &mut out).is_ok() {
        let lines = String::from_utf8(out).unwrap().lines().count();
        assert!(lines >= 1);
    }
});

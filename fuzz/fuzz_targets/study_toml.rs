#![no_main]
// Study TOML -> config validation -> one environment from the generator: never a panic.
use fuzzypilot::StudyConfig;
use fuzzypilot_sim::{Density, generate};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut cfg) = toml::from_str::<StudyConfig>(text) else { return };
    if cfg.validate().is_err() {
        return;
    }
    // Keep each input cheap: a few draws on a map of at most 2 million cells.
    let w = &cfg.generator.world;
    if w.width_m * w.height_m / (w.cell_m * w.cell_m) > 2e6 {
        return;
    }
    cfg.generator.max_attempts = cfg.generator.max_attempts.min(3);
    let _ = generate(Density::Simple, 1, &cfg.generator, &cfg.uav);
});

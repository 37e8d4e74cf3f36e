#![no_main]
// Study TOML -> config validation -> one environment from the generator, with the threats
// of `[moving]` when it is there: never a panic, and drawn threats are a valid scenario.
use fuzzypilot::StudyConfig;
use fuzzypilot_sim::Density;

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
    if let Ok(g) = cfg.generate(Density::Simple, 1) {
        g.scenario.validate().expect("a generated scenario is valid");
    }
});

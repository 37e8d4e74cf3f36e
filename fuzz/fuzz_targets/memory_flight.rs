#![no_main]
// The memory under a noisy sensor: the `[memory]` and `[sensor_noise]` numbers come from the
// input (ten f64, little-endian), the model (paper or log-odds) and the redefinition (paper,
// chained, off) from the signs of the last two; accepted ones fly the paper FLC 5 s into a C
// pocket through the noisy path (hits, misses, forgetting, redefined segments let go, chained
// segments): never a panic.
use fuzzypilot_sim::{
    FlcPlanner, FlightConfig, MemoryConfig, MemoryModel, Redefinition, SensorNoise, Uncertainty,
    World, c_pocket, fly_uncertain,
};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut v = data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap()));
    let mut next = || v.next().unwrap_or(0.0);
    let (p_hit, p_miss, clamp_min, clamp_max) = (next(), next(), next(), next());
    let decay_s = Some(next()).filter(|d| *d != 0.0);
    let noise = SensorNoise {
        range_sigma_m: next().abs().min(20.0),
        bearing_sigma_deg: 0.0,
        miss_prob: next().abs().min(1.0),
        false_prob: next().abs().min(0.01),
        rate_hz: None,
    };
    let model = if next() < 0.0 { MemoryModel::Paper } else { MemoryModel::LogOdds };
    let r = next();
    let redefinition = if r < 0.0 {
        Redefinition::Chained
    } else if r > 0.0 {
        Redefinition::Off
    } else {
        Redefinition::Paper
    };
    let memory = MemoryConfig { model, p_hit, p_miss, clamp_min, clamp_max, decay_s, redefinition };
    let u = Uncertainty { sensor_noise: Some(noise), memory, ..Uncertainty::default() };
    if u.validate().is_err() {
        return;
    }
    let s = c_pocket(60.0, 40.0);
    let cfg = FlightConfig { time_limit_s: Some(5.0), ..FlightConfig::default() };
    let _ = fly_uncertain(&s, &World::build(&s), &mut FlcPlanner::paper(), &cfg, &u, 7);
});

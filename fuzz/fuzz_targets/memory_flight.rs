#![no_main]
// The log-odds memory under a noisy sensor: the `[memory]` and `[sensor_noise]` numbers come
// from the input (eight f64, little-endian); accepted ones fly the paper FLC 5 s into a C pocket
// through the noisy path (hits, misses, forgetting, redefined segments let go): never a panic.
use fuzzypilot_sim::{
    FlcPlanner, FlightConfig, MemoryConfig, MemoryModel, SensorNoise, Uncertainty, World,
    c_pocket, fly_uncertain,
};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut v = data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap()));
    let mut next = || v.next().unwrap_or(0.0);
    let memory = MemoryConfig {
        model: MemoryModel::LogOdds,
        p_hit: next(),
        p_miss: next(),
        clamp_min: next(),
        clamp_max: next(),
        decay_s: Some(next()).filter(|d| *d != 0.0),
    };
    let noise = SensorNoise {
        range_sigma_m: next().abs().min(20.0),
        bearing_sigma_deg: 0.0,
        miss_prob: next().abs().min(1.0),
        false_prob: next().abs().min(0.01),
        rate_hz: None,
    };
    let u = Uncertainty { sensor_noise: Some(noise), memory, ..Uncertainty::default() };
    if u.validate().is_err() {
        return;
    }
    let s = c_pocket(60.0, 40.0);
    let cfg = FlightConfig { time_limit_s: Some(5.0), ..FlightConfig::default() };
    let _ = fly_uncertain(&s, &World::build(&s), &mut FlcPlanner::paper(), &cfg, &u, 7);
});

#![no_main]
// Batches of actions into the learning environments' batch: the bytes are little-endian f64
// actions (NaN, infinities, huge values and wrong lengths included) for two environments,
// stepped in turn, serially, in parallel or adaptively (chosen by the first value's top bits).
// Never a panic: a non-finite action or a wrong shape is an error naming it, and the batch
// steps on after an error; finite actions give observations within bounds.
use fuzzypilot::StudyConfig;
use fuzzypilot::gym::{NavBatch, ObservationKind, RewardWeights, StepEnd, Stepping};
use fuzzypilot_sim::Density;

/// A fresh batch per input, so that every finding replays (two environments generated).
fn batch() -> NavBatch {
    NavBatch::new(&StudyConfig::default(), Density::Simple, 3, 2, ObservationKind::Paper, RewardWeights::default(), None)
        .unwrap()
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let vals: Vec<f64> = data
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let mut b = batch();
    let ways = [Stepping::Adaptive, Stepping::Serial, Stepping::Parallel];
    b.set_stepping(ways[(vals.first().map_or(0, |v| v.to_bits() >> 62) % 3) as usize]);
    let bounds = b.obs_bounds();
    let (mut obs, mut fin, mut rew) = (vec![0.0; 12], vec![0.0; 12], vec![0.0; 2]);
    let mut ends = vec![StepEnd::default(); 2];
    // The first value picks a batch length (to try wrong shapes), the rest are the actions.
    let len = vals.first().map_or(4, |v| if v.is_finite() && v.abs() < 8.0 { v.abs() as usize } else { 4 });
    for chunk in vals.get(1..).unwrap_or(&[]).chunks(len.max(1)) {
        match b.step(chunk, &mut obs, &mut fin, &mut rew, &mut ends) {
            Ok(()) => {
                assert_eq!(chunk.len(), 4);
                assert!(chunk.iter().all(|a| a.is_finite()));
                for o in obs.chunks(6) {
                    for (v, (lo, hi)) in o.iter().zip(&bounds) {
                        assert!(*v >= *lo && *v <= *hi, "{v} outside [{lo}, {hi}]");
                    }
                }
            }
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains("actions must have shape") || m.contains("must be finite"), "{m}");
            }
        }
    }
});

//! Env-steps per second of the learning environments' batch in Rust alone (no Python), with
//! a fixed pattern of actions on density simple, resets included, and the share of resets:
//! `cargo run --release --example gym_steps -- [N] [STEPS] [POOL] [serial|parallel|adaptive]
//! [random]` (docs/learning.md). With `POOL` (0: none), the episodes cycle through the
//! study's first `POOL` environments, each generated once; the fourth word fixes how the batch
//! steps (adaptive by default); `random` draws the actions uniformly from [-1, 1] instead
//! (as `examples/gym_bench.py` does), which turns the vehicle more and senses more often.
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use fuzzypilot::StudyConfig;
use fuzzypilot::gym::{NavBatch, ObservationKind, RewardWeights, StepEnd, Stepping};
use fuzzypilot_sim::Density;

fn main() {
    let words: Vec<String> = std::env::args().skip(1).collect();
    let stepping = words
        .get(3)
        .map_or(Ok(Stepping::Adaptive), |w| Stepping::parse(w))
        .unwrap();
    let args: Vec<usize> = words.iter().take(3).map(|a| a.parse().unwrap()).collect();
    let (n, steps) = (
        args.first().copied().unwrap_or(1024),
        args.get(1).copied().unwrap_or(2000),
    );
    let pool = args.get(2).copied().filter(|&p| p > 0);
    let cfg = StudyConfig::default();
    let t_new = Instant::now();
    let mut b = NavBatch::pooled(
        &cfg,
        Density::Simple,
        0,
        n,
        ObservationKind::Paper,
        RewardWeights::default(),
        None,
        pool,
    )
    .unwrap();
    b.set_stepping(stepping);
    let first = t_new.elapsed().as_secs_f64();
    let (mut obs, mut fin, mut rew) = (vec![0.0; 6 * n], vec![0.0; 6 * n], vec![0.0; n]);
    let mut ends = vec![StepEnd::default(); n];
    let mut act = vec![0.0; 2 * n];
    let random = words.get(4).is_some_and(|w| w == "random");
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let t0 = Instant::now();
    let mut ended = 0;
    let before = b.generated();
    for k in 0..steps {
        for (j, a) in act.chunks_mut(2).enumerate() {
            if random {
                a[0] = rng.random_range(-1.0..=1.0);
                a[1] = rng.random_range(-1.0..=1.0);
            } else {
                a[0] = (((k * 7 + j * 13) % 17) as f64 / 8.0 - 1.0) * 0.5;
                a[1] = ((k + j) % 3) as f64 - 1.0;
            }
        }
        b.step(&act, &mut obs, &mut fin, &mut rew, &mut ends)
            .unwrap();
        ended += ends.iter().filter(|e| e.terminated || e.truncated).count();
    }
    let dt = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    for i in 0..20u64 {
        let _ = cfg
            .generate(
                Density::Simple,
                fuzzypilot_sim::env_seed(1, Density::Simple, i),
            )
            .unwrap();
    }
    let reset = t1.elapsed().as_secs_f64() / 20.0;
    let generated = b.generated() - before;
    println!(
        "N = {n}, pool {pool:?}, {stepping:?}: first episodes {first:.2} s; {:.0} env-steps/s over {steps} steps, {ended} episodes ended, {generated} environments generated; one generation {:.2} ms, {:.0} % of the time",
        (n * steps) as f64 / dt,
        reset * 1e3,
        100.0 * generated as f64 * reset / dt / rayon::current_num_threads() as f64
    );
}

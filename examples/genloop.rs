//! Profiling helper: generates 60 environments.
use fuzzypilot_sim::*;
fn main() {
    let mut n = 0;
    for i in 0..20 {
        for d in Density::ALL {
            n += generate(
                d,
                env_seed(0, d, i),
                &GeneratorConfig::default(),
                &UavParams::default(),
            )
            .unwrap()
            .attempts;
        }
    }
    println!("{n}");
}

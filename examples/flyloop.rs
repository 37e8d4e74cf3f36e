//! Profiling helper: one moderate environment flown by the FLC 30 times.
use fuzzypilot_sim::*;
fn main() {
    let g = generate(
        Density::Moderate,
        env_seed(0, Density::Moderate, 0),
        &GeneratorConfig::default(),
        &UavParams::default(),
    )
    .unwrap();
    let fc = FlightConfig {
        record: false,
        ..Default::default()
    };
    let mut steps = 0;
    for _ in 0..30 {
        steps += fly(&g.scenario, &g.world, &mut FlcPlanner::paper(), &fc)
            .unwrap()
            .steps;
    }
    println!("{steps}");
}

//! How far from zero is the `closing_speed` input in a static world? The paper's controller
//! flies generated environments with `closing_speed` added as an input that no rule reads
//! (its flights are the paper's), and every step with an obstacle in view is a sample of the
//! estimate's error: a static obstacle has no speed of its own.
//!
//! `cargo run --release --example closing_speed -- [RUNS] [SEED]` (docs/controller.md).
use std::sync::Arc;

use fuzzypilot_fuzzy::{Engine, InputVariable, Shape, Term};
use fuzzypilot_sim::*;

/// The FLC, recording `closing_speed` whenever an obstacle is in view.
struct Recorder {
    flc: FlcPlanner,
    samples: Vec<f64>,
}

impl Planner for Recorder {
    fn name(&self) -> &str {
        "flc"
    }
    fn needs(&self) -> SensorNeeds {
        self.flc.needs()
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let c = self.flc.command(obs);
        if obs.nearest.is_some() {
            self.samples.push(self.flc.last_inputs()[4]);
        }
        c
    }
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (runs, seed) = (
        args.first().copied().unwrap_or(50),
        args.get(1).copied().unwrap_or(0),
    );
    let mut fis = paper_fis();
    fis.inputs.push(InputVariable {
        name: "closing_speed".into(),
        min: -20.0,
        max: 20.0,
        lock_range: false,
        terms: vec![Term::new(
            "any",
            Shape::Rectangle {
                start: -20.0,
                end: 20.0,
            },
        )],
    });
    let engine = Arc::new(Engine::new(fis).unwrap());
    let mut samples = Vec::new();
    for density in Density::ALL {
        for i in 0..runs {
            let g = generate(
                density,
                env_seed(seed, density, i),
                &GeneratorConfig::default(),
                &UavParams::default(),
            )
            .unwrap();
            let mut r = Recorder {
                flc: FlcPlanner::new(engine.clone()).unwrap(),
                samples: Vec::new(),
            };
            fly(&g.scenario, &g.world, &mut r, &FlightConfig::default()).unwrap();
            samples.extend(r.samples);
        }
    }
    let mut abs: Vec<f64> = samples.iter().map(|v| v.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let q = |p: f64| abs[((abs.len() - 1) as f64 * p).round() as usize];
    let mean = abs.iter().sum::<f64>() / abs.len() as f64;
    println!(
        "{} steps with an obstacle in view ({runs} environments per density, seed {seed}): |closing_speed| mean {mean:.3} m/s, median {:.3}, 95th percentile {:.3}, 99th {:.3}, max {:.1}",
        abs.len(),
        q(0.5),
        q(0.95),
        q(0.99),
        q(1.0)
    );
}

//! A sweep of the FLC's obstacle membership functions on the tuning environments of
//! `tune_apf` (master seed 1000, disjoint from the study's): the obstacle-distance breakpoints
//! (10, 25, 40 m) scaled by `sd`, the obstacle-angle breakpoints scaled by `sa`. Ranked by
//! failures, then mean D / straight line. Run: `cargo run --release --example tune_flc`.
#[path = "common/tuning.rs"]
mod tuning;

use std::sync::Arc;

use fuzzypilot_fuzzy::{Engine, Shape};
use fuzzypilot_sim::*;

/// The shape with every vertex of a Triangle or Trapezoid mapped by `f`.
fn map_vertices(shape: &Shape, f: impl Fn(f64) -> f64) -> Shape {
    match *shape {
        Shape::Triangle { a, b, c } => Shape::Triangle {
            a: f(a),
            b: f(b),
            c: f(c),
        },
        Shape::Trapezoid { a, b, c, d } => Shape::Trapezoid {
            a: f(a),
            b: f(b),
            c: f(c),
            d: f(d),
        },
        ref s => s.clone(),
    }
}

fn scaled(sd: f64, sa: f64) -> Engine {
    let mut fis = paper_fis();
    for t in &mut fis.inputs[0].terms {
        let f = |x: f64| if x <= 40.0 { x * sd } else { x };
        t.shape = match (t.name.as_str(), &t.shape) {
            ("very_far", s) => s.clone(),
            // `far` keeps its plateau from 50 m on; its rise moves with the scale.
            ("far", &Shape::Trapezoid { a, b, c, d }) => Shape::Trapezoid {
                a: f(a),
                b: f(b).min(c),
                c,
                d,
            },
            (_, s) => map_vertices(s, f),
        };
    }
    for t in &mut fis.inputs[1].terms {
        t.shape = map_vertices(&t.shape, |x| (x * sa).clamp(-90.0, 90.0));
    }
    Engine::new(fis).unwrap()
}

fn main() {
    let envs = tuning::tuning_set();
    let mut results = Vec::new();
    for &sd in &[0.6, 0.8, 1.0, 1.2, 1.4] {
        for &sa in &[0.7, 1.0, 1.3] {
            let e = Arc::new(scaled(sd, sa));
            let (fails, mean) = tuning::score(&envs, || FlcPlanner::new(e.clone()).unwrap());
            println!(
                "sd {sd:>4} sa {sa:>4}: failures {fails:>3}/{}  mean D/straight {mean:.3}",
                envs.len()
            );
            results.push((fails, mean, sd, sa));
        }
    }
    results.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    println!(
        "best: sd {} sa {} ({} failures of {})",
        results[0].2,
        results[0].3,
        results[0].0,
        envs.len()
    );
}

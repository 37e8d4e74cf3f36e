//! Latency of the paper's controller: one evaluation and batch throughput.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let engine = fuzzypilot_sim::paper_engine();
    let mut ws = engine.workspace();
    let mut out = [0.0; 2];
    // An obstacle in view (several rules fire) and open sky (few fire), each a full
    // evaluation: a workspace returns an output's last value when its levels repeat, so the
    // workspace forgets them first (a few stores).
    for (name, x) in [
        ("obstacle_in_view", [20.0, 10.0, 3000.0, 30.0]),
        ("open_sky", [100.0, 0.0, 3000.0, 12.0]),
    ] {
        c.bench_function(&format!("paper_flc/evaluate/{name}"), |b| {
            b.iter(|| {
                ws.reset();
                engine.process(black_box(&x), &mut ws, &mut out)
            })
        });
    }
    // The same row again: both outputs' levels repeat (half a flight's evaluations do).
    c.bench_function("paper_flc/evaluate/levels_repeated", |b| {
        b.iter(|| engine.process(black_box(&[20.0, 10.0, 3000.0, 30.0]), &mut ws, &mut out))
    });
    let n = 10_000;
    let x: Vec<f64> = (0..n)
        .flat_map(|i| {
            let f = i as f64;
            [
                (f * 7.3) % 100.0,
                (f * 13.1) % 180.0 - 90.0,
                (f * 37.7) % 4000.0,
                (f * 3.9) % 360.0 - 180.0,
            ]
        })
        .collect();
    let mut y = vec![0.0; 2 * n];
    let mut g = c.benchmark_group("paper_flc/batch");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("10000_rows", |b| {
        b.iter(|| {
            engine
                .evaluate_batch(black_box(&x), &mut ws, &mut y)
                .unwrap()
        })
    });
    g.finish();
    smooth(c);
}

/// A Mamdani system whose aggregate is not piecewise linear (Gaussian and bell terms, the
/// probabilistic sum): exact mode's adaptive quadrature against fuzzylite's way, 1000 samples.
fn smooth(c: &mut Criterion) {
    use fuzzypilot_fuzzy::{Engine, Mode, fll};
    let text = include_str!("../tests/data/smooth_mamdani.fll");
    let e = Engine::new(fll::parse_str(text, "smooth.fll").unwrap()).unwrap();
    let mut ws = e.workspace();
    let mut out = [0.0];
    for (name, mode) in [("exact", Mode::Exact), ("fuzzylite_1000", Mode::Fuzzylite)] {
        c.bench_function(&format!("smooth_mamdani/centroid/{name}"), |b| {
            b.iter(|| e.process_mode(black_box(&[0.35]), &mut ws, &mut out, mode))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Profiling helper: the best of 15 timings of 1 M evaluations of the paper's controller at
//! the two inputs of `benches/rule_eval.rs`, the workspace reset before each as there (a
//! noisy VM needs the minimum, not the mean). `fixedloop CASE N` times N evaluations of one
//! case once (for callgrind); `fixedloop CASE N repeat` keeps the workspace, as
//! `paper_flc/evaluate/levels_repeated` does.
fn main() {
    let e = fuzzypilot_sim::paper_engine();
    let mut ws = e.workspace();
    let mut out = [0.0; 2];
    let only: Option<usize> = std::env::args().nth(1).and_then(|a| a.parse().ok());
    let (reps, n): (usize, usize) = match std::env::args().nth(2).and_then(|a| a.parse().ok()) {
        Some(n) => (1, n),
        None => (15, 1_000_000),
    };
    let repeat = std::env::args().nth(3).is_some_and(|w| w == "repeat");
    let cases = [[20.0, 10.0, 3000.0, 30.0], [100.0, 0.0, 3000.0, 12.0]];
    for (i, x) in cases.into_iter().enumerate() {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let mut best = f64::INFINITY;
        for _ in 0..reps {
            let t = std::time::Instant::now();
            for _ in 0..n {
                if !repeat {
                    ws.reset();
                }
                e.process(std::hint::black_box(&x), &mut ws, &mut out);
                std::hint::black_box(&out);
            }
            best = best.min(t.elapsed().as_nanos() as f64 / 1e6);
        }
        println!("{x:?} -> {out:?}: {best:.1} ns");
    }
}

//! Profiling helper: evaluates the paper's controller many times (2 M, or the first argument).
fn main() {
    let e = fuzzypilot_sim::paper_engine();
    let mut ws = e.workspace();
    let mut out = [0.0; 2];
    let mut acc = 0.0;
    for i in 0..std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2_000_000u64)
    {
        let f = i as f64;
        e.process(
            &[
                (f * 0.37) % 60.0,
                (f * 1.3) % 180.0 - 90.0,
                3000.0,
                (f * 0.7) % 360.0 - 180.0,
            ],
            &mut ws,
            &mut out,
        );
        acc += out[0] + out[1];
    }
    println!("{acc}");
}

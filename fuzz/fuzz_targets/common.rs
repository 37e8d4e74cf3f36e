// Shared check: parse never panics; a system that compiles writes back to text that parses,
// compiles and evaluates bit-identically on a few rows.
use fuzzypilot_fuzzy::{Engine, Format, load_str, to_string};

pub fn check(data: &[u8], format: Format) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(fis) = load_str(text, format, "fuzz") else { return };
    let Ok(engine) = Engine::new(fis) else { return };
    let Ok(written) = to_string(engine.fis(), format) else { return };
    let back = load_str(&written, format, "rewritten").expect("written text parses");
    let again = Engine::new(back).expect("written system compiles");
    let (ni, no) = (engine.n_inputs(), engine.n_outputs());
    let (mut w1, mut w2) = (engine.workspace(), again.workspace());
    let (mut o1, mut o2) = (vec![0.0; no], vec![0.0; no]);
    for k in 0..4 {
        let x: Vec<f64> = engine.fis().inputs.iter().map(|v| v.min + (v.max - v.min) * k as f64 / 3.0).collect();
        assert_eq!(x.len(), ni);
        engine.process(&x, &mut w1, &mut o1);
        again.process(&x, &mut w2, &mut o2);
        for (a, b) in o1.iter().zip(&o2) {
            assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{a} != {b}");
        }
    }
}

//! fuzzylite's 39 example systems (`../shared/fuzzylite-examples`, read in place: fuzzylite is
//! GPL and nothing of it is copied here), each as `.fll` and `.fis`, evaluated in both modes
//! against the dataset (`.fld`) fuzzylite computed from the `.fll`. When the folder is absent
//! the test says so and checks nothing else.
//!
//! What must hold (docs/fuzzylite.md explains every exception):
//! - every `.fll` loads, and in `fuzzylite` mode matches its dataset to 1e-5 of each output's
//!   range (the goal of the issue, met by all 39);
//! - every `.fis` loads except the three chained systems, which .fis cannot express (the error
//!   says so); in `fuzzylite` mode it matches the dataset to 1e-5 where nothing the format drops
//!   matters, and to the sampling error (1e-3) where fuzzylite's export dropped the resolution;
//! - in `exact` mode every file matches to the sampling error, except where a documented
//!   difference of meaning applies;
//! - what we write back as FLL reads back into the same system, bit for bit.

use std::path::{Path, PathBuf};

use fuzzypilot_fuzzy::{Engine, Format, Mode, load, load_str, to_string};

/// `$FUZZYLITE_EXAMPLES`, else `../shared/fuzzylite-examples` beside the checkout.
fn root() -> PathBuf {
    std::env::var_os("FUZZYLITE_EXAMPLES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/fuzzylite-examples")
        })
}

fn systems(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "fll") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The dataset: rows of inputs then outputs (`nan` allowed, `inf` where fuzzylite gave it).
fn dataset(p: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(p.with_extension("fld")).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|v| v.parse::<f64>().unwrap())
                .collect()
        })
        .collect()
}

/// The worst difference over the dataset, as a fraction of each output's range (of 1 for an
/// output with an empty range); NaN and equal infinities agree, NaN against a number does not.
fn worst(engine: &Engine, rows: &[Vec<f64>], mode: Mode) -> f64 {
    let (ni, no) = (engine.n_inputs(), engine.n_outputs());
    let mut ws = engine.workspace();
    let mut out = vec![0.0; no];
    let mut w = 0.0f64;
    for r in rows {
        engine.process_mode(&r[..ni], &mut ws, &mut out, mode);
        for (k, (a, b)) in out.iter().zip(&r[ni..ni + no]).enumerate() {
            let v = &engine.fis().outputs[k];
            let span = if v.max > v.min { v.max - v.min } else { 1.0 };
            let d = if a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) {
                0.0
            } else if a.is_nan() || b.is_nan() {
                f64::INFINITY
            } else {
                (a - b).abs() / span
            };
            w = w.max(d);
        }
    }
    w
}

fn name(p: &Path) -> String {
    p.strip_prefix(root())
        .unwrap()
        .with_extension("")
        .display()
        .to_string()
}

/// Systems whose exact-mode answers differ from fuzzylite's by more than its sampling error,
/// and why (docs/fuzzylite.md).
const EXACT_DIFFERS: &[(&str, &str)] = &[
    (
        "mamdani/Laundry",
        "fuzzylite's MeanOfMaximum averages the first plateau of the maximum only",
    ),
    (
        "takagi-sugeno/matlab/invkine1",
        "fuzzylite leaves rules with activation below 1e-6 unfired",
    ),
    (
        "takagi-sugeno/matlab/invkine2",
        "fuzzylite leaves rules with activation below 1e-6 unfired",
    ),
];

/// .fis files that cannot carry the system: chained rules (an output in an antecedent).
const FIS_CHAINED: &[&str] = &[
    "mamdani/Laundry",
    "mamdani/SimpleDimmerChained",
    "mamdani/SimpleDimmerInverse",
];

/// .fis files whose dataset depends on something the format drops.
const FIS_DROPS: &[(&str, &str)] = &[(
    "takagi-sugeno/approximation",
    "lock-previous: the dataset keeps the previous output where no rule fires",
)];

#[test]
fn fuzzylite_examples_agree_with_their_datasets() {
    let dir = root();
    if !dir.is_dir() {
        println!(
            "fuzzylite examples not found at {}: nothing checked (they live in ../shared)",
            dir.display()
        );
        return;
    }
    let files = systems(&dir);
    assert_eq!(files.len(), 39, "fuzzylite ships 39 example systems");
    let mut report = Vec::new();
    for f in &files {
        let n = name(f);
        let rows = dataset(f);
        let fll = Engine::new(load(f).unwrap_or_else(|e| panic!("{n}.fll: {e}"))).unwrap();
        let fl = worst(&fll, &rows, Mode::Fuzzylite);
        assert!(fl <= 1e-5, "{n}.fll in fuzzylite mode: {fl:e} of the range");
        let ex = worst(&fll, &rows, Mode::Exact);
        // Exact mode differs from fuzzylite's sampling by the sampling error where an output
        // integrates; weighted outputs do not sample.
        let integral = fll
            .fis()
            .outputs
            .iter()
            .any(|o| !o.defuzzifier.is_weighted());
        let exact_tol = if integral { 1e-3 } else { 1e-5 };
        match EXACT_DIFFERS.iter().find(|(k, _)| *k == n) {
            Some(_) => assert!(
                ex > exact_tol,
                "{n}: listed as differing but agrees ({ex:e})"
            ),
            None => assert!(ex <= exact_tol, "{n}.fll in exact mode: {ex:e}"),
        }
        // What we write reads back into the same system: equal outputs, bit for bit.
        let written = to_string(fll.fis(), Format::Fll).unwrap();
        let again = Engine::new(load_str(&written, Format::Fll, "rewritten").unwrap()).unwrap();
        assert_eq!(
            worst(&again, &rows, Mode::Fuzzylite).to_bits(),
            fl.to_bits(),
            "{n}: rewritten"
        );
        let fis_path = f.with_extension("fis");
        let fis = load(&fis_path);
        if FIS_CHAINED.contains(&n.as_str()) {
            let e = fis.expect_err("a chained .fis cannot load").to_string();
            assert!(e.contains("chained system"), "{n}.fis: {e}");
            report.push(format!(
                "{n}: fll {fl:.1e} / {ex:.1e}; fis refused (chained)"
            ));
            continue;
        }
        let fis = Engine::new(fis.unwrap_or_else(|e| panic!("{n}.fis: {e}"))).unwrap();
        let (ffl, fex) = (
            worst(&fis, &rows, Mode::Fuzzylite),
            worst(&fis, &rows, Mode::Exact),
        );
        if FIS_DROPS.iter().any(|(k, _)| *k == n) {
            assert!(ffl.is_infinite(), "{n}.fis: listed as dropping but agrees");
        } else {
            // The .fis carries no resolution: fuzzylite's default (100) applies, so integral
            // outputs agree to the sampling error and weighted ones exactly.
            let same_resolution = fll
                .fis()
                .outputs
                .iter()
                .all(|o| o.defuzzifier.resolution().is_none_or(|r| r == 100));
            let tol = if integral && !same_resolution {
                1e-3
            } else {
                1e-5
            };
            assert!(
                ffl <= tol,
                "{n}.fis in fuzzylite mode: {ffl:e} (tolerance {tol:e})"
            );
            if !EXACT_DIFFERS.iter().any(|(k, _)| *k == n) {
                assert!(fex <= exact_tol, "{n}.fis in exact mode: {fex:e}");
            }
        }
        report.push(format!(
            "{n}: fll {fl:.1e} / {ex:.1e}; fis {ffl:.1e} / {fex:.1e} (fuzzylite / exact mode)"
        ));
    }
    println!("{}", report.join("\n"));
}

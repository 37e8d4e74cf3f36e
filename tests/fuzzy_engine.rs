//! The fuzzy engine on its own: formats, errors, defuzzifiers, exactness, invariants.

use fuzzypilot_fuzzy::{Engine, FisError, Format, fll, load, load_str, to_string};
use proptest::prelude::*;

fn engine(text: &str) -> Engine {
    Engine::new(fll::parse_str(text, "<test>").unwrap()).unwrap()
}

fn eval(e: &Engine, x: &[f64]) -> Vec<f64> {
    let mut ws = e.workspace();
    let mut out = vec![0.0; e.n_outputs()];
    e.evaluate(x, &mut ws, &mut out).unwrap();
    out
}

const ONE: &str = "Engine: one
InputVariable: x
  range: 0 1
  term: a Ramp 0 1
  term: b Ramp 1 0
OutputVariable: y
  range: 0 4
  aggregation: Maximum
  defuzzifier: DEFUZZ
  default: nan
  term: t Triangle 0 1 2
  term: far Triangle 2 3 4
RuleBlock: r
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  rule: if x is a then y is t
";

#[test]
fn defuzzifiers_give_hand_computed_values() {
    // x = 0.5: triangle 0-1-2 clipped at 0.5 (a trapezoid 0, 0.5, 1.5, 2).
    let cases = [
        ("Centroid", 1.0),
        ("Bisector", 1.0),
        ("SmallestOfMaximum", 0.5),
        ("LargestOfMaximum", 1.5),
        ("MeanOfMaximum", 1.0),
    ];
    for (d, want) in cases {
        let e = engine(&ONE.replace("DEFUZZ", d));
        let got = eval(&e, &[0.5])[0];
        assert!((got - want).abs() < 1e-12, "{d}: {got}");
    }
    // Nothing fires at x = 0: NaN (the default).
    assert!(eval(&engine(&ONE.replace("DEFUZZ", "Centroid")), &[0.0])[0].is_nan());
}

#[test]
fn hedges_or_parentheses_and_weights_follow_fuzzylite() {
    let e = engine(&ONE.replace("DEFUZZ", "Centroid").replace(
        "rule: if x is a then y is t",
        "rule: if (x is very a or x is not b) and x is somewhat a then y is t with 0.5\n  rule: if x is any then y is far",
    ));
    let mut ws = e.workspace();
    let mut out = [0.0];
    e.evaluate(&[0.25], &mut ws, &mut out).unwrap();
    // very a = 0.0625, not b = 0.25 -> or 0.25; somewhat a = 0.5 -> and 0.25; weight 0.5.
    assert_eq!(ws.rule_activations(), &[0.125, 1.0]);
}

#[test]
fn default_and_lock_previous() {
    let text = ONE
        .replace("DEFUZZ", "Centroid")
        .replace("default: nan", "default: 3.5\n  lock-previous: true");
    let e = engine(&text);
    let mut ws = e.workspace();
    let mut out = [0.0];
    e.evaluate(&[0.0], &mut ws, &mut out).unwrap();
    assert_eq!(out[0], 3.5); // nothing fired, no previous value: the default
    e.evaluate(&[0.5], &mut ws, &mut out).unwrap();
    assert!((out[0] - 1.0).abs() < 1e-12);
    e.evaluate(&[0.0], &mut ws, &mut out).unwrap();
    assert!((out[0] - 1.0).abs() < 1e-12); // the previous value is kept
}

#[test]
fn exact_centroid_agrees_with_a_high_resolution_integral() {
    let e = fuzzypilot_sim::paper_engine();
    let mut ws = e.workspace();
    let mut out = [0.0; 2];
    let ranges = [(0.0, 1.0), (-30.0, 30.0)];
    for k in 0..60 {
        let f = k as f64;
        let x = [
            (f * 7.7) % 60.0,
            (f * 23.3) % 180.0 - 90.0,
            (f * 97.0) % 4000.0,
            (f * 41.0) % 360.0 - 180.0,
        ];
        e.evaluate(&x, &mut ws, &mut out).unwrap();
        for (o, &(lo, hi)) in ranges.iter().enumerate() {
            let n = 400_000;
            let h = (hi - lo) / n as f64;
            let (mut a, mut m) = (0.0, 0.0);
            for i in 0..n {
                let xi = lo + (i as f64 + 0.5) * h;
                let y = e.aggregated_membership(o, &ws, xi);
                a += y;
                m += xi * y;
            }
            let numeric = m / a;
            assert!(
                (out[o] - numeric).abs() <= 1e-9 * (hi - lo),
                "row {k} output {o}: {} vs {numeric}",
                out[o]
            );
        }
    }
}

#[test]
fn paper_controller_round_trips_through_every_format() {
    let fis = fuzzypilot_sim::paper_fis();
    let e0 = Engine::new(fis.clone()).unwrap();
    for f in [Format::Fll, Format::Fis, Format::Json] {
        let text = to_string(&fis, f).unwrap();
        let back = load_str(&text, f, "<rt>").unwrap();
        let e1 = Engine::new(back).unwrap();
        for k in 0..200 {
            let v = k as f64;
            let x = [
                (v * 3.1) % 100.0,
                (v * 11.0) % 180.0 - 90.0,
                (v * 29.0) % 5000.0,
                (v * 17.0) % 360.0 - 180.0,
            ];
            assert_eq!(eval(&e0, &x), eval(&e1, &x), "{f:?} row {k}");
        }
    }
}

fn err(text: &str, f: Format) -> String {
    match load_str(text, f, "bad.txt").and_then(Engine::new) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn malformed_files_name_file_line_and_problem() {
    assert_eq!(
        err(
            "Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Blob 1 2\n",
            Format::Fll
        ),
        "bad.txt:4: term `a` (Blob): unknown term type `Blob`"
    );
    assert_eq!(
        err(
            "Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 1 2\n",
            Format::Fll
        ),
        "bad.txt:4: term `a` (Triangle): expected 3 parameters, got 2"
    );
    assert_eq!(
        err("Engine: e\nInputVariable: x\n  range: 1 0\n", Format::Fll),
        "input variable `x`: reversed or empty range [1, 0] (min must be below max)"
    );
    assert_eq!(
        err("Engine: e\nInputVariable: x\n  rnge: 0 1\n", Format::Fll),
        "bad.txt:3: unknown input variable key `rnge`"
    );
    assert_eq!(err("", Format::Fll), "bad.txt:1: the file is empty");
    let rule = |r: &str| {
        format!(
            "{}  rule: {r}\n",
            ONE.replace("DEFUZZ", "Centroid")
                .split("  rule:")
                .next()
                .unwrap()
        )
    };
    assert_eq!(
        err(&rule("if z is a then y is t"), Format::Fll),
        "rule block `r`, rule 1 (`if z is a then y is t`): unknown input variable `z`"
    );
    assert_eq!(
        err(&rule("if x is c then y is t"), Format::Fll),
        "rule block `r`, rule 1 (`if x is c then y is t`): unknown term `c` of input variable `x`"
    );
    assert_eq!(
        err(&rule("if x is a y is t"), Format::Fll),
        "rule block `r`, rule 1 (`if x is a y is t`): missing `then`"
    );
    let fis = "[System]\nName='s'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n[Input1]\nName='x'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\nMF1='b':'trimf',[0 0.5 1]\n[Rules]\nRULE\n";
    assert_eq!(
        err(&fis.replace("RULE", "3, 1 (1) : 1"), Format::Fis),
        "bad.txt:18: rule index 3 is out of range for `x` (1 terms)"
    );
    assert_eq!(
        err(
            &fis.replace(
                "trimf',[0 0.5 1]\n[Output1]",
                "blobmf',[0 0.5 1]\n[Output1]"
            )
            .replace("RULE", "1, 1 (1) : 1"),
            Format::Fis
        ),
        "bad.txt:11: MF1: unknown membership function type `blobmf`"
    );
    assert_eq!(
        err(
            &fis.replace("RULE", "1, 1 (1) : 1")
                .replace("NumRules=1", "NumRules=2"),
            Format::Fis
        ),
        "bad.txt:6: NumRules=2 but the [Rules] section has 1 rules"
    );
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.fll");
    std::fs::write(&p, [0u8, 159, 146, 150]).unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.ends_with("x.fll:1: not a text file (invalid UTF-8 at byte 1)"),
        "{e}"
    );
    assert!(matches!(
        load(dir.path().join("x.doc")),
        Err(FisError::Invalid(_))
    ));
}

#[test]
fn matlab_sugeno_with_negation_and_or() {
    let text = "[System]\nName='s'\nType='sugeno'\nNumInputs=2\nNumOutputs=1\nNumRules=2\nAndMethod='prod'\nOrMethod='probor'\nDefuzzMethod='wtsum'\n[Input1]\nName='a'\nRange=[0 1]\nNumMFs=1\nMF1='hi':'trimf',[0 1 1]\n[Input2]\nName='b'\nRange=[0 1]\nNumMFs=1\nMF1='hi':'trimf',[0 1 1]\n[Output1]\nName='z'\nRange=[0 10]\nNumMFs=2\nMF1='c':'constant',[2]\nMF2='l':'linear',[1 2 3]\n[Rules]\n1 -1, 1 (1) : 2\n1 1, 2 (0.5) : 1\n";
    let e = Engine::new(load_str(text, Format::Fis, "s.fis").unwrap()).unwrap();
    // a = 0.5, b = 0.25: rule 1 = probor(0.5, 0.75) = 0.875 -> z = 2; rule 2 = 0.5 * 0.125.
    let y = eval(&e, &[0.5, 0.25])[0];
    let want = 0.875 * 2.0 + 0.5 * 0.125 * (0.5 + 0.5 + 3.0);
    assert!((y - want).abs() < 1e-12, "{y} vs {want}");
    let again = load_str(&to_string(e.fis(), Format::Fis).unwrap(), Format::Fis, "rt").unwrap();
    assert_eq!(eval(&Engine::new(again).unwrap(), &[0.5, 0.25])[0], y);
}

proptest! {
    #[test]
    fn paper_outputs_stay_in_range(od in 0.0f64..120.0, oa in -100.0f64..100.0, td in 0.0f64..6000.0, ta in -200.0f64..200.0) {
        let e = fuzzypilot_sim::paper_engine();
        let y = eval(&e, &[od, oa, td, ta]);
        prop_assert!((0.0..=1.0).contains(&y[0]));
        prop_assert!((-30.0..=30.0).contains(&y[1]));
    }

    #[test]
    fn memberships_are_in_unit_interval(x in -10.0f64..10.0, a in -5.0f64..0.0, w in 0.1f64..5.0, s in 0.1f64..5.0) {
        use fuzzypilot_fuzzy::{Shape, Term};
        let shapes = [
            Shape::Triangle { a, b: a + w, c: a + 2.0 * w },
            Shape::Trapezoid { a, b: a + w, c: a + 2.0 * w, d: a + 3.0 * w },
            Shape::Gaussian { mean: a, sd: w },
            Shape::Bell { center: a, width: w, slope: s },
            Shape::Sigmoid { inflection: a, slope: s },
            Shape::SShape { start: a, end: a + w },
            Shape::ZShape { start: a, end: a + w },
            Shape::PiShape { bottom_left: a, top_left: a + w, top_right: a + 2.0 * w, bottom_right: a + 3.0 * w },
            Shape::Cosine { center: a, width: w },
            Shape::Spike { center: a, width: w },
            Shape::SigmoidDifference { left: a, rising: s, falling: s, right: a + w },
            Shape::GaussianProduct { mean_a: a, sd_a: w, mean_b: a + w, sd_b: s },
        ];
        for sh in shapes {
            let m = Term::new("t", sh.clone()).membership(x, &[]);
            prop_assert!((0.0..=1.0).contains(&m), "{sh:?} at {x}: {m}");
        }
    }

    #[test]
    fn fll_round_trip_of_random_triangles(p in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 1..6), x in 0.0f64..10.0) {
        let mut terms = String::new();
        for (i, (a, b, c)) in p.iter().enumerate() {
            let mut v = [a * 10.0, b * 10.0, c * 10.0];
            v.sort_by(f64::total_cmp);
            terms.push_str(&format!("  term: t{i} Triangle {} {} {}\n", v[0], v[1], v[2]));
        }
        let rules: String = (0..p.len()).map(|i| format!("  rule: if x is t{i} then y is t{i}\n")).collect();
        let text = format!("Engine: r\nInputVariable: x\n  range: 0 10\n{terms}OutputVariable: y\n  range: 0 10\n  aggregation: Maximum\n  defuzzifier: Centroid\n{terms}RuleBlock: b\n  implication: Minimum\n{rules}");
        let e = engine(&text);
        let again = engine(&fll::to_string(e.fis()));
        let (a, b) = (eval(&e, &[x])[0], eval(&again, &[x])[0]);
        prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
        prop_assert!(a.is_nan() || (0.0..=10.0).contains(&a));
    }
}

#[test]
fn exact_mode_integrates_smooth_aggregates_without_a_resolution() {
    // Probabilistic aggregation of clipped Gaussian and bell terms: not piecewise linear. The
    // reference is the same aggregate written out here and integrated by Simpson's rule on
    // 2 million intervals (error far below 1e-12 of the range for these smooth pieces).
    use fuzzypilot_fuzzy::{Engine, Mode, fll};
    let text = include_str!("data/smooth_mamdani.fll");
    let gauss = |x: f64| (-(x - 3.0f64).powi(2) / (2.0 * 1.44)).exp();
    let bell = |x: f64| 1.0 / (1.0 + ((x - 7.0) / 1.5f64).abs().powf(4.0));
    for a in [0.2, 0.5, 0.85] {
        let agg = |x: f64| {
            let (p, q) = ((1.0f64 - a).min(gauss(x)), a.min(bell(x)));
            p + q - p * q
        };
        let n = 2_000_000;
        let h = 10.0 / n as f64;
        let (mut area, mut moment) = (0.0, 0.0);
        let mut cum = Vec::with_capacity(n + 1);
        cum.push(0.0);
        for i in 0..n {
            let (x0, x1) = (i as f64 * h, (i + 1) as f64 * h);
            let xm = 0.5 * (x0 + x1);
            let s = h / 6.0 * (agg(x0) + 4.0 * agg(xm) + agg(x1));
            area += s;
            moment += h / 6.0 * (x0 * agg(x0) + 4.0 * xm * agg(xm) + x1 * agg(x1));
            cum.push(area);
        }
        let k = cum.iter().position(|c| *c >= 0.5 * area).unwrap();
        let bisector = (k - 1) as f64 * h + (0.5 * area - cum[k - 1]) / (cum[k] - cum[k - 1]) * h;
        for (def, want, tol) in [
            ("Centroid", moment / area, 1e-11),
            ("Bisector", bisector, 1e-9),
        ] {
            let fis = fll::parse_str(&text.replace("Centroid 1000", def), "smooth.fll").unwrap();
            let e = Engine::new(fis).unwrap();
            let (mut ws, mut out) = (e.workspace(), [0.0]);
            e.evaluate_mode(&[a], &mut ws, &mut out, Mode::Exact)
                .unwrap();
            assert!(
                (out[0] - want).abs() < tol * 10.0,
                "{def} at {a}: {} vs {want}",
                out[0]
            );
            // The file's resolution does not matter in exact mode.
            let fis = fll::parse_str(
                &text.replace("Centroid 1000", &format!("{def} 37")),
                "s.fll",
            )
            .unwrap();
            let e = Engine::new(fis).unwrap();
            let mut o2 = [0.0];
            e.evaluate_mode(&[a], &mut e.workspace(), &mut o2, Mode::Exact)
                .unwrap();
            assert_eq!(o2[0].to_bits(), out[0].to_bits());
        }
    }
}

#[test]
fn a_system_mixing_tsukamoto_and_sugeno_outputs_survives_fis() {
    // Found by the parse_fis fuzzer: written as Type='tsukamoto', the Constant output must
    // still read as Takagi-Sugeno.
    use fuzzypilot_fuzzy::{Engine, Format, fll, load_str, to_string};
    let fis = fll::parse_str(
        "Engine: mix
InputVariable: x
  range: 0 1
  term: lo Triangle 0 0 1
  term: hi Triangle 0 1 1
OutputVariable: c
  range: 0 10
  defuzzifier: WeightedAverage
  term: a Constant 2
  term: b Constant 8
OutputVariable: s
  range: 0 1
  defuzzifier: WeightedAverage
  term: up Sigmoid 0.5 12
  term: down Ramp 1 0
RuleBlock:
  conjunction: Minimum
  rule: if x is lo then c is a and s is down
  rule: if x is hi then c is b and s is up
",
        "mix.fll",
    )
    .unwrap();
    let e = Engine::new(fis).unwrap();
    let text = to_string(e.fis(), Format::Fis).unwrap();
    assert!(text.contains("Type='tsukamoto'"), "{text}");
    let back = Engine::new(load_str(&text, Format::Fis, "mix.fis").unwrap()).unwrap();
    for x in [0.1, 0.4, 0.77] {
        let (mut o1, mut o2) = ([0.0; 2], [0.0; 2]);
        e.evaluate(&[x], &mut e.workspace(), &mut o1).unwrap();
        back.evaluate(&[x], &mut back.workspace(), &mut o2).unwrap();
        assert_eq!(o1, o2);
        // Takagi-Sugeno by hand: degrees 1 - x and x.
        assert!((o1[0] - ((1.0 - x) * 2.0 + x * 8.0)).abs() < 1e-12);
    }
}

proptest! {
    /// A workspace remembers each exact output's last levels and value; a sequence of
    /// evaluations through one workspace, with repeats, plateaus and no rule firing, gives
    /// bit for bit what a fresh workspace gives for each row (the paper's controller, and the
    /// other exact defuzzifiers).
    #[test]
    fn a_reused_workspace_gives_a_fresh_one_s_outputs_bit_for_bit(
        rows in proptest::collection::vec(
            (0usize..4, 0.0f64..120.0, -90.0f64..90.0, 0.0f64..4000.0, -180.0f64..180.0), 1..40),
        defuzz in 0usize..5,
    ) {
        let paper = fuzzypilot_sim::paper_engine();
        let name = ["Centroid", "Bisector", "SmallestOfMaximum", "LargestOfMaximum", "MeanOfMaximum"][defuzz];
        let one = engine(&ONE.replace("DEFUZZ", name));
        let (mut ws, mut ws1) = (paper.workspace(), one.workspace());
        let mut prev = [50.0, 0.0, 3000.0, 0.0];
        for (kind, a, b, c, d) in rows {
            // 0: the row before again; 1: a plateau of the inputs (far, ahead); else fresh.
            let x = match kind {
                0 => prev,
                1 => [120.0, 0.0, 4000.0, 0.0],
                _ => [a, b, c, d],
            };
            let mut out = [0.0; 2];
            paper.evaluate(&x, &mut ws, &mut out).unwrap();
            let fresh = eval(&paper, &x);
            prop_assert_eq!(out[0].to_bits(), fresh[0].to_bits());
            prop_assert_eq!(out[1].to_bits(), fresh[1].to_bits());
            let u = [(a / 120.0).min(1.0)];
            let mut y = [0.0];
            one.evaluate(&u, &mut ws1, &mut y).unwrap();
            prop_assert_eq!(y[0].to_bits(), eval(&one, &u)[0].to_bits());
            prev = x;
        }
    }
}

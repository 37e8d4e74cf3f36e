//! Writing `.fis` text: the system's type and methods, the variables (through the shape
//! table) and the rules as index rows. What the format cannot express is an error naming it.

use super::snake;
use crate::Engine;
use crate::error::FisError;
use crate::fll::fmt_num;
use crate::model::{Defuzzifier, Fis, OutputVariable, WeightedKind};
use crate::norm::{Hedge, SNorm, TNorm};
use crate::rule::Node;
use crate::term::{Shape, ShapeSpec, Term};

fn unsupported(reason: String) -> FisError {
    FisError::Unsupported {
        format: "MATLAB .fis",
        reason,
    }
}

/// Writes MATLAB `.fis` text. Fails (naming the feature) for what the format cannot express:
/// several rule blocks with different operators, hedges other than `not`, parentheses or mixed
/// connectives, terms without a MATLAB equivalent, heights.
pub fn to_string(fis: &Fis) -> Result<String, FisError> {
    let engine = Engine::new(fis.clone())?;
    let mut o = system(fis)?;
    for (i, v) in fis.inputs.iter().enumerate() {
        variable(&mut o, "Input", i + 1, &v.name, v.min, v.max, &v.terms)?;
    }
    for (i, v) in fis.outputs.iter().enumerate() {
        variable(&mut o, "Output", i + 1, &v.name, v.min, v.max, &v.terms)?;
    }
    o.push(String::new());
    o.push("[Rules]".into());
    for r in &engine.rules {
        o.push(rule_row(fis, &engine, r)?);
    }
    o.push(String::new());
    Ok(o.join("\n"))
}

fn tnorm_name(t: Option<TNorm>) -> String {
    match t {
        None | Some(TNorm::Minimum) => "min".to_string(),
        Some(TNorm::AlgebraicProduct) => "prod".to_string(),
        Some(o) => snake(o.name()),
    }
}

fn snorm_name(s: Option<SNorm>) -> String {
    match s {
        None | Some(SNorm::Maximum) => "max".to_string(),
        Some(SNorm::AlgebraicSum) => "probor".to_string(),
        Some(SNorm::UnboundedSum) => "sum".to_string(),
        Some(o) => snake(o.name()),
    }
}

/// The `[System]` section: MATLAB's mamdani and sugeno, and fuzzylite's tsukamoto and hybrid
/// (both kinds of output).
fn system(fis: &Fis) -> Result<Vec<String>, FisError> {
    let first = fis.rule_blocks.first();
    if fis.rule_blocks.iter().any(|b| {
        Some(b.conjunction) != first.map(|f| f.conjunction)
            || Some(b.disjunction) != first.map(|f| f.disjunction)
            || Some(b.implication) != first.map(|f| f.implication)
    }) {
        return Err(unsupported("rule blocks with different operators".into()));
    }
    let (weighted, integral): (Vec<&OutputVariable>, Vec<&OutputVariable>) = fis
        .outputs
        .iter()
        .partition(|o| o.defuzzifier.is_weighted());
    let tsukamoto = weighted.iter().any(|o| {
        o.defuzzifier.weighted_kind() == Some(WeightedKind::Tsukamoto)
            || o.terms
                .iter()
                .any(|t| crate::sampled::is_monotonic(&t.shape))
    });
    let kind = match (weighted.is_empty(), integral.is_empty()) {
        (_, true) if tsukamoto => "tsukamoto",
        (_, true) => "sugeno",
        (true, false) => "mamdani",
        (false, false) => "hybrid",
    };
    let sugeno = integral.is_empty();
    if weighted
        .iter()
        .any(|o| o.defuzzifier.name() != weighted[0].defuzzifier.name())
        || integral.iter().any(|o| {
            o.defuzzifier.name() != integral[0].defuzzifier.name()
                || o.aggregation != integral[0].aggregation
        })
    {
        return Err(unsupported(
            "outputs with different defuzzifiers or aggregations".into(),
        ));
    }
    if kind == "hybrid" && weighted[0].defuzzifier.name() != "WeightedAverage" {
        return Err(unsupported(
            "a hybrid system whose Takagi-Sugeno outputs are not WeightedAverage".into(),
        ));
    }
    let shown = integral.first().or(weighted.first()).copied();
    let defuzz = match shown.map(|o| o.defuzzifier) {
        Some(Defuzzifier::Centroid { .. }) | None => "centroid",
        Some(Defuzzifier::Bisector { .. }) => "bisector",
        Some(Defuzzifier::MeanOfMaximum { .. }) => "mom",
        Some(Defuzzifier::SmallestOfMaximum { .. }) => "som",
        Some(Defuzzifier::LargestOfMaximum { .. }) => "lom",
        Some(Defuzzifier::WeightedAverage { .. }) => "wtaver",
        Some(Defuzzifier::WeightedSum { .. }) => "wtsum",
    };
    let n_rules: usize = fis.rule_blocks.iter().map(|b| b.rules.len()).sum();
    let imp = match sugeno {
        true => "prod".to_string(),
        false => tnorm_name(first.and_then(|b| b.implication)),
    };
    Ok(vec![
        "[System]".to_string(),
        format!("Name='{}'", fis.name),
        format!("Type='{kind}'"),
        "Version=2.0".into(),
        format!("NumInputs={}", fis.inputs.len()),
        format!("NumOutputs={}", fis.outputs.len()),
        format!("NumRules={n_rules}"),
        format!(
            "AndMethod='{}'",
            tnorm_name(first.and_then(|b| b.conjunction))
        ),
        format!(
            "OrMethod='{}'",
            snorm_name(first.and_then(|b| b.disjunction))
        ),
        format!("ImpMethod='{imp}'"),
        format!(
            "AggMethod='{}'",
            snorm_name(integral.first().and_then(|o| o.aggregation))
        ),
        format!("DefuzzMethod='{defuzz}'"),
    ])
}

/// One `[Input{i}]` / `[Output{i}]` section.
fn variable(
    o: &mut Vec<String>,
    kind: &str,
    i: usize,
    name: &str,
    min: f64,
    max: f64,
    terms: &[Term],
) -> Result<(), FisError> {
    o.push(String::new());
    o.push(format!("[{kind}{i}]"));
    o.push(format!("Name='{name}'"));
    o.push(format!("Range=[{} {}]", fmt_num(min), fmt_num(max)));
    o.push(format!("NumMFs={}", terms.len()));
    for (k, t) in terms.iter().enumerate() {
        o.push(format!("MF{}={}", k + 1, mf(t)?));
    }
    Ok(())
}

/// A term as `'name':'type',[params]`, its parameters put in MATLAB's order by the shape
/// table (fuzzylite's own importer reads its extensions: rampmf, rectmf, ...).
fn mf(t: &Term) -> Result<String, FisError> {
    if t.height != 1.0 {
        return Err(unsupported(format!(
            "term `{}` has height {}; .fis has no heights",
            t.name, t.height
        )));
    }
    let (ty, p): (&str, Vec<f64>) = match &t.shape {
        Shape::Function { formula } => {
            return Ok(format!("'{}':'function',[{}]", t.name, formula.text()));
        }
        Shape::Linear { coefficients } => ("linear", coefficients.clone()),
        Shape::Discrete { .. } => ("discretemf", t.shape.params()),
        shape => {
            let spec = ShapeSpec::named(shape.type_name()).ok_or_else(|| {
                unsupported(format!(
                    "term `{}` is a {}, which .fis cannot express",
                    t.name,
                    shape.type_name()
                ))
            })?;
            let fl = shape.params();
            (
                spec.matlab,
                spec.matlab_order.iter().map(|&k| fl[k]).collect(),
            )
        }
    };
    let p: Vec<String> = p.iter().map(|x| fmt_num(*x)).collect();
    Ok(format!("'{}':'{}',[{}]", t.name, ty, p.join(" ")))
}

/// The `.fis` encoding of a proposition's hedges: `not` as the sign, then fuzzylite's
/// fractions (.2 very, .3 extremely, .4 very very).
fn hedge_code(h: &[Hedge]) -> Result<(bool, f64), FisError> {
    let (neg, rest) = match h {
        [Hedge::Not, rest @ ..] => (true, rest),
        rest => (false, rest),
    };
    let code = match rest {
        [] => 0.0,
        [Hedge::Very] => 0.2,
        [Hedge::Extremely] => 0.3,
        [Hedge::Very, Hedge::Very] => 0.4,
        _ => {
            return Err(unsupported(
                "hedges other than not, very, extremely and very very".into(),
            ));
        }
    };
    Ok((neg, code))
}

/// A compiled rule as `.fis` indices: `in1 in2, out1 (weight) : connective`.
fn rule_row(fis: &Fis, engine: &Engine, r: &crate::rule::CompiledRule) -> Result<String, FisError> {
    let mut ins = vec![0.0f64; fis.inputs.len()];
    let mut conn = None;
    for n in &r.postfix {
        match n {
            Node::Prop(p) => {
                if p.output.is_some() {
                    return Err(unsupported(
                        "output variables in antecedents (a chained system)".into(),
                    ));
                }
                if ins[p.input] != 0.0 {
                    return Err(unsupported("an input named twice in one rule".into()));
                }
                ins[p.input] = if p.term == usize::MAX {
                    0.99
                } else {
                    let (neg, code) = hedge_code(&p.hedges)?;
                    let k = (p.term - engine.input_offsets[p.input] + 1) as f64 + code;
                    if neg { -k } else { k }
                };
            }
            c => {
                let this = if matches!(c, Node::And) { 1 } else { 2 };
                if conn.is_some_and(|x| x != this) {
                    return Err(unsupported("rules mixing `and` and `or`".into()));
                }
                conn = Some(this);
            }
        }
    }
    let mut outs = vec![0.0f64; fis.outputs.len()];
    for c in &r.consequents {
        let (neg, code) = hedge_code(&c.hedges)?;
        let k = (c.term + 1) as f64 + code;
        outs[c.output] = if neg { -k } else { k };
    }
    let j = |v: &[f64]| v.iter().map(|x| fmt_num(*x)).collect::<Vec<_>>().join(" ");
    Ok(format!(
        "{}, {} ({}) : {}",
        j(&ins),
        j(&outs),
        fmt_num(r.weight),
        conn.unwrap_or(1)
    ))
}

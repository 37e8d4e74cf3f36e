//! MATLAB's `.fis` text format (Fuzzy Logic Toolbox): reading and writing, Mamdani and Sugeno.
//!
//! A `.fis` file carries no integration resolution: its Mamdani outputs are read as
//! `Centroid` (etc.) without one, so they are defuzzified exactly where the aggregate is
//! piecewise linear and otherwise at [`crate::DEFAULT_RESOLUTION`] samples, not MATLAB's 101.

use std::collections::HashMap;

use crate::error::FisError;
use crate::fll::fmt_num;
use crate::model::{Defuzzifier, Fis, InputVariable, OutputVariable, RuleBlock, WeightedKind};
use crate::norm::{Hedge, SNorm, TNorm};
use crate::term::{Shape, Term};

struct Sect {
    name: String,
    line: usize,
    keys: HashMap<String, (String, usize)>,
    order: Vec<String>,
    rules: Vec<(String, usize)>,
}

fn unquote(v: &str) -> &str {
    v.trim().trim_matches('\'')
}

fn numbers(v: &str) -> Option<Vec<f64>> {
    let v = v.trim().trim_start_matches('[').trim_end_matches(']');
    v.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().ok())
        .collect()
}

/// Parses `.fis` text. `file` names the source in error messages.
pub fn parse_str(text: &str, file: &str) -> Result<Fis, FisError> {
    let perr = |line: usize, reason: String| FisError::Parse {
        file: file.to_string(),
        line,
        reason,
    };
    let mut sections: Vec<Sect> = Vec::new();
    for (ln, raw) in text.lines().enumerate() {
        let line_no = ln + 1;
        // `%` starts a comment anywhere; fuzzylite's exports begin with a `#` comment line.
        let line = raw.split('%').next().unwrap_or("").trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if line.starts_with('[') && line.ends_with(']') {
            sections.push(Sect {
                name: line[1..line.len() - 1].to_string(),
                line: line_no,
                keys: HashMap::new(),
                order: vec![],
                rules: vec![],
            });
            continue;
        }
        let s = sections.last_mut().ok_or_else(|| {
            perr(
                line_no,
                format!("expected a `[System]` section before `{line}`"),
            )
        })?;
        if s.name == "Rules" {
            s.rules.push((line.to_string(), line_no));
            continue;
        }
        let (k, v) = line
            .split_once('=')
            .ok_or_else(|| perr(line_no, format!("expected `Key=value`, found `{line}`")))?;
        s.order.push(k.trim().to_string());
        s.keys
            .insert(k.trim().to_string(), (v.trim().to_string(), line_no));
    }
    let sys = sections
        .iter()
        .find(|s| s.name == "System")
        .ok_or_else(|| perr(1, "empty file or no `[System]` section".into()))?;
    let get = |s: &Sect, k: &str| -> Result<(String, usize), FisError> {
        s.keys
            .get(k)
            .cloned()
            .ok_or_else(|| perr(s.line, format!("section [{}] has no `{k}`", s.name)))
    };
    let count = |s: &Sect, k: &str| -> Result<usize, FisError> {
        let (v, l) = get(s, k)?;
        v.parse::<usize>()
            .map_err(|_| perr(l, format!("`{k}` must be a whole number, found `{v}`")))
    };
    let (kind, kl) = get(sys, "Type")?;
    // fuzzylite's exports add `tsukamoto` and `hybrid` (Mamdani and Takagi-Sugeno outputs in
    // one system) to MATLAB's two types.
    let kind = unquote(&kind).to_string();
    let sugeno = match kind.as_str() {
        "mamdani" | "hybrid" => false,
        "sugeno" | "tsukamoto" => true,
        other => {
            return Err(perr(
                kl,
                format!(
                    "unknown Type `{other}` (expected 'mamdani', 'sugeno', 'tsukamoto' or 'hybrid')"
                ),
            ));
        }
    };
    let method = |k: &str, default: &str| -> Result<(String, usize), FisError> {
        Ok(sys
            .keys
            .get(k)
            .map(|(v, l)| (unquote(v).to_string(), *l))
            .unwrap_or((default.to_string(), sys.line)))
    };
    // MATLAB's names, and fuzzylite's for its other norms (the class name in snake case).
    let tnorm = |k: &str, d: &str| -> Result<TNorm, FisError> {
        let (v, l) = method(k, d)?;
        match v.as_str() {
            "min" => Ok(TNorm::Minimum),
            "prod" => Ok(TNorm::AlgebraicProduct),
            other => TNorm::ALL
                .iter()
                .copied()
                .find(|t| snake(t.name()) == other)
                .ok_or_else(|| {
                    perr(
                        l,
                        format!("`{k}` `{v}` is not a T-norm (expected 'min', 'prod' or one of fuzzylite's: {})",
                            TNorm::ALL.iter().skip(2).map(|t| snake(t.name())).collect::<Vec<_>>().join(", ")),
                    )
                }),
        }
    };
    let snorm = |k: &str, d: &str| -> Result<SNorm, FisError> {
        let (v, l) = method(k, d)?;
        match v.as_str() {
            "max" => Ok(SNorm::Maximum),
            "probor" => Ok(SNorm::AlgebraicSum),
            "sum" => Ok(SNorm::UnboundedSum),
            other => SNorm::ALL
                .iter()
                .copied()
                .find(|t| snake(t.name()) == other)
                .ok_or_else(|| {
                    perr(
                        l,
                        format!("`{k}` `{v}` is not an S-norm (expected 'max', 'probor', 'sum' or one of fuzzylite's: {})",
                            SNorm::ALL.iter().skip(2).map(|t| snake(t.name())).collect::<Vec<_>>().join(", ")),
                    )
                }),
        }
    };
    let and = tnorm("AndMethod", "min")?;
    let or = snorm("OrMethod", "max")?;
    let imp = tnorm("ImpMethod", "min")?;
    let agg = snorm("AggMethod", "max")?;
    let (dm, dl) = method("DefuzzMethod", if sugeno { "wtaver" } else { "centroid" })?;
    let defuzz = match dm.as_str() {
        "centroid" => Defuzzifier::Centroid { resolution: None },
        "bisector" => Defuzzifier::Bisector { resolution: None },
        "mom" => Defuzzifier::MeanOfMaximum { resolution: None },
        "som" => Defuzzifier::SmallestOfMaximum { resolution: None },
        "lom" => Defuzzifier::LargestOfMaximum { resolution: None },
        "wtaver" => Defuzzifier::WeightedAverage { kind: None },
        "wtsum" => Defuzzifier::WeightedSum { kind: None },
        _ => return Err(perr(dl, format!("unknown DefuzzMethod `{dm}`"))),
    };
    // A tsukamoto system's outputs read each term by its kind (Automatic): monotonic terms by
    // Tsukamoto's inverse, Constant / Linear / Function ones as Takagi-Sugeno.
    if sugeno != defuzz.is_weighted() {
        return Err(perr(
            dl,
            format!(
                "DefuzzMethod `{dm}` does not fit a {} system",
                if sugeno { "sugeno" } else { "mamdani" }
            ),
        ));
    }
    let n_in = count(sys, "NumInputs")?;
    let n_out = count(sys, "NumOutputs")?;
    let var = |prefix: &str, i: usize| -> Result<&Sect, FisError> {
        let name = format!("{prefix}{i}");
        sections.iter().find(|s| s.name == name).ok_or_else(|| {
            perr(
                sys.line,
                format!("NumInputs/NumOutputs promise a [{name}] section, none found"),
            )
        })
    };
    let read_var = |s: &Sect, n_inputs: usize| -> Result<(String, f64, f64, Vec<Term>), FisError> {
        let (name, _) = get(s, "Name")?;
        let (r, rl) = get(s, "Range")?;
        let range = numbers(&r)
            .filter(|v| v.len() == 2)
            .ok_or_else(|| perr(rl, format!("Range must be `[min max]`, found `{r}`")))?;
        let n = count(s, "NumMFs")?;
        let mut terms = Vec::new();
        for k in 1..=n {
            let (mf, ml) = get(s, &format!("MF{k}"))?;
            let e = |reason: String| perr(ml, format!("MF{k}: {reason}"));
            let (tname, rest) = mf
                .split_once(':')
                .ok_or_else(|| e("expected `'name':'type',[params]`".into()))?;
            let (ty, params) = rest
                .split_once(',')
                .ok_or_else(|| e("expected `'type',[params]`".into()))?;
            let ty = unquote(ty);
            if ty == "function" {
                // fuzzylite's export of a Function term: `[formula]`.
                let text = params.trim().trim_start_matches('[').trim_end_matches(']');
                let formula = crate::formula::Formula::parse(text)
                    .map_err(|r| e(format!("function `{text}`: {r}")))?;
                terms.push(Term::new(unquote(tname), Shape::Function { formula }));
                continue;
            }
            let p = numbers(params)
                .ok_or_else(|| e(format!("parameters `{}` are not numbers", params.trim())))?;
            let need = |n: usize| {
                if p.len() == n {
                    Ok(())
                } else {
                    Err(e(format!("{ty} takes {n} parameters, got {}", p.len())))
                }
            };
            let shape = match ty {
                "trimf" => {
                    need(3)?;
                    Shape::Triangle {
                        a: p[0],
                        b: p[1],
                        c: p[2],
                    }
                }
                "trapmf" => {
                    need(4)?;
                    Shape::Trapezoid {
                        a: p[0],
                        b: p[1],
                        c: p[2],
                        d: p[3],
                    }
                }
                "gaussmf" => {
                    need(2)?;
                    Shape::Gaussian {
                        mean: p[1],
                        sd: p[0],
                    }
                }
                "gauss2mf" => {
                    need(4)?;
                    Shape::GaussianProduct {
                        mean_a: p[1],
                        sd_a: p[0],
                        mean_b: p[3],
                        sd_b: p[2],
                    }
                }
                "gbellmf" => {
                    need(3)?;
                    Shape::Bell {
                        center: p[2],
                        width: p[0],
                        slope: p[1],
                    }
                }
                "sigmf" => {
                    need(2)?;
                    Shape::Sigmoid {
                        inflection: p[1],
                        slope: p[0],
                    }
                }
                "dsigmf" => {
                    need(4)?;
                    Shape::SigmoidDifference {
                        left: p[1],
                        rising: p[0],
                        falling: p[2],
                        right: p[3],
                    }
                }
                "psigmf" => {
                    need(4)?;
                    Shape::SigmoidProduct {
                        left: p[1],
                        rising: p[0],
                        falling: p[2],
                        right: p[3],
                    }
                }
                "smf" => {
                    need(2)?;
                    Shape::SShape {
                        start: p[0],
                        end: p[1],
                    }
                }
                "zmf" => {
                    need(2)?;
                    Shape::ZShape {
                        start: p[0],
                        end: p[1],
                    }
                }
                "pimf" => {
                    need(4)?;
                    Shape::PiShape {
                        bottom_left: p[0],
                        top_left: p[1],
                        top_right: p[2],
                        bottom_right: p[3],
                    }
                }
                "constant" => {
                    need(1)?;
                    Shape::Constant { value: p[0] }
                }
                "linear" => {
                    need(n_inputs + 1)?;
                    Shape::Linear {
                        coefficients: p.clone(),
                    }
                }
                // fuzzylite's extensions, parameters in its own order.
                "rampmf" => {
                    need(2)?;
                    Shape::Ramp {
                        start: p[0],
                        end: p[1],
                    }
                }
                "rectmf" => {
                    need(2)?;
                    Shape::Rectangle {
                        start: p[0],
                        end: p[1],
                    }
                }
                "cosinemf" => {
                    need(2)?;
                    Shape::Cosine {
                        center: p[0],
                        width: p[1],
                    }
                }
                "spikemf" => {
                    need(2)?;
                    Shape::Spike {
                        center: p[0],
                        width: p[1],
                    }
                }
                "concavemf" => {
                    need(2)?;
                    Shape::Concave {
                        inflection: p[0],
                        end: p[1],
                    }
                }
                "discretemf" => {
                    if p.len() < 2 || p.len() % 2 != 0 {
                        return Err(e(format!(
                            "discretemf takes pairs of x y, got {} numbers",
                            p.len()
                        )));
                    }
                    Shape::Discrete {
                        xy: p.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
                    }
                }
                other => return Err(e(format!("unknown membership function type `{other}`"))),
            };
            terms.push(Term::new(unquote(tname), shape));
        }
        Ok((unquote(&name).to_string(), range[0], range[1], terms))
    };
    let mut fis = Fis {
        name: unquote(&get(sys, "Name")?.0).to_string(),
        description: String::new(),
        inputs: vec![],
        outputs: vec![],
        rule_blocks: vec![],
    };
    for i in 1..=n_in {
        let (name, min, max, terms) = read_var(var("Input", i)?, n_in)?;
        fis.inputs.push(InputVariable {
            name,
            min,
            max,
            lock_range: false,
            terms,
        });
    }
    for i in 1..=n_out {
        let (name, min, max, terms) = read_var(var("Output", i)?, n_in)?;
        // In a hybrid system an output of Constant / Linear / Function terms is Takagi-Sugeno.
        let weighted = sugeno
            || (kind == "hybrid"
                && terms.iter().all(|t| {
                    matches!(
                        t.shape,
                        Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. }
                    )
                }));
        fis.outputs.push(OutputVariable {
            name,
            min,
            max,
            lock_range: false,
            aggregation: if weighted { None } else { Some(agg) },
            defuzzifier: if weighted && !defuzz.is_weighted() {
                Defuzzifier::WeightedAverage { kind: None }
            } else {
                defuzz
            },
            default: None,
            lock_previous: false,
            terms,
        });
    }
    let mut rules = Vec::new();
    if let Some(rs) = sections.iter().find(|s| s.name == "Rules") {
        for (text, l) in &rs.rules {
            rules.push(rule_text(&fis, text).map_err(|r| perr(*l, r))?);
        }
    }
    if let Ok(n) = count(sys, "NumRules")
        && n != rules.len()
    {
        return Err(perr(
            get(sys, "NumRules")?.1,
            format!(
                "NumRules={n} but the [Rules] section has {} rules",
                rules.len()
            ),
        ));
    }
    fis.rule_blocks.push(RuleBlock {
        name: String::new(),
        conjunction: Some(and),
        disjunction: Some(or),
        implication: if sugeno { None } else { Some(imp) },
        rules,
    });
    Ok(fis)
}

/// Converts `1 2, 1 (1) : 1` into rule text.
fn rule_text(fis: &Fis, line: &str) -> Result<String, String> {
    let (lhs, conn) = line
        .split_once(':')
        .ok_or("a rule needs `: connective` (1 for and, 2 for or)")?;
    let conn = match conn.trim() {
        "1" => "and",
        "2" => "or",
        c => return Err(format!("rule connective `{c}` must be 1 (and) or 2 (or)")),
    };
    let (idx, weight) = lhs
        .split_once('(')
        .ok_or("a rule needs a weight in parentheses")?;
    let weight: f64 = weight
        .trim()
        .trim_end_matches(')')
        .trim()
        .parse()
        .map_err(|_| format!("rule weight `{}` is not a number", weight.trim()))?;
    let (ins, outs) = match idx.split_once(',') {
        Some((a, b)) => (a.to_string(), b.to_string()),
        None => {
            let all: Vec<&str> = idx.split_whitespace().collect();
            if all.len() != fis.inputs.len() + fis.outputs.len() {
                return Err(format!(
                    "expected {} input and {} output indices",
                    fis.inputs.len(),
                    fis.outputs.len()
                ));
            }
            (
                all[..fis.inputs.len()].join(" "),
                all[fis.inputs.len()..].join(" "),
            )
        }
    };
    // An index is a term number, negative for `not`; fuzzylite's exports add hedges as the
    // fraction: .2 very, .3 extremely, .4 very very, and 0.99 for `any`.
    let parse_idx = |s: &str| -> Result<Vec<(i64, &'static str)>, String> {
        s.split_whitespace()
            .map(|t| {
                let v = t
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or(format!("rule index `{t}` is not a number"))?;
                let (k, frac) = (v.trunc() as i64, ((v.abs().fract()) * 100.0).round() as i64);
                let hedge = match (k, frac) {
                    (_, 0) => "",
                    (0, 99) => "any",
                    (_, 20) => "very ",
                    (_, 30) => "extremely ",
                    (_, 40) => "very very ",
                    _ => {
                        return Err(format!(
                            "rule index `{t}` has a hedge code we do not know (fuzzylite writes .2 for very, .3 for extremely, .4 for very very and 0.99 for any)"
                        ));
                    }
                };
                Ok((k, hedge))
            })
            .collect()
    };
    let ins = parse_idx(&ins)?;
    let outs = parse_idx(&outs)?;
    if ins.len() != fis.inputs.len() || outs.len() != fis.outputs.len() {
        return Err(format!(
            "expected {} input and {} output indices, got {} and {}",
            fis.inputs.len(),
            fis.outputs.len(),
            ins.len(),
            outs.len()
        ));
    }
    let prop =
        |name: &str, terms: &[Term], (k, hedge): (i64, &str)| -> Result<Option<String>, String> {
            if hedge == "any" {
                return Ok(Some(format!("{name} is any")));
            }
            if k == 0 {
                return Ok(None);
            }
            let t = terms.get(k.unsigned_abs() as usize - 1).ok_or(format!(
                "rule index {k} is out of range for `{name}` ({} terms)",
                terms.len()
            ))?;
            Ok(Some(format!(
                "{name} is {}{hedge}{}",
                if k < 0 { "not " } else { "" },
                t.name
            )))
        };
    let mut ante = Vec::new();
    for (v, &k) in fis.inputs.iter().zip(&ins) {
        ante.extend(prop(&v.name, &v.terms, k)?);
    }
    let mut cons = Vec::new();
    for (v, &k) in fis.outputs.iter().zip(&outs) {
        cons.extend(prop(&v.name, &v.terms, k)?);
    }
    if ante.is_empty() {
        return Err("a rule needs at least one non-zero input index (fuzzylite writes a rule whose antecedent names only output variables, a chained system, this way: .fis cannot express it; read the .fll)".into());
    }
    if cons.is_empty() {
        return Err("a rule needs at least one non-zero output index".into());
    }
    let mut s = format!(
        "if {} then {}",
        ante.join(&format!(" {conn} ")),
        cons.join(" and ")
    );
    if weight != 1.0 {
        s.push_str(&format!(" with {}", fmt_num(weight)));
    }
    Ok(s)
}

/// fuzzylite's `.fis` name of a norm: its class name in snake case (`EinsteinProduct` ->
/// `einstein_product`).
fn snake(name: &str) -> String {
    let mut o = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                o.push('_');
            }
            o.push(c.to_ascii_lowercase());
        } else {
            o.push(c);
        }
    }
    o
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

fn unsupported(reason: String) -> FisError {
    FisError::Unsupported {
        format: "MATLAB .fis",
        reason,
    }
}

fn mf(t: &Term) -> Result<String, FisError> {
    if t.height != 1.0 {
        return Err(unsupported(format!(
            "term `{}` has height {}; .fis has no heights",
            t.name, t.height
        )));
    }
    let (ty, p): (&str, Vec<f64>) = match t.shape.clone() {
        Shape::Triangle { a, b, c } => ("trimf", vec![a, b, c]),
        Shape::Trapezoid { a, b, c, d } => ("trapmf", vec![a, b, c, d]),
        Shape::Gaussian { mean, sd } => ("gaussmf", vec![sd, mean]),
        Shape::GaussianProduct {
            mean_a,
            sd_a,
            mean_b,
            sd_b,
        } => ("gauss2mf", vec![sd_a, mean_a, sd_b, mean_b]),
        Shape::Bell {
            center,
            width,
            slope,
        } => ("gbellmf", vec![width, slope, center]),
        Shape::Sigmoid { inflection, slope } => ("sigmf", vec![slope, inflection]),
        Shape::SigmoidDifference {
            left,
            rising,
            falling,
            right,
        } => ("dsigmf", vec![rising, left, falling, right]),
        Shape::SigmoidProduct {
            left,
            rising,
            falling,
            right,
        } => ("psigmf", vec![rising, left, falling, right]),
        Shape::SShape { start, end } => ("smf", vec![start, end]),
        Shape::ZShape { start, end } => ("zmf", vec![start, end]),
        Shape::PiShape {
            bottom_left,
            top_left,
            top_right,
            bottom_right,
        } => ("pimf", vec![bottom_left, top_left, top_right, bottom_right]),
        Shape::Constant { value } => ("constant", vec![value]),
        Shape::Linear { coefficients } => ("linear", coefficients),
        // fuzzylite's extensions (its own importer reads them).
        Shape::Ramp { start, end } => ("rampmf", vec![start, end]),
        Shape::Rectangle { start, end } => ("rectmf", vec![start, end]),
        Shape::Cosine { center, width } => ("cosinemf", vec![center, width]),
        Shape::Spike { center, width } => ("spikemf", vec![center, width]),
        Shape::Concave { inflection, end } => ("concavemf", vec![inflection, end]),
        Shape::Discrete { xy } => ("discretemf", xy.iter().flat_map(|p| [p.0, p.1]).collect()),
        Shape::Function { formula } => {
            return Ok(format!("'{}':'function',[{}]", t.name, formula.text()));
        }
        #[allow(unreachable_patterns)]
        other => {
            return Err(unsupported(format!(
                "term `{}` is a {}, which .fis cannot express",
                t.name,
                other.type_name()
            )));
        }
    };
    Ok(format!(
        "'{}':'{}',[{}]",
        t.name,
        ty,
        p.iter().map(|x| fmt_num(*x)).collect::<Vec<_>>().join(" ")
    ))
}

/// Writes MATLAB `.fis` text. Fails (naming the feature) for what the format cannot express:
/// several rule blocks with different operators, hedges other than `not`, parentheses or mixed
/// connectives, terms without a MATLAB equivalent, heights.
pub fn to_string(fis: &Fis) -> Result<String, FisError> {
    let engine = crate::Engine::new(fis.clone())?;
    let first = fis.rule_blocks.first();
    if fis.rule_blocks.iter().any(|b| {
        Some(b.conjunction) != first.map(|f| f.conjunction)
            || Some(b.disjunction) != first.map(|f| f.disjunction)
            || Some(b.implication) != first.map(|f| f.implication)
    }) {
        return Err(unsupported("rule blocks with different operators".into()));
    }
    // MATLAB's mamdani and sugeno, and fuzzylite's tsukamoto and hybrid (both kinds of output).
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
    let tn = |t: Option<TNorm>| match t {
        None | Some(TNorm::Minimum) => Ok("min".to_string()),
        Some(TNorm::AlgebraicProduct) => Ok("prod".to_string()),
        Some(o) => Ok(snake(o.name())),
    };
    let sn = |s: Option<SNorm>| match s {
        None | Some(SNorm::Maximum) => Ok::<String, FisError>("max".to_string()),
        Some(SNorm::AlgebraicSum) => Ok("probor".to_string()),
        Some(SNorm::UnboundedSum) => Ok("sum".to_string()),
        Some(o) => Ok(snake(o.name())),
    };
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
    let mut o = vec![
        "[System]".to_string(),
        format!("Name='{}'", fis.name),
        format!("Type='{kind}'"),
        "Version=2.0".into(),
        format!("NumInputs={}", fis.inputs.len()),
        format!("NumOutputs={}", fis.outputs.len()),
        format!("NumRules={n_rules}"),
        format!("AndMethod='{}'", tn(first.and_then(|b| b.conjunction))?),
        format!("OrMethod='{}'", sn(first.and_then(|b| b.disjunction))?),
        format!(
            "ImpMethod='{}'",
            if sugeno {
                "prod".to_string()
            } else {
                tn(first.and_then(|b| b.implication))?
            }
        ),
        format!(
            "AggMethod='{}'",
            sn(integral.first().and_then(|o| o.aggregation))?
        ),
        format!("DefuzzMethod='{defuzz}'"),
    ];
    let mut var = |kind: &str,
                   i: usize,
                   name: &str,
                   min: f64,
                   max: f64,
                   terms: &[Term]|
     -> Result<(), FisError> {
        o.push(String::new());
        o.push(format!("[{kind}{i}]"));
        o.push(format!("Name='{name}'"));
        o.push(format!("Range=[{} {}]", fmt_num(min), fmt_num(max)));
        o.push(format!("NumMFs={}", terms.len()));
        for (k, t) in terms.iter().enumerate() {
            o.push(format!("MF{}={}", k + 1, mf(t)?));
        }
        Ok(())
    };
    for (i, v) in fis.inputs.iter().enumerate() {
        var("Input", i + 1, &v.name, v.min, v.max, &v.terms)?;
    }
    for (i, v) in fis.outputs.iter().enumerate() {
        var("Output", i + 1, &v.name, v.min, v.max, &v.terms)?;
    }
    o.push(String::new());
    o.push("[Rules]".into());
    for r in &engine.rules {
        let mut ins = vec![0.0f64; fis.inputs.len()];
        let mut conn = None;
        for n in &r.postfix {
            match n {
                crate::rule::Node::Prop(p) => {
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
                    let this = if matches!(c, crate::rule::Node::And) {
                        1
                    } else {
                        2
                    };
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
        o.push(format!(
            "{}, {} ({}) : {}",
            j(&ins),
            j(&outs),
            fmt_num(r.weight),
            conn.unwrap_or(1)
        ));
    }
    o.push(String::new());
    Ok(o.join("\n"))
}

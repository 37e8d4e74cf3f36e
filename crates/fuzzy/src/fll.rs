//! fuzzylite's FLL text format: reading and writing.
//!
//! Written from fuzzylite's documentation of the format: sections `Engine:`, `InputVariable:`,
//! `OutputVariable:`, `RuleBlock:`, each followed by indented `key: value` lines. Unknown keys are
//! errors (a typo must not silently change a system). `enabled: false` variables and blocks are
//! refused rather than ignored. Older files' `accumulation:` is read as `aggregation:`.

use crate::error::FisError;
use crate::model::{Defuzzifier, Fis, InputVariable, OutputVariable, RuleBlock, WeightedKind};
use crate::norm::{SNorm, TNorm};
use crate::term::{Shape, Term};

enum Section {
    None,
    Input,
    Output,
    Block,
}

fn num(s: &str) -> Option<f64> {
    s.parse::<f64>().ok()
}

/// Writes a number so that it reads back bit for bit (`nan`, `inf`, `-inf` for non-finite).
pub(crate) fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x == f64::INFINITY {
        "inf".into()
    } else if x == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{x}")
    }
}

fn parse_bool(v: &str) -> Result<bool, String> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(format!("expected `true` or `false`, found `{v}`")),
    }
}

fn parse_tnorm(v: &str) -> Result<Option<TNorm>, String> {
    if v == "none" || v.is_empty() {
        return Ok(None);
    }
    TNorm::from_name(v).map(Some).ok_or_else(|| {
        format!(
            "unknown T-norm `{v}` (expected one of {}, or none)",
            TNorm::ALL.map(|t| t.name()).join(", ")
        )
    })
}

fn parse_snorm(v: &str) -> Result<Option<SNorm>, String> {
    if v == "none" || v.is_empty() {
        return Ok(None);
    }
    SNorm::from_name(v).map(Some).ok_or_else(|| {
        format!(
            "unknown S-norm `{v}` (expected one of {}, or none)",
            SNorm::ALL.map(|t| t.name()).join(", ")
        )
    })
}

/// Parses `name Type p1 p2 ... [height]`.
pub(crate) fn parse_term(v: &str) -> Result<Term, String> {
    let mut it = v.split_whitespace();
    let name = it
        .next()
        .ok_or("a term needs a name, a type and parameters")?;
    let ty = it
        .next()
        .ok_or_else(|| format!("term `{name}` needs a type"))?;
    if ty == "Function" {
        // The rest of the line is the formula (it may hold spaces).
        let text = it.collect::<Vec<_>>().join(" ");
        let formula = crate::formula::Formula::parse(&text)
            .map_err(|e| format!("term `{name}` (Function `{text}`): {e}"))?;
        return Ok(Term::new(name, Shape::Function { formula }));
    }
    let mut params = Vec::new();
    for p in it {
        params
            .push(num(p).ok_or_else(|| format!("term `{name}`: parameter `{p}` is not a number"))?);
    }
    let mut height = 1.0;
    let strip = match (ty, Shape::arity(ty)) {
        (_, Some(n)) => params.len() == n + 1,
        ("Discrete", None) => params.len() % 2 == 1 && params.len() > 2,
        _ => false,
    };
    if strip {
        height = params.pop().unwrap_or(1.0);
    }
    let shape =
        Shape::from_params(ty, &params).map_err(|e| format!("term `{name}` ({ty}): {e}"))?;
    Ok(Term {
        name: name.to_string(),
        shape,
        height,
    })
}

/// Parses FLL text. `file` names the source in error messages.
pub fn parse_str(text: &str, file: &str) -> Result<Fis, FisError> {
    let mut fis = Fis {
        name: String::new(),
        description: String::new(),
        inputs: vec![],
        outputs: vec![],
        rule_blocks: vec![],
    };
    let mut section = Section::None;
    let mut seen_engine = false;
    for (ln, raw) in text.lines().enumerate() {
        let line_no = ln + 1;
        let err = |reason: String| FisError::Parse {
            file: file.to_string(),
            line: line_no,
            reason,
        };
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let (key, value) = match line.split_once(':') {
            Some((k, v)) => (k.trim(), v.trim()),
            None => return Err(err(format!("expected `key: value`, found `{line}`"))),
        };
        match key {
            "Engine" => {
                seen_engine = true;
                fis.name = value.to_string();
                section = Section::None;
                continue;
            }
            "InputVariable" => {
                fis.inputs.push(InputVariable {
                    name: value.to_string(),
                    min: 0.0,
                    max: 1.0,
                    lock_range: false,
                    terms: vec![],
                });
                section = Section::Input;
                continue;
            }
            "OutputVariable" => {
                fis.outputs.push(OutputVariable {
                    name: value.to_string(),
                    min: 0.0,
                    max: 1.0,
                    lock_range: false,
                    aggregation: None,
                    defuzzifier: Defuzzifier::Centroid { resolution: None },
                    default: None,
                    lock_previous: false,
                    terms: vec![],
                });
                section = Section::Output;
                continue;
            }
            "RuleBlock" => {
                fis.rule_blocks.push(RuleBlock {
                    name: value.to_string(),
                    conjunction: None,
                    disjunction: None,
                    implication: None,
                    rules: vec![],
                });
                section = Section::Block;
                continue;
            }
            _ => {}
        }
        if !seen_engine && !matches!(section, Section::Input | Section::Output | Section::Block) {
            return Err(err(format!("expected `Engine:` before `{key}`")));
        }
        match section {
            Section::None => match key {
                "description" => fis.description = value.to_string(),
                _ => return Err(err(format!("unknown engine key `{key}`"))),
            },
            Section::Input => {
                let v = fis.inputs.last_mut().expect("section implies a variable");
                input_key(v, key, value).map_err(err)?;
            }
            Section::Output => {
                let v = fis.outputs.last_mut().expect("section implies a variable");
                output_key(v, key, value).map_err(err)?;
            }
            Section::Block => {
                let b = fis.rule_blocks.last_mut().expect("section implies a block");
                block_key(b, key, value).map_err(err)?;
            }
        }
    }
    if !seen_engine {
        return Err(FisError::Parse {
            file: file.to_string(),
            line: 1,
            reason: "empty file or no `Engine:` line".into(),
        });
    }
    Ok(fis)
}

fn range(v: &str) -> Result<(f64, f64), String> {
    let p: Vec<&str> = v.split_whitespace().collect();
    match p.as_slice() {
        [a, b] => Ok((
            num(a).ok_or(format!("range `{a}` is not a number"))?,
            num(b).ok_or(format!("range `{b}` is not a number"))?,
        )),
        _ => Err(format!("`range` takes two numbers, found `{v}`")),
    }
}

/// `enabled: false` is refused: disabled `kinds` (variables, blocks) are not supported.
fn enabled(value: &str, what: String, kinds: &str) -> Result<(), String> {
    match parse_bool(value)? {
        true => Ok(()),
        false => Err(format!(
            "{what} is disabled; disabled {kinds} are not supported"
        )),
    }
}

fn input_key(v: &mut InputVariable, key: &str, value: &str) -> Result<(), String> {
    match key {
        "description" => {}
        "enabled" => enabled(value, format!("input variable `{}`", v.name), "variables")?,
        "range" => (v.min, v.max) = range(value)?,
        "lock-range" => v.lock_range = parse_bool(value)?,
        "term" => v.terms.push(parse_term(value)?),
        _ => return Err(format!("unknown input variable key `{key}`")),
    }
    Ok(())
}

fn output_key(v: &mut OutputVariable, key: &str, value: &str) -> Result<(), String> {
    match key {
        "description" => {}
        "enabled" => enabled(value, format!("output variable `{}`", v.name), "variables")?,
        "range" => (v.min, v.max) = range(value)?,
        "lock-range" => v.lock_range = parse_bool(value)?,
        "aggregation" | "accumulation" => v.aggregation = parse_snorm(value)?,
        "defuzzifier" => v.defuzzifier = defuzzifier(&v.name, value)?,
        "default" => {
            let d = num(value).ok_or_else(|| format!("default `{value}` is not a number"))?;
            v.default = if d.is_nan() { None } else { Some(d) };
        }
        "lock-previous" | "lock-valid" => v.lock_previous = parse_bool(value)?,
        "term" => v.terms.push(parse_term(value)?),
        _ => return Err(format!("unknown output variable key `{key}`")),
    }
    Ok(())
}

/// `Name [resolution]` for integral defuzzifiers, `Name [type]` for weighted ones.
fn defuzzifier(variable: &str, value: &str) -> Result<Defuzzifier, String> {
    let mut it = value.split_whitespace();
    let name = it.next().unwrap_or("none");
    let weighted = matches!(name, "WeightedAverage" | "WeightedSum");
    let (res, kind) = match it.next() {
        None => (None, None),
        Some(k) if weighted => (
            None,
            Some(WeightedKind::parse(k).ok_or_else(|| {
                format!(
                    "weighted defuzzifier type `{k}` is not Automatic, TakagiSugeno or Tsukamoto"
                )
            })?),
        ),
        Some(r) => (
            Some(
                r.parse::<u32>()
                    .map_err(|_| format!("resolution `{r}` is not a positive integer"))?,
            ),
            None,
        ),
    };
    if let Some(extra) = it.next() {
        return Err(format!("unexpected `{extra}` after the defuzzifier"));
    }
    if name == "none" {
        return Err(format!("output variable `{variable}` needs a defuzzifier"));
    }
    let d = Defuzzifier::from_name(name, res).ok_or_else(|| {
        format!("unknown defuzzifier `{name}` (expected Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum, WeightedAverage or WeightedSum)")
    })?;
    Ok(match d {
        Defuzzifier::WeightedAverage { .. } => Defuzzifier::WeightedAverage { kind },
        Defuzzifier::WeightedSum { .. } => Defuzzifier::WeightedSum { kind },
        d => d,
    })
}

fn block_key(b: &mut RuleBlock, key: &str, value: &str) -> Result<(), String> {
    match key {
        "description" => {}
        "enabled" => enabled(value, format!("rule block `{}`", b.name), "blocks")?,
        "conjunction" => b.conjunction = parse_tnorm(value)?,
        "disjunction" => b.disjunction = parse_snorm(value)?,
        "implication" => b.implication = parse_tnorm(value)?,
        "activation" => {
            if value != "General" && value != "none" && !value.is_empty() {
                return Err(format!(
                    "activation `{value}` is not supported (only General)"
                ));
            }
        }
        "rule" => b.rules.push(value.to_string()),
        _ => return Err(format!("unknown rule block key `{key}`")),
    }
    Ok(())
}

fn opt_name<T>(v: Option<T>, f: impl Fn(T) -> &'static str) -> &'static str {
    v.map_or("none", f)
}

fn term_line(t: &Term) -> String {
    let mut s = format!("  term: {} {}", t.name, t.type_name());
    if let Shape::Function { formula } = &t.shape {
        s.push(' ');
        s.push_str(formula.text());
    }
    for p in t.shape.params() {
        s.push(' ');
        s.push_str(&fmt_num(p));
    }
    if t.height != 1.0 {
        s.push(' ');
        s.push_str(&fmt_num(t.height));
    }
    s
}

/// Writes FLL text that fuzzylite itself loads.
pub fn to_string(fis: &Fis) -> String {
    let mut o = Vec::new();
    o.push(format!("Engine: {}", fis.name));
    if !fis.description.is_empty() {
        o.push(format!(
            "description: {}",
            fis.description.replace('\n', " ")
        ));
    }
    for v in &fis.inputs {
        o.push(format!("InputVariable: {}", v.name));
        o.push("  enabled: true".into());
        o.push(format!("  range: {} {}", fmt_num(v.min), fmt_num(v.max)));
        o.push(format!("  lock-range: {}", v.lock_range));
        o.extend(v.terms.iter().map(term_line));
    }
    for v in &fis.outputs {
        o.push(format!("OutputVariable: {}", v.name));
        o.push("  enabled: true".into());
        o.push(format!("  range: {} {}", fmt_num(v.min), fmt_num(v.max)));
        o.push(format!("  lock-range: {}", v.lock_range));
        o.push(format!(
            "  aggregation: {}",
            opt_name(v.aggregation, SNorm::name)
        ));
        let d = &v.defuzzifier;
        match (d.resolution(), d.weighted_kind()) {
            (Some(r), _) => o.push(format!("  defuzzifier: {} {r}", d.name())),
            (None, Some(k)) => o.push(format!("  defuzzifier: {} {}", d.name(), k.name())),
            (None, None) => o.push(format!("  defuzzifier: {}", d.name())),
        }
        o.push(format!(
            "  default: {}",
            fmt_num(v.default.unwrap_or(f64::NAN))
        ));
        o.push(format!("  lock-previous: {}", v.lock_previous));
        o.extend(v.terms.iter().map(term_line));
    }
    for b in &fis.rule_blocks {
        o.push(format!("RuleBlock: {}", b.name));
        o.push("  enabled: true".into());
        o.push(format!(
            "  conjunction: {}",
            opt_name(b.conjunction, TNorm::name)
        ));
        o.push(format!(
            "  disjunction: {}",
            opt_name(b.disjunction, SNorm::name)
        ));
        o.push(format!(
            "  implication: {}",
            opt_name(b.implication, TNorm::name)
        ));
        o.push("  activation: General".into());
        o.extend(b.rules.iter().map(|r| format!("  rule: {r}")));
    }
    o.push(String::new());
    o.join("\n")
}

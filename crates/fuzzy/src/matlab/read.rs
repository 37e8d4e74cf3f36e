//! Reading `.fis` text: sections of `Key=value` lines, the system's methods, the variables
//! with their membership functions (through the shape table), and the rules.

use std::collections::HashMap;

use super::{numbers, snake, unquote};
use crate::error::FisError;
use crate::fll::fmt_num;
use crate::model::{Defuzzifier, Fis, InputVariable, OutputVariable, RuleBlock};
use crate::norm::{SNorm, TNorm};
use crate::term::{Shape, ShapeSpec, Term};

/// One `[Section]` with its keys (value and line) and, for `[Rules]`, its lines.
struct Sect {
    name: String,
    line: usize,
    keys: HashMap<String, (String, usize)>,
    rules: Vec<(String, usize)>,
}

/// The sections of a file, and the file's name for errors.
struct Reader<'a> {
    file: &'a str,
    sections: Vec<Sect>,
}

/// The system's operators and defuzzifier.
struct Methods {
    kind: String,
    sugeno: bool,
    and: TNorm,
    or: SNorm,
    imp: TNorm,
    agg: SNorm,
    defuzz: Defuzzifier,
}

impl<'a> Reader<'a> {
    fn err(&self, line: usize, reason: String) -> FisError {
        FisError::Parse {
            file: self.file.to_string(),
            line,
            reason,
        }
    }

    /// Splits the text into sections. `%` starts a comment anywhere; fuzzylite's exports
    /// begin with a `#` comment line.
    fn new(text: &str, file: &'a str) -> Result<Reader<'a>, FisError> {
        let mut r = Reader {
            file,
            sections: Vec::new(),
        };
        for (ln, raw) in text.lines().enumerate() {
            let line_no = ln + 1;
            let line = raw.split('%').next().unwrap_or("").trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if line.starts_with('[') && line.ends_with(']') {
                r.sections.push(Sect {
                    name: line[1..line.len() - 1].to_string(),
                    line: line_no,
                    keys: HashMap::new(),
                    rules: vec![],
                });
                continue;
            }
            let Some(s) = r.sections.last_mut() else {
                let reason = format!("expected a `[System]` section before `{line}`");
                return Err(r.err(line_no, reason));
            };
            if s.name == "Rules" {
                s.rules.push((line.to_string(), line_no));
                continue;
            }
            let Some((k, v)) = line.split_once('=') else {
                return Err(r.err(line_no, format!("expected `Key=value`, found `{line}`")));
            };
            s.keys
                .insert(k.trim().to_string(), (v.trim().to_string(), line_no));
        }
        Ok(r)
    }

    fn section(&self, name: &str) -> Option<&Sect> {
        self.sections.iter().find(|s| s.name == name)
    }

    fn get(&self, s: &Sect, k: &str) -> Result<(String, usize), FisError> {
        s.keys
            .get(k)
            .cloned()
            .ok_or_else(|| self.err(s.line, format!("section [{}] has no `{k}`", s.name)))
    }

    fn count(&self, s: &Sect, k: &str) -> Result<usize, FisError> {
        let (v, l) = self.get(s, k)?;
        v.parse::<usize>()
            .map_err(|_| self.err(l, format!("`{k}` must be a whole number, found `{v}`")))
    }

    /// A method key's unquoted value and line (`default` at the section's line when absent).
    fn method(&self, sys: &Sect, k: &str, default: &str) -> (String, usize) {
        sys.keys
            .get(k)
            .map(|(v, l)| (unquote(v).to_string(), *l))
            .unwrap_or((default.to_string(), sys.line))
    }

    /// A T-norm by MATLAB's name or fuzzylite's (its class name in snake case).
    fn tnorm(&self, sys: &Sect, k: &str, d: &str) -> Result<TNorm, FisError> {
        let (v, l) = self.method(sys, k, d);
        match v.as_str() {
            "min" => Ok(TNorm::Minimum),
            "prod" => Ok(TNorm::AlgebraicProduct),
            other => TNorm::ALL
                .iter()
                .copied()
                .find(|t| snake(t.name()) == other)
                .ok_or_else(|| {
                    let known: Vec<String> =
                        TNorm::ALL.iter().skip(2).map(|t| snake(t.name())).collect();
                    let reason = format!(
                        "`{k}` `{v}` is not a T-norm (expected 'min', 'prod' or one of fuzzylite's: {})",
                        known.join(", ")
                    );
                    self.err(l, reason)
                }),
        }
    }

    /// An S-norm by MATLAB's name or fuzzylite's.
    fn snorm(&self, sys: &Sect, k: &str, d: &str) -> Result<SNorm, FisError> {
        let (v, l) = self.method(sys, k, d);
        match v.as_str() {
            "max" => Ok(SNorm::Maximum),
            "probor" => Ok(SNorm::AlgebraicSum),
            "sum" => Ok(SNorm::UnboundedSum),
            other => SNorm::ALL
                .iter()
                .copied()
                .find(|t| snake(t.name()) == other)
                .ok_or_else(|| {
                    let known: Vec<String> =
                        SNorm::ALL.iter().skip(2).map(|t| snake(t.name())).collect();
                    let reason = format!(
                        "`{k}` `{v}` is not an S-norm (expected 'max', 'probor', 'sum' or one of fuzzylite's: {})",
                        known.join(", ")
                    );
                    self.err(l, reason)
                }),
        }
    }

    /// The `[System]` section's type and methods. fuzzylite's exports add `tsukamoto` and
    /// `hybrid` (Mamdani and Takagi-Sugeno outputs in one system) to MATLAB's two types.
    fn methods(&self, sys: &Sect) -> Result<Methods, FisError> {
        let (kind, kl) = self.get(sys, "Type")?;
        let kind = unquote(&kind).to_string();
        let sugeno = match kind.as_str() {
            "mamdani" | "hybrid" => false,
            "sugeno" | "tsukamoto" => true,
            other => {
                let reason = format!(
                    "unknown Type `{other}` (expected 'mamdani', 'sugeno', 'tsukamoto' or 'hybrid')"
                );
                return Err(self.err(kl, reason));
            }
        };
        let (and, or) = (
            self.tnorm(sys, "AndMethod", "min")?,
            self.snorm(sys, "OrMethod", "max")?,
        );
        let (imp, agg) = (
            self.tnorm(sys, "ImpMethod", "min")?,
            self.snorm(sys, "AggMethod", "max")?,
        );
        let default = if sugeno { "wtaver" } else { "centroid" };
        let (dm, dl) = self.method(sys, "DefuzzMethod", default);
        let defuzz = match dm.as_str() {
            "centroid" => Defuzzifier::Centroid { resolution: None },
            "bisector" => Defuzzifier::Bisector { resolution: None },
            "mom" => Defuzzifier::MeanOfMaximum { resolution: None },
            "som" => Defuzzifier::SmallestOfMaximum { resolution: None },
            "lom" => Defuzzifier::LargestOfMaximum { resolution: None },
            "wtaver" => Defuzzifier::WeightedAverage { kind: None },
            "wtsum" => Defuzzifier::WeightedSum { kind: None },
            _ => return Err(self.err(dl, format!("unknown DefuzzMethod `{dm}`"))),
        };
        // A tsukamoto system's outputs read each term by its kind (Automatic): monotonic
        // terms by Tsukamoto's inverse, Constant / Linear / Function ones as Takagi-Sugeno.
        if sugeno != defuzz.is_weighted() {
            let system = if sugeno { "sugeno" } else { "mamdani" };
            let reason = format!("DefuzzMethod `{dm}` does not fit a {system} system");
            return Err(self.err(dl, reason));
        }
        Ok(Methods {
            kind,
            sugeno,
            and,
            or,
            imp,
            agg,
            defuzz,
        })
    }

    /// The `[{prefix}{i}]` section that NumInputs / NumOutputs promise.
    fn var(&self, sys: &Sect, prefix: &str, i: usize) -> Result<&Sect, FisError> {
        let name = format!("{prefix}{i}");
        self.section(&name).ok_or_else(|| {
            let reason = format!("NumInputs/NumOutputs promise a [{name}] section, none found");
            self.err(sys.line, reason)
        })
    }

    /// A variable's name, range and terms.
    fn read_var(
        &self,
        s: &Sect,
        n_inputs: usize,
    ) -> Result<(String, f64, f64, Vec<Term>), FisError> {
        let (name, _) = self.get(s, "Name")?;
        let (r, rl) = self.get(s, "Range")?;
        let range = numbers(&r)
            .filter(|v| v.len() == 2)
            .ok_or_else(|| self.err(rl, format!("Range must be `[min max]`, found `{r}`")))?;
        let n = self.count(s, "NumMFs")?;
        let mut terms = Vec::new();
        for k in 1..=n {
            let (mf, ml) = self.get(s, &format!("MF{k}"))?;
            terms.push(term(&mf, n_inputs).map_err(|r| self.err(ml, format!("MF{k}: {r}")))?);
        }
        Ok((unquote(&name).to_string(), range[0], range[1], terms))
    }
}

/// A term from `'name':'type',[params]`: MATLAB's parameters put in fuzzylite's order by
/// the shape table.
fn term(mf: &str, n_inputs: usize) -> Result<Term, String> {
    let (tname, rest) = mf
        .split_once(':')
        .ok_or("expected `'name':'type',[params]`")?;
    let (ty, params) = rest.split_once(',').ok_or("expected `'type',[params]`")?;
    let (ty, name) = (unquote(ty), unquote(tname));
    if ty == "function" {
        // fuzzylite's export of a Function term: `[formula]`.
        let text = params.trim().trim_start_matches('[').trim_end_matches(']');
        let formula =
            crate::formula::Formula::parse(text).map_err(|r| format!("function `{text}`: {r}"))?;
        return Ok(Term::new(name, Shape::Function { formula }));
    }
    let p =
        numbers(params).ok_or_else(|| format!("parameters `{}` are not numbers", params.trim()))?;
    let need = |n: usize| match p.len() == n {
        true => Ok(()),
        false => Err(format!("{ty} takes {n} parameters, got {}", p.len())),
    };
    let shape = match ty {
        "linear" => {
            need(n_inputs + 1)?;
            Shape::Linear { coefficients: p }
        }
        "discretemf" => {
            if p.len() < 2 || p.len() % 2 != 0 {
                let n = p.len();
                return Err(format!("discretemf takes pairs of x y, got {n} numbers"));
            }
            Shape::Discrete {
                xy: p.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
            }
        }
        _ => {
            let spec = ShapeSpec::of_matlab(ty)
                .ok_or_else(|| format!("unknown membership function type `{ty}`"))?;
            need(spec.arity())?;
            let mut fl = vec![0.0; p.len()];
            for (k, &at) in spec.matlab_order.iter().enumerate() {
                fl[at] = p[k];
            }
            (spec.build)(&fl)
        }
    };
    Ok(Term::new(name, shape))
}

/// Parses `.fis` text. `file` names the source in error messages.
pub fn parse_str(text: &str, file: &str) -> Result<Fis, FisError> {
    let r = Reader::new(text, file)?;
    let sys = r
        .section("System")
        .ok_or_else(|| r.err(1, "empty file or no `[System]` section".into()))?;
    let m = r.methods(sys)?;
    let n_in = r.count(sys, "NumInputs")?;
    let n_out = r.count(sys, "NumOutputs")?;
    let mut fis = Fis {
        name: unquote(&r.get(sys, "Name")?.0).to_string(),
        description: String::new(),
        inputs: vec![],
        outputs: vec![],
        rule_blocks: vec![],
    };
    for i in 1..=n_in {
        let (name, min, max, terms) = r.read_var(r.var(sys, "Input", i)?, n_in)?;
        fis.inputs.push(InputVariable {
            name,
            min,
            max,
            lock_range: false,
            terms,
        });
    }
    for i in 1..=n_out {
        let (name, min, max, terms) = r.read_var(r.var(sys, "Output", i)?, n_in)?;
        fis.outputs.push(output(&m, name, min, max, terms));
    }
    let mut rules = Vec::new();
    if let Some(rs) = r.section("Rules") {
        for (text, l) in &rs.rules {
            rules.push(rule_text(&fis, text).map_err(|e| r.err(*l, e))?);
        }
    }
    if let Ok(n) = r.count(sys, "NumRules")
        && n != rules.len()
    {
        let reason = format!(
            "NumRules={n} but the [Rules] section has {} rules",
            rules.len()
        );
        return Err(r.err(r.get(sys, "NumRules")?.1, reason));
    }
    fis.rule_blocks.push(RuleBlock {
        name: String::new(),
        conjunction: Some(m.and),
        disjunction: Some(m.or),
        implication: if m.sugeno { None } else { Some(m.imp) },
        rules,
    });
    Ok(fis)
}

/// An output variable of the system's methods. In a hybrid system an output of Constant /
/// Linear / Function terms is Takagi-Sugeno.
fn output(m: &Methods, name: String, min: f64, max: f64, terms: Vec<Term>) -> OutputVariable {
    let weighted = m.sugeno
        || (m.kind == "hybrid"
            && terms.iter().all(|t| {
                matches!(
                    t.shape,
                    Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. }
                )
            }));
    OutputVariable {
        name,
        min,
        max,
        lock_range: false,
        aggregation: if weighted { None } else { Some(m.agg) },
        defuzzifier: if weighted && !m.defuzz.is_weighted() {
            Defuzzifier::WeightedAverage { kind: None }
        } else {
            m.defuzz
        },
        default: None,
        lock_previous: false,
        terms,
    }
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

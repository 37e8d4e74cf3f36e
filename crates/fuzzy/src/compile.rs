//! Compiling a description into an [`Engine`]: names checked and resolved to indices,
//! ranges, terms and operators checked, rules parsed, and the fast paths chosen (exact
//! integration tables, the compact rule form). Evaluation is in [`crate::engine`].

use crate::defuzz::PlTable;
use crate::engine::{BlockOps, Engine, InputTerm};
use crate::error::FisError;
use crate::fast::FastRules;
use crate::model::{Fis, OutputVariable, WeightedKind};
use crate::norm::{SNorm, TNorm};
use crate::rule::{CompiledRule, Names, Node, parse_rule};
use crate::sampled;
use crate::term::{Shape, Term};

struct Resolver<'a>(&'a Fis, &'a [usize]);

impl Names for Resolver<'_> {
    fn input(&self, name: &str) -> Option<usize> {
        self.0.inputs.iter().position(|v| v.name == name)
    }
    fn input_term(&self, input: usize, name: &str) -> Option<usize> {
        self.0.inputs[input]
            .terms
            .iter()
            .position(|t| t.name == name)
            .map(|k| self.1[input] + k)
    }
    fn output(&self, name: &str) -> Option<usize> {
        self.0.outputs.iter().position(|v| v.name == name)
    }
    fn output_term(&self, output: usize, name: &str) -> Option<usize> {
        self.0.outputs[output]
            .terms
            .iter()
            .position(|t| t.name == name)
    }
}

fn check_range(kind: &str, name: &str, min: f64, max: f64) -> Result<(), FisError> {
    if !(min.is_finite() && max.is_finite()) {
        return Err(FisError::Invalid(format!(
            "{kind} `{name}`: range must be finite, got [{min}, {max}]"
        )));
    }
    if min >= max {
        return Err(FisError::Invalid(format!(
            "{kind} `{name}`: reversed or empty range [{min}, {max}] (min must be below max)"
        )));
    }
    Ok(())
}

/// Binds every `Function` term's formula to the slots `[x, inputs..., outputs...]` that the
/// weighted defuzzifiers pass it; a Function term elsewhere, or a formula naming something
/// that is not a variable (or `x`), is an error.
fn bind_functions(fis: &mut Fis) -> Result<(), FisError> {
    let names: Vec<String> = fis
        .inputs
        .iter()
        .map(|v| v.name.clone())
        .chain(fis.outputs.iter().map(|v| v.name.clone()))
        .collect();
    for v in &fis.inputs {
        if let Some(t) = v
            .terms
            .iter()
            .find(|t| matches!(t.shape, Shape::Function { .. }))
        {
            return Err(FisError::Invalid(format!(
                "input variable `{}`, term `{}`: Function terms are supported in weighted (Takagi-Sugeno) outputs only",
                v.name, t.name
            )));
        }
    }
    for v in &mut fis.outputs {
        let weighted = v.defuzzifier.is_weighted();
        for t in &mut v.terms {
            if let Shape::Function { formula } = &mut t.shape {
                if !weighted {
                    return Err(FisError::Invalid(format!(
                        "output variable `{}`, term `{}`: Function terms are supported in weighted (Takagi-Sugeno) outputs only",
                        v.name, t.name
                    )));
                }
                formula
                    .bind(|n| {
                        if n == "x" {
                            Some(0)
                        } else {
                            names.iter().position(|m| m == n).map(|k| 1 + k)
                        }
                    })
                    .map_err(|e| {
                        FisError::Invalid(format!(
                            "output variable `{}`, term `{}`: {e} (a formula may name x and the variables)",
                            v.name, t.name
                        ))
                    })?;
            }
        }
    }
    Ok(())
}

fn check_terms(kind: &str, name: &str, terms: &[Term]) -> Result<(), FisError> {
    // Duplicate names are allowed, as in fuzzylite (MATLAB exports have them): rules name
    // the first term of that name.
    for t in terms {
        if t.name.is_empty() || t.name.contains(char::is_whitespace) {
            return Err(FisError::Invalid(format!(
                "{kind} `{name}`: term name `{}` must be one word",
                t.name
            )));
        }
        let p = t.shape.params();
        if p.iter().any(|v| v.is_nan()) || t.height.is_nan() {
            return Err(FisError::Invalid(format!(
                "{kind} `{name}`, term `{}`: NaN parameter",
                t.name
            )));
        }
        let bad_order = match t.shape {
            Shape::Triangle { a, b, c } => !(a <= b && b <= c),
            Shape::Trapezoid { a, b, c, d } => !(a <= b && b <= c && c <= d),
            Shape::Rectangle { start, end } => start > end,
            _ => false,
        };
        if bad_order {
            return Err(FisError::Invalid(format!(
                "{kind} `{name}`, term `{}`: {} vertices must be in increasing order, got {:?}",
                t.name,
                t.type_name(),
                p
            )));
        }
        let zero_width = match t.shape {
            Shape::Gaussian { sd, .. } => sd == 0.0,
            Shape::GaussianProduct { sd_a, sd_b, .. } => sd_a == 0.0 || sd_b == 0.0,
            Shape::Bell { width, .. }
            | Shape::Cosine { width, .. }
            | Shape::Spike { width, .. } => width == 0.0,
            _ => false,
        };
        if zero_width {
            return Err(FisError::Invalid(format!(
                "{kind} `{name}`, term `{}`: width or standard deviation must be non-zero",
                t.name
            )));
        }
        if let Shape::Discrete { xy } = &t.shape
            && xy.is_empty()
        {
            return Err(FisError::Invalid(format!(
                "{kind} `{name}`, term `{}`: Discrete needs points",
                t.name
            )));
        }
    }
    Ok(())
}

/// Variable names are single words, each used once.
fn check_names(fis: &Fis) -> Result<(), FisError> {
    let mut names: Vec<&str> = Vec::new();
    for n in fis
        .inputs
        .iter()
        .map(|v| &v.name)
        .chain(fis.outputs.iter().map(|v| &v.name))
    {
        if n.is_empty() || n.contains(char::is_whitespace) {
            return Err(FisError::Invalid(format!(
                "variable name `{n}` must be one word"
            )));
        }
        if names.contains(&n.as_str()) {
            return Err(FisError::Invalid(format!("duplicate variable name `{n}`")));
        }
        names.push(n);
    }
    Ok(())
}

/// Checks the inputs; returns where each input's terms start in the flat term list, and
/// the number of input terms.
fn check_inputs(fis: &Fis) -> Result<(Vec<usize>, usize), FisError> {
    let mut input_offsets = Vec::with_capacity(fis.inputs.len());
    let mut n = 0;
    for v in &fis.inputs {
        check_range("input variable", &v.name, v.min, v.max)?;
        check_terms("input variable", &v.name, &v.terms)?;
        if let Some(t) = v
            .terms
            .iter()
            .find(|t| matches!(t.shape, Shape::Constant { .. } | Shape::Linear { .. }))
        {
            return Err(FisError::Invalid(format!(
                "input variable `{}`, term `{}`: {} terms are only for Takagi-Sugeno outputs",
                v.name,
                t.name,
                t.type_name()
            )));
        }
        input_offsets.push(n);
        n += v.terms.len();
    }
    Ok((input_offsets, n))
}

/// Checks the outputs: ranges, terms, and that each output's terms fit its defuzzifier.
fn check_outputs(fis: &Fis) -> Result<(), FisError> {
    for v in &fis.outputs {
        check_output(v, fis.inputs.len())?;
    }
    Ok(())
}

/// One output's checks.
fn check_output(v: &OutputVariable, n_inputs: usize) -> Result<(), FisError> {
    // A weighted output never integrates over its range, so an empty one (MATLAB's
    // [0 0] for Sugeno outputs) is allowed there.
    if !(v.defuzzifier.is_weighted() && v.min == v.max && v.min.is_finite()) {
        check_range("output variable", &v.name, v.min, v.max)?;
    }
    check_terms("output variable", &v.name, &v.terms)?;
    if v.defuzzifier.is_weighted() {
        let kind = v.defuzzifier.weighted_kind();
        if let Some(t) = v.terms.iter().find(|t| {
            let ts = matches!(
                t.shape,
                Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. }
            );
            let tsukamoto = sampled::is_monotonic(&t.shape);
            match kind {
                Some(WeightedKind::TakagiSugeno) => !ts,
                Some(WeightedKind::Tsukamoto) => !tsukamoto,
                _ => !(ts || tsukamoto),
            }
        }) {
            return Err(FisError::Invalid(format!(
                "output variable `{}`, term `{}`: {} needs Constant or Linear terms (Takagi-Sugeno) or monotonic ones: Ramp, Sigmoid, SShape, ZShape, Concave (Tsukamoto); got {}",
                v.name,
                t.name,
                v.defuzzifier.name(),
                t.type_name()
            )));
        }
    } else {
        if v.aggregation.is_none() {
            return Err(FisError::Invalid(format!(
                "output variable `{}`: {} needs an aggregation S-norm",
                v.name,
                v.defuzzifier.name()
            )));
        }
        if let Some(t) = v
            .terms
            .iter()
            .find(|t| matches!(t.shape, Shape::Linear { .. }))
        {
            return Err(FisError::Invalid(format!(
                "output variable `{}`, term `{}`: Linear terms need WeightedAverage or WeightedSum",
                v.name, t.name
            )));
        }
        if v.defuzzifier.resolution() == Some(0) {
            return Err(FisError::Invalid(format!(
                "output variable `{}`: resolution must be positive",
                v.name
            )));
        }
    }
    for t in &v.terms {
        if let Shape::Linear { coefficients } = &t.shape
            && coefficients.len() != n_inputs + 1
        {
            return Err(FisError::Invalid(format!(
                "output variable `{}`, term `{}`: Linear needs {} coefficients (one per input and a constant), got {}",
                v.name,
                t.name,
                n_inputs + 1,
                coefficients.len()
            )));
        }
    }
    Ok(())
}

/// Every input term in the compact form of the hot path.
fn input_terms(fis: &Fis) -> Vec<InputTerm> {
    fis.inputs
        .iter()
        .flat_map(|v| v.terms.iter().enumerate())
        .map(|(k, t)| match t.shape {
            Shape::Triangle { a, b, c } => InputTerm::Trapezoid {
                a,
                b,
                c: b,
                d: c,
                height: t.height,
            },
            Shape::Trapezoid { a, b, c, d } => InputTerm::Trapezoid {
                a,
                b,
                c,
                d,
                height: t.height,
            },
            _ => InputTerm::Other(k),
        })
        .collect()
}

/// The rules parsed, with each one's block, and every block's operators.
type Rules = (Vec<CompiledRule>, Vec<usize>, Vec<BlockOps>);

fn compile_rules(fis: &Fis, input_offsets: &[usize]) -> Result<Rules, FisError> {
    let resolver = Resolver(fis, input_offsets);
    let mut rules = Vec::new();
    let mut rule_block = Vec::new();
    let mut blocks = Vec::new();
    for (b, block) in fis.rule_blocks.iter().enumerate() {
        let ops = BlockOps {
            conjunction: block.conjunction,
            disjunction: block.disjunction,
            implication: block.implication,
        };
        for (i, text) in block.rules.iter().enumerate() {
            let err = |reason: String| FisError::Rule {
                block: block.name.clone(),
                index: i + 1,
                text: text.clone(),
                reason,
            };
            let r = parse_rule(text, &resolver).map_err(err)?;
            if r.postfix.iter().any(|n| matches!(n, Node::And)) && ops.conjunction.is_none() {
                return Err(err(
                    "uses `and` but the rule block has no conjunction".into()
                ));
            }
            if r.postfix.iter().any(|n| matches!(n, Node::Or)) && ops.disjunction.is_none() {
                return Err(err("uses `or` but the rule block has no disjunction".into()));
            }
            for c in &r.consequents {
                let o = &fis.outputs[c.output];
                if !o.defuzzifier.is_weighted() && ops.implication.is_none() {
                    return Err(err(format!(
                        "output `{}` is Mamdani but the rule block has no implication",
                        o.name
                    )));
                }
            }
            rules.push(r);
            rule_block.push(b);
        }
        blocks.push(ops);
    }
    Ok((rules, rule_block, blocks))
}

/// Per output: can its aggregate be integrated exactly (maximum aggregation of piecewise
/// linear terms, minimum or product implication, no hedges on its consequents)?
fn exact_outputs(
    fis: &Fis,
    rules: &[CompiledRule],
    rule_block: &[usize],
    blocks: &[BlockOps],
) -> Vec<bool> {
    (0..fis.outputs.len())
        .map(|o| {
            let v = &fis.outputs[o];
            v.aggregation == Some(SNorm::Maximum)
                && v.terms.iter().all(Term::is_piecewise_linear)
                && rules.iter().zip(rule_block).all(|(r, &b)| {
                    r.consequents.iter().filter(|c| c.output == o).all(|c| {
                        c.hedges.is_empty()
                            && matches!(
                                blocks[b].implication,
                                Some(TNorm::Minimum | TNorm::AlgebraicProduct)
                            )
                    })
                })
        })
        .collect()
}

impl Engine {
    /// Compiles a description, checking ranges, terms, operators and every rule.
    ///
    /// ```
    /// use fuzzypilot_fuzzy::{Engine, fll};
    /// let fis = fll::parse_str(
    ///     "Engine: tip
    /// InputVariable: service
    ///   range: 0 10
    ///   term: poor Triangle 0 0 5
    ///   term: good Triangle 5 10 10
    /// OutputVariable: tip
    ///   range: 0 30
    ///   aggregation: Maximum
    ///   defuzzifier: Centroid 100
    ///   term: low Triangle 0 0 15
    ///   term: high Triangle 15 30 30
    /// RuleBlock: rules
    ///   conjunction: Minimum
    ///   implication: Minimum
    ///   rule: if service is poor then tip is low
    ///   rule: if service is good then tip is high
    /// ", "<doc>").unwrap();
    /// let engine = Engine::new(fis).unwrap();
    /// let mut ws = engine.workspace();
    /// let mut out = [0.0];
    /// engine.evaluate(&[10.0], &mut ws, &mut out).unwrap();
    /// assert!((out[0] - 25.0).abs() < 1e-12); // centroid of the right triangle 15-30-30
    /// ```
    pub fn new(mut fis: Fis) -> Result<Engine, FisError> {
        bind_functions(&mut fis)?;
        if fis.inputs.is_empty() && fis.outputs.is_empty() {
            return Err(FisError::Invalid("the system has no variables".into()));
        }
        check_names(&fis)?;
        let (input_offsets, n) = check_inputs(&fis)?;
        check_outputs(&fis)?;
        let input_terms = input_terms(&fis);
        let (rules, rule_block, blocks) = compile_rules(&fis, &input_offsets)?;
        let exact = exact_outputs(&fis, &rules, &rule_block, &blocks);
        let product = |r: usize| blocks[rule_block[r]].implication == Some(TNorm::AlgebraicProduct);
        let tables = fis
            .outputs
            .iter()
            .zip(&exact)
            .enumerate()
            .map(|(o, (v, &e))| {
                e.then(|| {
                    let mut table = PlTable::new(&v.terms, v.min, v.max);
                    table.may_scale = rules.iter().enumerate().any(|(r, rule)| {
                        product(r) && rule.consequents.iter().any(|c| c.output == o)
                    });
                    table
                })
            })
            .collect();
        let mut level_off = vec![0];
        for v in &fis.outputs {
            level_off.push(level_off.last().copied().unwrap_or(0) + v.terms.len());
        }
        let fast_rules = FastRules::compile(
            &rules,
            |r| blocks[rule_block[r]].conjunction.unwrap_or(TNorm::Minimum),
            product,
            |o, t| exact[o].then(|| level_off[o] + t),
            n,
            fis.inputs
                .iter()
                .all(|v| v.terms.iter().all(Term::is_nonnegative)),
        );
        // The outputs `Engine::defuzzify` computes from a table (not weighted).
        let memo = fis
            .outputs
            .iter()
            .zip(&exact)
            .zip(&tables)
            .map(|((v, &e), t): ((_, _), &Option<_>)| {
                e && t.is_some() && !v.defuzzifier.is_weighted()
            })
            .collect();
        let input_traps: Option<Vec<[f64; 5]>> = input_terms
            .iter()
            .map(|t| match *t {
                InputTerm::Trapezoid { a, b, c, d, height } => Some([a, b, c, d, height]),
                InputTerm::Other(_) => None,
            })
            .collect();
        Ok(Engine {
            memo,
            fis,
            input_offsets,
            n_input_terms: n,
            trap_bits: input_traps
                .as_ref()
                .is_some_and(|t| t.iter().all(|t| t[4].is_finite())),
            input_traps,
            input_terms,
            rules,
            rule_block,
            blocks,
            exact,
            tables,
            level_off,
            fast_rules,
        })
    }
}

//! Parsing rule text into compiled rules with names resolved to indices.
//!
//! Grammar (fuzzylite's): `if ANTECEDENT then CONSEQUENT [with WEIGHT]`, where the antecedent
//! combines propositions `variable is [hedge ...] term` with `and` / `or` and parentheses
//! (`and` binds tighter than `or`), and the consequent is one or more `variable is [hedge ...]
//! term` joined by `and`. The hedge `any` takes no term.

use crate::norm::Hedge;

/// One proposition of an antecedent, compiled.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Prop {
    pub input: usize,
    /// Global index into the flat membership table; `usize::MAX` for `any`. For a
    /// proposition on an output variable, the output's local term index.
    pub term: usize,
    pub hedges: Vec<Hedge>,
    /// `Some(o)` when the variable is output `o` (a chained system): the proposition's value
    /// is the activation degree of the term in that output so far, as fuzzylite reads it.
    pub output: Option<usize>,
}

/// Postfix node of an antecedent.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    Prop(Prop),
    And,
    Or,
}

/// A consequent `output is [hedges] term`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Consequent {
    pub output: usize,
    pub term: usize,
    pub hedges: Vec<Hedge>,
}

/// A compiled rule.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CompiledRule {
    pub postfix: Vec<Node>,
    /// When the antecedent is a plain conjunction of hedge-free propositions: their term
    /// indices (the fast path of evaluation).
    pub conjunction_of: Option<Vec<usize>>,
    pub consequents: Vec<Consequent>,
    pub weight: f64,
}

/// Name resolution for the parser.
pub(crate) trait Names {
    /// Index of an input variable.
    fn input(&self, name: &str) -> Option<usize>;
    /// Global term index of a term of an input.
    fn input_term(&self, input: usize, name: &str) -> Option<usize>;
    /// Index of an output variable.
    fn output(&self, name: &str) -> Option<usize>;
    /// Local term index of a term of an output.
    fn output_term(&self, output: usize, name: &str) -> Option<usize>;
}

fn tokenize(text: &str) -> Vec<String> {
    text.replace('(', " ( ")
        .replace(')', " ) ")
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

struct Parser<'a, N: Names> {
    toks: Vec<String>,
    pos: usize,
    names: &'a N,
}

impl<N: Names> Parser<'_, N> {
    fn peek(&self) -> Option<&str> {
        self.toks.get(self.pos).map(String::as_str)
    }
    fn next(&mut self) -> Option<String> {
        let t = self.toks.get(self.pos).cloned();
        self.pos += 1;
        t
    }
    fn expect(&mut self, what: &str) -> Result<(), String> {
        match self.next() {
            Some(t) if t == what => Ok(()),
            Some(t) => Err(format!("expected `{what}`, found `{t}`")),
            None => Err(format!("expected `{what}`, found the end of the rule")),
        }
    }

    fn or_expr(&mut self, out: &mut Vec<Node>) -> Result<(), String> {
        self.and_expr(out)?;
        while self.peek() == Some("or") {
            self.pos += 1;
            self.and_expr(out)?;
            out.push(Node::Or);
        }
        Ok(())
    }

    fn and_expr(&mut self, out: &mut Vec<Node>) -> Result<(), String> {
        self.primary(out)?;
        while self.peek() == Some("and") {
            self.pos += 1;
            self.primary(out)?;
            out.push(Node::And);
        }
        Ok(())
    }

    fn primary(&mut self, out: &mut Vec<Node>) -> Result<(), String> {
        if self.peek() == Some("(") {
            self.pos += 1;
            self.or_expr(out)?;
            return self.expect(")");
        }
        let var = self
            .next()
            .ok_or("expected an input variable, found the end of the rule")?;
        // An output variable in an antecedent makes a chained system.
        let (input, output) = match (self.names.input(&var), self.names.output(&var)) {
            (Some(i), _) => (i, None),
            (None, Some(o)) => (usize::MAX, Some(o)),
            (None, None) => return Err(format!("unknown input variable `{var}`")),
        };
        self.expect("is")?;
        let (hedges, term) = self.hedges_and_term(&var)?;
        let term = match (term, output) {
            (None, _) => usize::MAX,
            (Some(t), Some(o)) => self
                .names
                .output_term(o, &t)
                .ok_or_else(|| format!("unknown term `{t}` of output variable `{var}`"))?,
            (Some(t), None) => self
                .names
                .input_term(input, &t)
                .ok_or_else(|| format!("unknown term `{t}` of input variable `{var}`"))?,
        };
        out.push(Node::Prop(Prop {
            input,
            term,
            hedges,
            output,
        }));
        Ok(())
    }

    /// Reads `hedge* term`; returns no term after `any`.
    fn hedges_and_term(&mut self, var: &str) -> Result<(Vec<Hedge>, Option<String>), String> {
        let mut hedges = Vec::new();
        loop {
            let t = self
                .next()
                .ok_or_else(|| format!("expected a term of `{var}`, found the end of the rule"))?;
            match Hedge::from_keyword(&t) {
                Some(Hedge::Any) => {
                    hedges.push(Hedge::Any);
                    return Ok((hedges, None));
                }
                Some(h) => hedges.push(h),
                None => return Ok((hedges, Some(t))),
            }
        }
    }
}

/// Parses and resolves one rule.
pub(crate) fn parse_rule<N: Names>(text: &str, names: &N) -> Result<CompiledRule, String> {
    let toks = tokenize(text);
    let then = toks
        .iter()
        .position(|t| t == "then")
        .ok_or("missing `then`")?;
    if toks.first().map(String::as_str) != Some("if") {
        return Err("a rule starts with `if`".into());
    }
    if then == 1 {
        return Err("empty antecedent".into());
    }
    let mut p = Parser {
        toks: toks[1..then].to_vec(),
        pos: 0,
        names,
    };
    let mut postfix = Vec::new();
    p.or_expr(&mut postfix)?;
    if let Some(t) = p.peek() {
        return Err(format!("unexpected `{t}` in the antecedent"));
    }

    let mut rest = toks[then + 1..].to_vec();
    let mut weight = 1.0;
    if let Some(w) = rest.iter().position(|t| t == "with") {
        if w + 2 != rest.len() {
            return Err("`with` takes exactly one number at the end of the rule".into());
        }
        weight = rest[w + 1]
            .parse::<f64>()
            .map_err(|_| format!("weight `{}` is not a number", rest[w + 1]))?;
        if !(0.0..=1.0).contains(&weight) {
            return Err(format!("weight {weight} is outside [0, 1]"));
        }
        rest.truncate(w);
    }
    if rest.is_empty() {
        return Err("empty consequent".into());
    }
    let mut c = Parser {
        toks: rest,
        pos: 0,
        names,
    };
    let mut consequents = Vec::new();
    loop {
        let var = c.next().ok_or("expected an output variable")?;
        let output = names
            .output(&var)
            .ok_or_else(|| format!("unknown output variable `{var}`"))?;
        c.expect("is")?;
        let (hedges, term) = c.hedges_and_term(&var)?;
        let term = term.ok_or("`any` is not allowed in a consequent")?;
        let term = names
            .output_term(output, &term)
            .ok_or_else(|| format!("unknown term `{term}` of output variable `{var}`"))?;
        consequents.push(Consequent {
            output,
            term,
            hedges,
        });
        match c.next() {
            None => break,
            Some(t) if t == "and" => continue,
            Some(t) => return Err(format!("expected `and` between consequents, found `{t}`")),
        }
    }
    let plain = postfix.iter().all(|n| match n {
        Node::Prop(p) => p.hedges.is_empty() && p.term != usize::MAX && p.output.is_none(),
        Node::And => true,
        Node::Or => false,
    });
    let conjunction_of = plain.then(|| {
        postfix
            .iter()
            .filter_map(|n| match n {
                Node::Prop(p) => Some(p.term),
                _ => None,
            })
            .collect()
    });
    Ok(CompiledRule {
        postfix,
        conjunction_of,
        consequents,
        weight,
    })
}

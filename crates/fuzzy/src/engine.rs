//! The compiled, immutable engine and its caller-owned evaluation workspace.

use crate::defuzz::{self, PlScratch, PlTable};
use crate::error::FisError;
use crate::fast::FastRules;
use crate::model::{DEFAULT_RESOLUTION, Defuzzifier, Fis};
use crate::norm::{Hedge, SNorm, TNorm};
use crate::quadrature;
use crate::rule::{CompiledRule, Node};
use crate::sampled;
use crate::term::{self, Shape};

/// A fuzzy inference system compiled for evaluation: names resolved to indices, operators
/// checked. Immutable and `Send + Sync`: share one engine between threads and give each
/// thread its own [`Workspace`].
#[derive(Debug, Clone)]
pub struct Engine {
    pub(crate) fis: Fis,
    pub(crate) input_offsets: Vec<usize>,
    pub(crate) n_input_terms: usize,
    /// Every input term in the compact form of the hot path, flat (see `input_offsets`).
    pub(crate) input_terms: Vec<InputTerm>,
    /// Every input term as `[a, b, c, d, height]` when all are trapezoids (or triangles):
    /// then the membership loop needs no match per term.
    pub(crate) input_traps: Option<Vec<[f64; 5]>>,
    /// With `input_traps`, every height finite: a membership is then zero outside its
    /// support (an infinite height makes it NaN there), so the support's test gives the
    /// nonzero bits of `FastRules::run`.
    pub(crate) trap_bits: bool,
    /// Per output: defuzzified exactly from a table, so its last value is remembered with
    /// its levels (`Engine::remembered`).
    pub(crate) memo: Vec<bool>,
    pub(crate) rules: Vec<CompiledRule>,
    pub(crate) rule_block: Vec<usize>,
    pub(crate) blocks: Vec<BlockOps>,
    /// Per output: can the aggregate be integrated exactly?
    pub(crate) exact: Vec<bool>,
    /// Per exact output: its terms' straight pieces.
    pub(crate) tables: Vec<Option<PlTable>>,
    /// Start of each output's terms in the flat level table (and the total at the end).
    pub(crate) level_off: Vec<usize>,
    /// The compact form of every rule, when all are plain conjunctions into exact outputs.
    pub(crate) fast_rules: Option<FastRules>,
}

/// How an evaluation integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    /// Resolution-free: closed forms for piecewise-linear aggregates (the default).
    #[default]
    Exact,
    /// As fuzzylite does: the aggregate sampled at the file's resolution (fuzzylite's 100 when
    /// it gives none), fuzzylite's tolerance in comparisons and rule activation
    /// ([`crate::sampled`]), so that a ported fuzzylite system gives fuzzylite's numbers.
    Fuzzylite,
}

impl Mode {
    /// Parses `exact` or `fuzzylite`.
    pub fn parse(s: &str) -> Result<Mode, FisError> {
        match s {
            "exact" => Ok(Mode::Exact),
            "fuzzylite" => Ok(Mode::Fuzzylite),
            _ => Err(FisError::Invalid(format!(
                "unknown mode `{s}` (expected exact or fuzzylite)"
            ))),
        }
    }
}

/// An input term in the compact form of the hot path: no name, no heap, the common shapes
/// evaluated inline with the same formula as [`Term::membership`]. A triangle `a b c` is the
/// trapezoid `a b b c`: fuzzylite's two formulas give the same bits for it at every `x`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum InputTerm {
    Trapezoid {
        a: f64,
        b: f64,
        c: f64,
        d: f64,
        height: f64,
    },
    /// Any other shape: the variable's term at this index.
    Other(usize),
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct BlockOps {
    pub(crate) conjunction: Option<TNorm>,
    pub(crate) disjunction: Option<SNorm>,
    pub(crate) implication: Option<TNorm>,
}

/// One consequent term activated by a rule.
#[derive(Debug, Clone, Copy)]
struct Fired {
    term: usize,
    degree: f64,
    rule: usize,
    consequent: usize,
}

/// Per-evaluation scratch and state (the previous outputs used by `lock_previous`).
/// Create one per thread with [`Engine::workspace`].
#[derive(Debug, Clone)]
pub struct Workspace {
    inputs: Vec<f64>,
    memb: Vec<f64>,
    stack: Vec<f64>,
    activations: Vec<f64>,
    fired: Vec<Vec<Fired>>,
    /// Activation levels (min, product implication) of the terms of exactly integrable
    /// outputs, flat (see `Engine::level_off`).
    levels: Vec<[f64; 2]>,
    previous: Vec<f64>,
    /// Scratch for Function terms' variable values.
    formula: Vec<f64>,
    pl: PlScratch,
    /// Each exactly integrable output's levels at its last defuzzification, and its value:
    /// the same levels give the same value, and half the evaluations of a flight repeat the
    /// last one's levels (a plateau of the inputs' terms).
    memo_levels: Vec<[f64; 2]>,
    memo_out: Vec<f64>,
}

impl Workspace {
    /// Activation degree of every rule at the last evaluation, in rule order (blocks
    /// concatenated). Use it to explain a decision.
    pub fn rule_activations(&self) -> &[f64] {
        &self.activations
    }

    /// Forgets the previous outputs (for `lock_previous`) and the remembered levels, as at
    /// the start of a new run: the next evaluation computes every output in full.
    pub fn reset(&mut self) {
        self.previous.iter_mut().for_each(|p| *p = f64::NAN);
        self.memo_levels.iter_mut().for_each(|l| *l = [f64::NAN; 2]);
    }
}

impl Engine {
    /// The description this engine was compiled from.
    pub fn fis(&self) -> &Fis {
        &self.fis
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.fis.inputs.len()
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.fis.outputs.len()
    }

    /// Number of rules over all blocks.
    pub fn n_rules(&self) -> usize {
        self.rules.len()
    }

    /// Input names in order.
    pub fn input_names(&self) -> Vec<&str> {
        self.fis.inputs.iter().map(|v| v.name.as_str()).collect()
    }

    /// Output names in order.
    pub fn output_names(&self) -> Vec<&str> {
        self.fis.outputs.iter().map(|v| v.name.as_str()).collect()
    }

    /// True when output `o` is defuzzified in closed form (piecewise-linear aggregate).
    pub fn is_exact(&self, o: usize) -> bool {
        self.exact[o] && !self.fis.outputs[o].defuzzifier.is_weighted()
    }

    /// A fresh workspace for this engine.
    pub fn workspace(&self) -> Workspace {
        Workspace {
            inputs: vec![0.0; self.n_inputs()],
            // One pad after the memberships for the compact rules' unused propositions.
            memb: std::iter::repeat_n(0.0, self.n_input_terms)
                .chain([f64::INFINITY])
                .collect(),
            stack: Vec::with_capacity(16),
            activations: vec![0.0; self.rules.len()],
            fired: vec![Vec::with_capacity(16); self.n_outputs()],
            levels: vec![[0.0; 2]; self.level_off.last().copied().unwrap_or(0)],
            previous: vec![f64::NAN; self.n_outputs()],
            formula: Vec::new(),
            pl: PlScratch::default(),
            // NaN levels match no levels: the first defuzzification computes.
            memo_levels: vec![[f64::NAN; 2]; self.level_off.last().copied().unwrap_or(0)],
            memo_out: vec![f64::NAN; self.n_outputs()],
        }
    }

    /// Evaluates one input row into `outputs`. Checks the lengths, then runs [`Engine::process`].
    pub fn evaluate(
        &self,
        inputs: &[f64],
        ws: &mut Workspace,
        outputs: &mut [f64],
    ) -> Result<(), FisError> {
        self.evaluate_mode(inputs, ws, outputs, Mode::Exact)
    }

    /// [`Engine::evaluate`] in the given [`Mode`].
    pub fn evaluate_mode(
        &self,
        inputs: &[f64],
        ws: &mut Workspace,
        outputs: &mut [f64],
        mode: Mode,
    ) -> Result<(), FisError> {
        if inputs.len() != self.n_inputs() {
            return Err(FisError::InputCount {
                expected: self.n_inputs(),
                got: inputs.len(),
            });
        }
        if outputs.len() != self.n_outputs() {
            return Err(FisError::Invalid(format!(
                "expected room for {} outputs, got {}",
                self.n_outputs(),
                outputs.len()
            )));
        }
        self.process_mode(inputs, ws, outputs, mode);
        Ok(())
    }

    /// Evaluates many rows: `inputs` is row-major `n x n_inputs`, `outputs` row-major
    /// `n x n_outputs`. Rows are processed in order, so `lock_previous` carries across rows.
    pub fn evaluate_batch(
        &self,
        inputs: &[f64],
        ws: &mut Workspace,
        outputs: &mut [f64],
    ) -> Result<(), FisError> {
        self.evaluate_batch_mode(inputs, ws, outputs, Mode::Exact)
    }

    /// [`Engine::evaluate_batch`] in the given [`Mode`].
    pub fn evaluate_batch_mode(
        &self,
        inputs: &[f64],
        ws: &mut Workspace,
        outputs: &mut [f64],
        mode: Mode,
    ) -> Result<(), FisError> {
        let (ni, no) = (self.n_inputs(), self.n_outputs());
        if ni == 0 || !inputs.len().is_multiple_of(ni) || outputs.len() != inputs.len() / ni * no {
            return Err(FisError::Invalid(format!(
                "batch shapes do not match: {} input values for {ni} inputs, {} output slots for {no} outputs",
                inputs.len(),
                outputs.len()
            )));
        }
        for (row, out) in inputs.chunks_exact(ni).zip(outputs.chunks_exact_mut(no)) {
            self.process_mode(row, ws, out, mode);
        }
        Ok(())
    }

    /// Evaluates one row without checking lengths (they must match the engine's; panics
    /// otherwise). The hot path.
    #[inline]
    pub fn process(&self, inputs: &[f64], ws: &mut Workspace, outputs: &mut [f64]) {
        self.process_mode(inputs, ws, outputs, Mode::Exact)
    }

    /// [`Engine::process`] in the given [`Mode`].
    #[inline]
    pub fn process_mode(
        &self,
        inputs: &[f64],
        ws: &mut Workspace,
        outputs: &mut [f64],
        mode: Mode,
    ) {
        let mut any_nan = false;
        // With every input term a trapezoid of finite height, the memberships not zero, a bit
        // each (see `FastRules::run`); the bits past 63 wrap and are then never read.
        let mut nonzero = self.trap_bits.then_some(0u64);
        for (i, v) in self.fis.inputs.iter().enumerate() {
            let x = if v.lock_range {
                inputs[i].clamp(v.min, v.max)
            } else {
                inputs[i]
            };
            ws.inputs[i] = x;
            let off = self.input_offsets[i];
            let memb = &mut ws.memb[off..off + v.terms.len()];
            if x.is_nan() {
                any_nan = true;
                memb.fill(f64::NAN);
                continue;
            }
            if let Some(traps) = &self.input_traps {
                let mut bits = 0u64;
                for (k, (m, &[a, b, c, d, height])) in
                    memb.iter_mut().zip(&traps[off..]).enumerate()
                {
                    *m = height * term::trapezoid(x, a, b, c, d);
                    // The trapezoid's own first test: outside [a, d] it is zero. A bit set
                    // where the membership is still zero (at a or d) only costs a rule
                    // whose degree is zero.
                    if !(x < a || x > d) {
                        bits |= 1 << ((off + k) & 63);
                    }
                }
                nonzero = nonzero.map(|z| z | bits);
                continue;
            }
            for (m, t) in memb.iter_mut().zip(&self.input_terms[off..]) {
                *m = match *t {
                    InputTerm::Trapezoid { a, b, c, d, height } => {
                        height * term::trapezoid(x, a, b, c, d)
                    }
                    InputTerm::Other(k) => v.terms[k].membership(x, &[]),
                };
            }
        }
        match &self.fast_rules {
            Some(fast) if !any_nan && mode == Mode::Exact => {
                fast.run(
                    &ws.memb,
                    nonzero,
                    &mut ws.activations,
                    ws.levels.as_flattened_mut(),
                );
            }
            _ => {
                for f in &mut ws.fired {
                    f.clear();
                }
                ws.levels.iter_mut().for_each(|l| *l = [0.0; 2]);
                // fuzzylite fires a rule only when its degree exceeds 0 by its tolerance.
                let threshold = match mode {
                    Mode::Exact => 0.0,
                    Mode::Fuzzylite => sampled::TOLERANCE,
                };
                self.activate_rules(ws, threshold);
            }
        }
        for (o, v) in self.fis.outputs.iter().enumerate() {
            let mut y = match mode {
                Mode::Exact => match self.remembered(o, ws) {
                    Some(y) => y,
                    None if self.memo[o] => self.defuzzify_remembered(o, ws),
                    None => self.defuzzify(o, ws),
                },
                Mode::Fuzzylite => self.defuzzify_sampled(o, ws),
            };
            if y.is_nan() {
                y = if v.lock_previous && !ws.previous[o].is_nan() {
                    ws.previous[o]
                } else {
                    v.default.unwrap_or(f64::NAN)
                };
            }
            if v.lock_range && !y.is_nan() {
                y = y.clamp(v.min, v.max);
            }
            ws.previous[o] = y;
            outputs[o] = y;
        }
    }

    /// The general rule loop (any antecedent, any output).
    fn activate_rules(&self, ws: &mut Workspace, threshold: f64) {
        for (r, rule) in self.rules.iter().enumerate() {
            let ops = self.blocks[self.rule_block[r]];
            let value = if let (Some(terms), Some(conj)) = (
                &rule.conjunction_of,
                ops.conjunction.or(Some(TNorm::Minimum)),
            ) {
                // a and b and c: left fold, as the postfix form would compute it.
                let mut it = terms.iter();
                let first = it.next().map_or(f64::NAN, |&t| ws.memb[t]);
                it.fold(first, |acc, &t| conj.apply(acc, ws.memb[t]))
            } else {
                self.eval_postfix(rule, ops, ws)
            };
            let degree = rule.weight * value;
            ws.activations[r] = degree;
            if degree > 0.0 && degree >= threshold {
                let product = usize::from(ops.implication == Some(TNorm::AlgebraicProduct));
                for (ci, c) in rule.consequents.iter().enumerate() {
                    if self.exact[c.output] {
                        // With max aggregation, rules sharing a term and implication reduce to
                        // the strongest: max(min(a, f), min(b, f)) = min(max(a, b), f).
                        let l = &mut ws.levels[self.level_off[c.output] + c.term][product];
                        *l = l.max(degree);
                    } else {
                        ws.fired[c.output].push(Fired {
                            term: c.term,
                            degree,
                            rule: r,
                            consequent: ci,
                        });
                    }
                }
            }
        }
    }

    fn eval_postfix(&self, rule: &CompiledRule, ops: BlockOps, ws: &mut Workspace) -> f64 {
        ws.stack.clear();
        for node in &rule.postfix {
            match node {
                Node::Prop(p) => {
                    let mut m = if p.term == usize::MAX {
                        1.0
                    } else if let Some(o) = p.output {
                        self.activation_degree(o, p.term, ws)
                    } else {
                        ws.memb[p.term]
                    };
                    for h in p.hedges.iter().rev() {
                        m = h.apply(m);
                    }
                    ws.stack.push(m);
                }
                Node::And | Node::Or => {
                    let b = ws.stack.pop().unwrap_or(f64::NAN);
                    let a = ws.stack.pop().unwrap_or(f64::NAN);
                    ws.stack.push(match node {
                        Node::And => ops.conjunction.map_or(f64::NAN, |t| t.apply(a, b)),
                        _ => ops.disjunction.map_or(f64::NAN, |s| s.apply(a, b)),
                    });
                }
            }
        }
        ws.stack.pop().unwrap_or(f64::NAN)
    }

    /// The activation degree of term `t` of output `o` from the rules evaluated so far:
    /// their degrees for that term combined by the output's aggregation (summed without one),
    /// which is what a proposition on an output variable reads in fuzzylite.
    fn activation_degree(&self, o: usize, t: usize, ws: &Workspace) -> f64 {
        if self.exact[o] {
            // Exact outputs aggregate by max and keep, per term, the strongest degree.
            let l = ws.levels[self.level_off[o] + t];
            return l[0].max(l[1]);
        }
        let agg = self.fis.outputs[o].aggregation;
        ws.fired[o]
            .iter()
            .filter(|f| f.term == t)
            .fold(0.0, |acc, f| match agg {
                Some(s) => s.apply(acc, f.degree),
                None => acc + f.degree,
            })
    }

    fn implication(&self, f: &Fired) -> TNorm {
        self.blocks[self.rule_block[f.rule]]
            .implication
            .unwrap_or(TNorm::Minimum)
    }

    fn hedges(&self, f: &Fired) -> &[Hedge] {
        &self.rules[f.rule].consequents[f.consequent].hedges
    }

    /// The aggregated membership of output `o` at `x` (fuzzylite's `Aggregated::membership`).
    fn aggregated(&self, o: usize, ws: &Workspace, x: f64) -> f64 {
        let v = &self.fis.outputs[o];
        if self.exact[o] {
            // Levels per term and implication (see `process`); max aggregation.
            return ws.levels[self.level_off[o]..self.level_off[o + 1]]
                .iter()
                .zip(&v.terms)
                .fold(0.0, |acc, (l, t)| {
                    let m = t.membership(x, &ws.inputs);
                    acc.max(l[0].min(m)).max(l[1] * m)
                });
        }
        let agg = v.aggregation.unwrap_or(SNorm::Maximum);
        ws.fired[o].iter().fold(0.0, |acc, f| {
            let mut m = v.terms[f.term].membership(x, &ws.inputs);
            for h in self.hedges(f).iter().rev() {
                m = h.apply(m);
            }
            agg.apply(acc, self.implication(f).apply(f.degree, m))
        })
    }

    /// An exactly integrable output's value from its levels `ws.levels[span]` by a
    /// defuzzifier other than the centroid, from the aggregate's pieces. Out of line:
    /// inlined, its frame made every centroid's call enter and leave it.
    #[inline(never)]
    fn defuzzify_pieces(
        &self,
        d: &Defuzzifier,
        table: &defuzz::PlTable,
        span: std::ops::Range<usize>,
        ws: &mut Workspace,
    ) -> f64 {
        let levels = &ws.levels[span];
        let mut segs = std::mem::take(&mut ws.pl.segs);
        segs.clear();
        defuzz::fold_pieces(table, levels, &mut ws.pl, (), |(), g| segs.push(g));
        let y = match d {
            Defuzzifier::Bisector { .. } => defuzz::bisector_exact(&segs),
            Defuzzifier::SmallestOfMaximum { .. } => defuzz::maxima_exact(&segs).0,
            Defuzzifier::LargestOfMaximum { .. } => defuzz::maxima_exact(&segs).1,
            _ => {
                let (lo, hi) = defuzz::maxima_exact(&segs);
                0.5 * (lo + hi)
            }
        };
        ws.pl.segs = segs;
        y
    }

    /// An exact output's last value, when its levels are bit for bit the last ones: a value
    /// is a function of the levels alone. Checked before the call that defuzzifies, which
    /// costs more to enter than the comparison.
    #[inline]
    fn remembered(&self, o: usize, ws: &Workspace) -> Option<f64> {
        if !self.memo[o] {
            return None;
        }
        let span = self.level_off[o]..self.level_off[o + 1];
        let same = |a: &[f64; 2], b: &[f64; 2]| {
            a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits()
        };
        let levels = &ws.levels[span.clone()];
        ws.memo_levels[span]
            .iter()
            .zip(levels)
            .all(|(a, b)| same(a, b))
            .then(|| ws.memo_out[o])
    }

    /// An output defuzzified exactly from its table (one that `Engine::remembered` checks),
    /// its value remembered with its levels. Called by the evaluation loop itself, not through
    /// `Engine::defuzzify`: that function's frame holds every defuzzifier and cost about 10
    /// instructions a call to enter and leave.
    #[inline(never)]
    fn defuzzify_remembered(&self, o: usize, ws: &mut Workspace) -> f64 {
        let span = self.level_off[o]..self.level_off[o + 1];
        let Some(table) = &self.tables[o] else {
            return f64::NAN;
        };
        // (`Engine::remembered` found these levels new.)
        let y = match &self.fis.outputs[o].defuzzifier {
            Defuzzifier::Centroid { .. } => {
                crate::caps::centroid(table, &ws.levels[span.clone()], &mut ws.pl)
            }
            d => self.defuzzify_pieces(d, table, span.clone(), ws),
        };
        // Pair by pair: a few stores, where `copy_from_slice` called memcpy.
        for (m, l) in ws.memo_levels[span.clone()]
            .iter_mut()
            .zip(&ws.levels[span])
        {
            *m = *l;
        }
        ws.memo_out[o] = y;
        y
    }

    fn defuzzify(&self, o: usize, ws: &mut Workspace) -> f64 {
        let v = &self.fis.outputs[o];
        // An exact output with no activated term has no pieces, hence no area: NaN below.
        if !self.exact[o] && ws.fired[o].is_empty() {
            return f64::NAN;
        }
        match v.defuzzifier {
            Defuzzifier::WeightedAverage { .. } | Defuzzifier::WeightedSum { .. } => {
                let (mut sw, mut swz) = (0.0, 0.0);
                for f in &ws.fired[o] {
                    let t = &v.terms[f.term];
                    // A weighted term has no membership to modify: the consequent's hedges
                    // act on the rule's degree, as in fuzzylite.
                    let w = self.rules[f.rule].consequents[..=f.consequent]
                        .iter()
                        .fold(f.degree, |w, c| {
                            c.hedges.iter().rev().fold(w, |w, h| h.apply(w))
                        });
                    // Tsukamoto for a monotonic term: where it reaches the degree; otherwise
                    // (Constant, Linear) Takagi-Sugeno: the term's value.
                    let z = match &t.shape {
                        // The formula reads x (the degree), the inputs and the outputs' current
                        // values: those before `o` from this evaluation, the others from the
                        // last one (fuzzylite's order).
                        Shape::Function { formula } => {
                            let mut vals = std::mem::take(&mut ws.formula);
                            vals.clear();
                            vals.push(w);
                            vals.extend_from_slice(&ws.inputs);
                            vals.extend_from_slice(&ws.previous);
                            let z = t.height * formula.eval(&vals);
                            ws.formula = vals;
                            z
                        }
                        s => sampled::tsukamoto(s, w)
                            .unwrap_or_else(|| t.membership(0.0, &ws.inputs)),
                    };
                    sw += w;
                    swz += w * z;
                }
                if matches!(v.defuzzifier, Defuzzifier::WeightedSum { .. }) {
                    swz
                } else if sw > 0.0 {
                    swz / sw
                } else {
                    f64::NAN
                }
            }
            // (Reached only with remembering switched off, as a test does.)
            _ if self.exact[o] => self.defuzzify_remembered(o, ws),
            d => {
                let n = d.resolution().unwrap_or(DEFAULT_RESOLUTION);
                let f = |x: f64| self.aggregated(o, ws, x);
                // Areas need no samples: adaptive quadrature from the terms' characteristic
                // points (their parameters) to a relative 1e-12.
                let splits = || -> Vec<f64> {
                    let mut pts = Vec::new();
                    for fd in &ws.fired[o] {
                        let t = &v.terms[fd.term];
                        pts.extend(t.shape.params());
                        // A minimum implication clips the term: split where it is cut.
                        if self.implication(fd) == TNorm::Minimum && self.hedges(fd).is_empty() {
                            quadrature::crossings(t, fd.degree, &mut pts);
                        }
                    }
                    pts
                };
                match d {
                    Defuzzifier::Centroid { .. } => {
                        quadrature::centroid(f, v.min, v.max, &splits())
                    }
                    Defuzzifier::Bisector { .. } => {
                        quadrature::bisector(f, v.min, v.max, &splits())
                    }
                    Defuzzifier::SmallestOfMaximum { .. } => {
                        defuzz::maxima_numeric(f, v.min, v.max, n).0
                    }
                    Defuzzifier::LargestOfMaximum { .. } => {
                        defuzz::maxima_numeric(f, v.min, v.max, n).1
                    }
                    _ => {
                        let (lo, hi) = defuzz::maxima_numeric(f, v.min, v.max, n);
                        0.5 * (lo + hi)
                    }
                }
            }
        }
    }

    /// fuzzylite's defuzzification: the aggregate sampled at the resolution (see
    /// [`crate::sampled`]); weighted defuzzifiers as in exact mode.
    fn defuzzify_sampled(&self, o: usize, ws: &mut Workspace) -> f64 {
        let v = &self.fis.outputs[o];
        let d = v.defuzzifier;
        if d.is_weighted() {
            return self.defuzzify(o, ws);
        }
        let n = d.resolution().unwrap_or(sampled::DEFAULT_RESOLUTION);
        let f = |x: f64| self.aggregated(o, ws, x);
        match d {
            Defuzzifier::Centroid { .. } => sampled::centroid(f, v.min, v.max, n),
            Defuzzifier::Bisector { .. } => sampled::bisector(f, v.min, v.max, n),
            Defuzzifier::SmallestOfMaximum { .. } => {
                sampled::smallest_of_maximum(f, v.min, v.max, n)
            }
            Defuzzifier::LargestOfMaximum { .. } => sampled::largest_of_maximum(f, v.min, v.max, n),
            _ => sampled::mean_of_maximum(f, v.min, v.max, n),
        }
    }

    /// The aggregated output membership of output `o` at `x` after the last evaluation with
    /// `ws` (for plotting what the defuzzifier saw).
    pub fn aggregated_membership(&self, o: usize, ws: &Workspace, x: f64) -> f64 {
        self.aggregated(o, ws, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fll;

    /// Evaluates `rows` with the compact rule table and with the general rule loop; both must
    /// give bit-identical outputs and rule degrees.
    fn fast_equals_general(text: &str, rows: &[Vec<f64>]) {
        let fast = Engine::new(fll::parse_str(text, "<test>").unwrap()).unwrap();
        assert!(fast.fast_rules.is_some(), "expected the compact rule table");
        let mut general = fast.clone();
        general.fast_rules = None;
        let (mut wf, mut wg) = (fast.workspace(), general.workspace());
        let n = fast.n_outputs();
        let (mut of, mut og) = (vec![0.0; n], vec![0.0; n]);
        for x in rows {
            fast.process(x, &mut wf, &mut of);
            general.process(x, &mut wg, &mut og);
            for (a, b) in of.iter().zip(&og) {
                assert!(a.to_bits() == b.to_bits(), "{x:?}: {of:?} vs {og:?}");
            }
            assert_eq!(wf.rule_activations(), wg.rule_activations(), "{x:?}");
        }
    }

    fn grid(ranges: &[(f64, f64)], n: usize) -> Vec<Vec<f64>> {
        let mut rows = vec![vec![]];
        for &(lo, hi) in ranges {
            rows = rows
                .into_iter()
                .flat_map(|r| {
                    (0..=n).map(move |k| {
                        let mut r = r.clone();
                        r.push(lo + (hi - lo) * k as f64 / n as f64);
                        r
                    })
                })
                .collect();
        }
        rows
    }

    #[test]
    fn a_remembered_output_equals_one_computed_afresh() {
        // One workspace carries its last levels from row to row (repeats, returns, and rows
        // that change one input a little); each output must equal an engine's that
        // remembers nothing.
        let text = std::fs::read_to_string("../sim/data/paper_flc.fll").unwrap();
        let e = Engine::new(fll::parse_str(&text, "<test>").unwrap()).unwrap();
        assert!(e.memo.iter().all(|&m| m), "both outputs are remembered");
        let mut plain = e.clone();
        plain.memo.iter_mut().for_each(|m| *m = false);
        let mut rows = grid(
            &[(0.0, 110.0), (-95.0, 95.0), (0.0, 60.0), (-180.0, 180.0)],
            5,
        );
        let again: Vec<Vec<f64>> = rows.iter().step_by(7).cloned().collect();
        rows.extend(again.iter().flat_map(|r| [r.clone(), r.clone()]));
        let mut ws = e.workspace();
        let (mut carried, mut fresh) = ([0.0; 2], [0.0; 2]);
        for x in &rows {
            e.process(x, &mut ws, &mut carried);
            plain.process(x, &mut plain.workspace(), &mut fresh);
            assert_eq!(carried.map(f64::to_bits), fresh.map(f64::to_bits), "{x:?}");
        }
    }

    #[test]
    fn a_scaled_level_is_read_only_where_a_product_block_feeds_the_output() {
        // Two blocks feed one output, one capping (minimum implication) and one scaling
        // (product): its table must read the scaled levels, checked against the aggregate's
        // midpoint-rule centroid; the paper's controller has no product block.
        let text = "Engine: mixed
InputVariable: a
  range: 0 10
  term: lo Triangle 0 0 10
  term: hi Triangle 0 10 10
OutputVariable: y
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid 100
  term: small Triangle 0 0 0.6
  term: big Trapezoid 0.3 0.8 1 1
RuleBlock: capped
  implication: Minimum
  rule: if a is lo then y is small
RuleBlock: scaled
  implication: AlgebraicProduct
  rule: if a is hi then y is big
";
        let e = Engine::new(fll::parse_str(text, "<test>").unwrap()).unwrap();
        assert!(e.tables[0].as_ref().is_some_and(|t| t.may_scale));
        let mut blind = e.clone();
        if let Some(t) = blind.tables[0].as_mut() {
            t.may_scale = false;
        }
        let (mut ws, mut out, mut off) = (e.workspace(), [0.0], [0.0]);
        for x in [2.0, 5.0, 7.5] {
            e.process(&[x], &mut ws, &mut out);
            let n = 200_000;
            let (mut area, mut moment) = (0.0, 0.0);
            for k in 0..n {
                let y = (k as f64 + 0.5) / n as f64;
                let m = e.aggregated_membership(0, &ws, y);
                area += m;
                moment += m * y;
            }
            let reference = moment / area;
            assert!(
                (out[0] - reference).abs() < 1e-6,
                "a = {x}: {} vs {reference}",
                out[0]
            );
            // Blind to the scaled level, the capped form would integrate `small` alone.
            blind.process(&[x], &mut blind.workspace(), &mut off);
            assert!((off[0] - reference).abs() > 1e-3, "a = {x}: {}", off[0]);
        }
        let paper = std::fs::read_to_string("../sim/data/paper_flc.fll").unwrap();
        let p = Engine::new(fll::parse_str(&paper, "<test>").unwrap()).unwrap();
        assert!(p.tables.iter().flatten().all(|t| !t.may_scale));
    }

    #[test]
    fn compact_rules_equal_the_general_loop_on_the_paper_controller() {
        let text = std::fs::read_to_string("../sim/data/paper_flc.fll").unwrap();
        let rows = grid(
            &[(0.0, 110.0), (-95.0, 95.0), (0.0, 200.0), (-180.0, 180.0)],
            12,
        );
        fast_equals_general(&text, &rows);
    }

    const TWO_INPUTS: &str = "Engine: t
InputVariable: a
  range: 0 10
  term: lo Triangle 0 0 6 HEIGHT
  term: hi Trapezoid 4 7 10 10
InputVariable: b
  range: 0 10
  term: lo Ramp 8 0
  term: hi Triangle 2 10 10
OutputVariable: y
  range: 0 1
  aggregation: Maximum
  defuzzifier: DEFUZZ
  term: small Triangle 0 0 0.6
  term: big Trapezoid 0.3 0.8 1 1
RuleBlock: r
  conjunction: CONJ
  implication: IMPL
  rule: if a is lo and b is lo then y is small
  rule: if a is lo and b is hi then y is big with 0.5
  rule: if a is hi then y is big
  rule: if b is hi and a is hi then y is small with 0.25
";

    #[test]
    fn compact_rules_equal_the_general_loop_for_other_operators() {
        let rows = grid(&[(-1.0, 11.0), (-1.0, 11.0)], 40);
        for height in ["1", "0.5", "-0.5"] {
            for conj in ["Minimum", "AlgebraicProduct", "EinsteinProduct"] {
                for imp in ["Minimum", "AlgebraicProduct"] {
                    for d in ["Centroid 100", "Bisector 100", "MeanOfMaximum 100"] {
                        let text = TWO_INPUTS
                            .replace("HEIGHT", height)
                            .replace("CONJ", conj)
                            .replace("IMPL", imp)
                            .replace("DEFUZZ", d);
                        fast_equals_general(&text, &rows);
                    }
                }
            }
        }
    }

    #[test]
    fn compact_rules_equal_the_general_loop_with_an_infinite_height() {
        // Every term a trapezoid, one of infinite height: outside its support its membership
        // is inf * 0 = NaN, not zero, so the support's test may not give the nonzero bits.
        let text = TWO_INPUTS
            .replace("HEIGHT", "inf")
            .replace("term: lo Ramp 8 0", "term: lo Triangle 0 0 8")
            .replace("CONJ", "Minimum")
            .replace("IMPL", "Minimum")
            .replace("DEFUZZ", "Centroid 100");
        let e = Engine::new(fll::parse_str(&text, "<test>").unwrap()).unwrap();
        assert!(e.input_traps.is_some() && !e.trap_bits);
        fast_equals_general(&text, &grid(&[(-1.0, 11.0), (-1.0, 11.0)], 48));
    }

    #[test]
    fn compact_rules_equal_the_general_loop_on_random_systems() {
        // A fixed LCG: the same 300 random Mamdani systems every run.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let pick = |n: usize, r: f64| ((r * n as f64) as usize).min(n - 1);
        for case in 0..300 {
            let mut text = format!("Engine: random{case}\n");
            let n_in = 2 + case % 2;
            let mut terms_of = Vec::new();
            let term = |name: String, next: &mut dyn FnMut() -> f64| {
                let mut v: Vec<f64> = (0..4).map(|_| (10.0 * next()).round() / 2.0).collect();
                v.sort_by(f64::total_cmp);
                let height = if next() < 0.8 { "" } else { " 0.7" };
                if next() < 0.5 {
                    format!(
                        "  term: {name} Triangle {} {} {}{height}\n",
                        v[0], v[1], v[3]
                    )
                } else {
                    format!(
                        "  term: {name} Trapezoid {} {} {} {}{height}\n",
                        v[0], v[1], v[2], v[3]
                    )
                }
            };
            for i in 0..n_in {
                text += &format!("InputVariable: in{i}\n  range: -1 6\n");
                let n = 2 + pick(3, next());
                for k in 0..n {
                    text += &term(format!("t{k}"), &mut next);
                }
                terms_of.push(n);
            }
            let n_out = 1 + case % 2;
            let defuzz = ["Centroid 100", "Bisector 100", "SmallestOfMaximum 100"][case % 3];
            let mut out_terms = Vec::new();
            for o in 0..n_out {
                text += &format!(
                    "OutputVariable: out{o}\n  range: 0 5\n  aggregation: Maximum\n  defuzzifier: {defuzz}\n"
                );
                let n = 2 + pick(3, next());
                for k in 0..n {
                    text += &term(format!("u{k}"), &mut next);
                }
                out_terms.push(n);
            }
            let conj = ["Minimum", "AlgebraicProduct"][pick(2, next())];
            let imp = ["Minimum", "AlgebraicProduct"][pick(2, next())];
            text += &format!("RuleBlock: r\n  conjunction: {conj}\n  implication: {imp}\n");
            for _ in 0..5 + pick(8, next()) {
                let mut props = Vec::new();
                for (i, &n) in terms_of.iter().enumerate() {
                    if next() < 0.7 {
                        props.push(format!("in{i} is t{}", pick(n, next())));
                    }
                }
                if props.is_empty() {
                    continue;
                }
                let o = pick(n_out, next());
                let w = if next() < 0.7 {
                    String::new()
                } else {
                    format!(" with {:.2}", next())
                };
                text += &format!(
                    "  rule: if {} then out{o} is u{}{w}\n",
                    props.join(" and "),
                    pick(out_terms[o], next())
                );
            }
            let rows: Vec<Vec<f64>> = (0..40)
                .map(|_| {
                    (0..n_in)
                        .map(|_| (-1.0 + 7.0 * next()) * 4.0)
                        .map(f64::round)
                        .map(|x| x / 4.0)
                        .collect()
                })
                .collect();
            fast_equals_general(&text, &rows);
        }
    }

    #[test]
    fn a_nan_input_takes_the_general_path_and_is_ignored_by_the_minimum() {
        // fuzzylite's minimum ignores NaN: `b is lo` alone decides rule 1.
        let text = TWO_INPUTS
            .replace("HEIGHT", "1")
            .replace("CONJ", "Minimum")
            .replace("IMPL", "Minimum")
            .replace("DEFUZZ", "Centroid 100");
        let e = Engine::new(fll::parse_str(&text, "<test>").unwrap()).unwrap();
        let mut ws = e.workspace();
        let mut out = [0.0];
        e.process(&[f64::NAN, 2.0], &mut ws, &mut out);
        assert_eq!(ws.rule_activations()[0], 0.75);
        assert!(out[0].is_finite());
    }
}

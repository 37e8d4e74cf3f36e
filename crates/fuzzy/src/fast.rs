//! The compact rule table of the hot path: every rule a plain conjunction (`a and b and ...`)
//! into outputs aggregated by the maximum (the paper's controller and most Mamdani systems).
//!
//! With the minimum as conjunction and memberships that cannot be negative, a rule whose
//! first proposition is zero has degree zero. Rules are therefore grouped by their first
//! proposition and a group whose membership is zero is skipped: in a partition of an input
//! most terms are zero, so most rules are (28 of the paper's 40 with an obstacle in view).
//! Within a group that is not skipped, a rule whose other propositions include a zero is
//! passed over by a bit mask test against the nonzero memberships (10 of the remaining 12).
//! The few that fire scatter their degrees into the term levels.
//!
//! Otherwise every degree is computed first, then each term's level is the maximum over the
//! rules that name it, gathered in registers: with every rule firing, scattering makes a
//! chain of read-modify-writes through memory, which was most of the rule time.

use crate::norm::TNorm;
use crate::rule::CompiledRule;

/// A rule in compact form.
#[derive(Debug, Clone)]
struct FastRule {
    /// Membership indices; unused ones read the +inf pad after the memberships.
    props: [u32; 4],
    n_props: u8,
    conjunction: TNorm,
    weight: f64,
    /// Position in the rule base (of the activation degree).
    index: u32,
    /// The level-table slots it feeds (see `FastRules::slots`).
    slots: [u32; 4],
    n_slots: u8,
    /// A bit per membership it reads (see `FastRules::masks`).
    mask: u64,
}

/// The compact form of a rule base (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct FastRules {
    /// Sorted by first proposition.
    rules: Vec<FastRule>,
    /// Runs of `rules` sharing their first proposition: (membership, start, end).
    groups: Vec<(u32, u32, u32)>,
    /// Every rule's conjunction is the minimum (or it has one proposition) and no membership
    /// is negative: a group with a zero first membership has degree zero throughout.
    skip_zero: bool,
    /// With `skip_zero`, every membership index is below 64: a rule is visited only when
    /// all its memberships are nonzero (its `mask` within the nonzero ones), since one zero
    /// makes its degree zero. With an obstacle in view, 2 of the 12 rules of the paper's
    /// nonzero groups fire; the others cost a mask test instead of their minimum.
    masks: bool,
    /// Per fed slot of the flattened level table (2 x term slot + product implication?):
    /// the slot and the range of `sources` holding its rules.
    slots: Vec<(u32, u32, u32)>,
    sources: Vec<u32>,
}

impl FastRules {
    /// The compact form, when every rule qualifies: a plain conjunction of at most 4
    /// propositions into outputs that `slot_of(output, term)` places in the level table
    /// (`None` for an output outside it). `conjunction[r]` and `product[r]` are rule `r`'s
    /// block operators; `pad` is the index of the +inf membership pad; `nonnegative` says
    /// that no input membership can be negative.
    pub(crate) fn compile(
        rules: &[CompiledRule],
        conjunction: impl Fn(usize) -> TNorm,
        product: impl Fn(usize) -> bool,
        slot_of: impl Fn(usize, usize) -> Option<usize>,
        pad: usize,
        nonnegative: bool,
    ) -> Option<FastRules> {
        let mut compact = Vec::with_capacity(rules.len());
        let mut feeds: Vec<(usize, u32)> = Vec::new();
        for (r, rule) in rules.iter().enumerate() {
            let props = rule.conjunction_of.as_ref()?;
            if props.is_empty() || props.len() > 4 || rule.consequents.len() > 4 {
                return None;
            }
            let mut fr = FastRule {
                props: [pad as u32; 4],
                n_props: props.len() as u8,
                conjunction: conjunction(r),
                weight: rule.weight,
                index: r as u32,
                slots: [0; 4],
                n_slots: rule.consequents.len() as u8,
                mask: 0,
            };
            for (k, &t) in props.iter().enumerate() {
                fr.props[k] = t as u32;
                fr.mask |= 1u64.checked_shl(t as u32).unwrap_or(0);
            }
            for (k, c) in rule.consequents.iter().enumerate() {
                let slot = 2 * slot_of(c.output, c.term)? + usize::from(product(r));
                fr.slots[k] = slot as u32;
                feeds.push((slot, r as u32));
            }
            compact.push(fr);
        }
        feeds.sort_unstable();
        let mut slots: Vec<(u32, u32, u32)> = Vec::new();
        let mut sources = Vec::with_capacity(feeds.len());
        for (k, &(slot, r)) in feeds.iter().enumerate() {
            if k == 0 || feeds[k - 1].0 != slot {
                slots.push((slot as u32, k as u32, k as u32));
            }
            sources.push(r);
            if let Some(last) = slots.last_mut() {
                last.2 = k as u32 + 1;
            }
        }
        let minimum = compact
            .iter()
            .all(|r| r.n_props == 1 || r.conjunction == TNorm::Minimum);
        compact.sort_by_key(|r| r.props[0]);
        let mut groups: Vec<(u32, u32, u32)> = Vec::new();
        for (k, r) in compact.iter().enumerate() {
            match groups.last_mut() {
                Some(g) if g.0 == r.props[0] => g.2 = k as u32 + 1,
                _ => groups.push((r.props[0], k as u32, k as u32 + 1)),
            }
        }
        // A finite weight that is not negative gives a rule with a zero membership the
        // degree +0, which changes nothing: the engine's nonzero bits may then be a superset
        // (see `run`).
        let sane_weights = compact
            .iter()
            .all(|r| r.weight.is_finite() && r.weight >= 0.0);
        Some(FastRules {
            rules: compact,
            groups,
            skip_zero: minimum && nonnegative,
            masks: pad < 64 && sane_weights,
            slots,
            sources,
        })
    }

    /// Rule degrees into `activations` and term levels into `levels` (flattened, zeroed
    /// here). No membership may be NaN (the engine takes the general path for NaN inputs):
    /// the minimum is then a plain comparison. `nonzero`, when the caller has it, holds a
    /// bit for every membership (below 64) that is not zero, and perhaps for some that are:
    /// such a rule is then visited and gives +0, as if passed over.
    #[inline]
    pub(crate) fn run(
        &self,
        memb: &[f64],
        nonzero: Option<u64>,
        activations: &mut [f64],
        levels: &mut [f64],
    ) {
        let max = |x: f64, y: f64| if x > y { x } else { y };
        levels.fill(0.0);
        if self.skip_zero {
            // Few rules fire: scatter their degrees into the levels.
            activations.fill(0.0);
            // The nonzero memberships (the pad, +inf, among them); without masks no rule is
            // passed over.
            let nonzero = if !self.masks {
                u64::MAX
            } else if let Some(bits) = nonzero {
                bits
            } else {
                memb.iter()
                    .enumerate()
                    .take(64)
                    .fold(0u64, |z, (k, &m)| z | u64::from(m != 0.0) << k)
            };
            for &(first, start, end) in &self.groups {
                if memb[first as usize] == 0.0 {
                    continue;
                }
                for fr in &self.rules[start as usize..end as usize] {
                    if fr.mask & !nonzero != 0 {
                        // A zero membership: degree zero, which changes no level.
                        continue;
                    }
                    let [a, b, c, d] = fr.props.map(|t| memb[t as usize]);
                    let min = |x: f64, y: f64| if x < y { x } else { y };
                    let degree = fr.weight * min(min(a, b), min(c, d));
                    activations[fr.index as usize] = degree;
                    for &slot in &fr.slots[..fr.n_slots as usize] {
                        levels[slot as usize] = max(levels[slot as usize], degree);
                    }
                }
            }
            return;
        }
        for fr in &self.rules {
            let rest = &fr.props[1..fr.n_props as usize];
            let v = rest.iter().fold(memb[fr.props[0] as usize], |v, &t| {
                fr.conjunction.apply(v, memb[t as usize])
            });
            activations[fr.index as usize] = fr.weight * v;
        }
        for &(slot, start, end) in &self.slots {
            // With max aggregation, rules sharing a term and implication reduce to the
            // strongest: max(min(a, f), min(b, f)) = min(max(a, b), f). Four running maxima,
            // not one: the maximum is exact in any order, and one chain of dependent maxsd
            // was the rule table's bottleneck.
            let sources = &self.sources[start as usize..end as usize];
            let mut acc = [0.0f64; 4];
            let mut chunks = sources.chunks_exact(4);
            for c in &mut chunks {
                for k in 0..4 {
                    acc[k] = max(acc[k], activations[c[k] as usize]);
                }
            }
            for (k, &r) in chunks.remainder().iter().enumerate() {
                acc[k] = max(acc[k], activations[r as usize]);
            }
            levels[slot as usize] = max(max(acc[0], acc[1]), max(acc[2], acc[3]));
        }
    }
}

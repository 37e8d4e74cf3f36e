//! The exact centroid of an output whose activated terms are all capped at their levels (the
//! min implication, no scaled level set) and never more than two of them not zero on one
//! interval of its table: the paper's controller, and most Mamdani partitions.
//!
//! The pieces, their ends and their order are those of [`defuzz::fold_pieces`], so the centroid
//! is the same to the bit. What goes is the general fold's bookkeeping, which was most of its
//! instructions (and the instructions were the time: the loop runs at the width of the core):
//! each interval is one record holding its two terms' lines, not a slice of a list; the lines
//! are read from the levels directly, not gathered into a scratch vector; the two lines'
//! crossing, which no level moves, is computed once when the table is built.

use crate::defuzz::{self, Moments, PlScratch, PlTable};

/// An interval `(a, b)` of a table with at most two terms not zero on it, each as the line
/// `c + m (x - a)`, in the table's order of its terms.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Meet {
    a: f64,
    b: f64,
    /// The terms' places among the levels.
    t: [u32; 2],
    m: [f64; 2],
    c: [f64; 2],
    /// Each line at `a` and at `b`, `c + m (x - a)` as the general fold computes it there:
    /// no level moves them.
    at: [[f64; 2]; 2],
    /// `a + (c1 - c0) / (m0 - m1)`: where the two lines cross, as the general fold computes it.
    cross: f64,
    /// How many terms are not zero here (0, 1 or 2).
    n: u8,
}

/// The intervals of a table as [`Meet`]s; empty when some interval has more than two terms
/// not zero (the general fold takes such a table). `nz[nz_off[k]..nz_off[k + 1]]` are the
/// terms of interval `(xs[k], xs[k + 1])`, as in [`PlTable`].
pub(crate) fn meets(xs: &[f64], nz: &[(usize, f64, f64)], nz_off: &[usize]) -> Vec<Meet> {
    let mut out = Vec::with_capacity(xs.len().saturating_sub(1));
    for (k, w) in xs.windows(2).enumerate() {
        let here = &nz[nz_off[k]..nz_off[k + 1]];
        if here.len() > 2 {
            return Vec::new();
        }
        let mut meet = Meet {
            a: w[0],
            b: w[1],
            t: [0; 2],
            m: [0.0; 2],
            c: [0.0; 2],
            at: [[0.0; 2]; 2],
            cross: f64::NAN,
            n: here.len() as u8,
        };
        for (i, &(t, m, c)) in here.iter().enumerate() {
            meet.t[i] = t as u32;
            meet.m[i] = m;
            meet.c[i] = c;
            // The general fold's expression, at both ends (at `a`, `x - a` is 0).
            let line = |x: f64| c + m * (x - w[0]);
            meet.at[i] = [line(w[0]), line(w[1])];
        }
        if let [(_, m0, c0), (_, m1, c1)] = *here {
            meet.cross = w[0] + (c1 - c0) / (m0 - m1);
        }
        out.push(meet);
    }
    out
}

/// The exact centroid of the aggregate of `levels` (NaN when its area is zero), bit for bit
/// [`defuzz::centroid_table`], which it calls where this form does not apply.
#[inline(never)]
pub(crate) fn centroid(table: &PlTable, levels: &[[f64; 2]], s: &mut PlScratch) -> f64 {
    // A scaled level set: the general fold's form applies. No rule can set one in most
    // systems (no product implication), and then none is read.
    let scaled = table.may_scale && levels.iter().any(|l| l[1] != 0.0);
    let meets = &table.meets;
    if scaled || meets.is_empty() {
        return defuzz::centroid_table(table, levels, s);
    }
    // Only the intervals where some activated term is not zero.
    let (mut lo, mut hi) = (usize::MAX, 0);
    for (l, span) in levels.iter().zip(&table.span) {
        if l[0] > 0.0 && span.0 <= span.1 {
            lo = lo.min(span.0);
            hi = hi.max(span.1);
        }
    }
    let mut acc = Moments::default();
    let Some(run) = meets.get(lo..=hi) else {
        return acc.centroid();
    };
    for iv in run {
        let cap = |i: usize| levels[iv.t[i] as usize][0];
        acc = match iv.n {
            1 if cap(0) > 0.0 => one_line(acc, iv, 0, cap(0)),
            2 => match (cap(0), cap(1)) {
                (c0, c1) if c0 > 0.0 && c1 > 0.0 => two_lines(acc, iv, c0, c1),
                (c0, _) if c0 > 0.0 => one_line(acc, iv, 0, c0),
                (_, c1) if c1 > 0.0 => one_line(acc, iv, 1, c1),
                _ => acc,
            },
            _ => acc,
        };
    }
    acc.centroid()
}

/// [`defuzz::one_line_at`]'s pieces of line `i` of `iv` capped at `cap`, into the moments,
/// from the line's values at the interval's ends that the table holds.
#[inline(always)]
fn one_line(acc: Moments, iv: &Meet, i: usize, cap: f64) -> Moments {
    let line = (iv.m[i], iv.c[i], cap);
    defuzz::one_line_at(acc, &mut Moments::add, iv.a, iv.b, line, iv.at[i])
}

/// The pieces on `iv` of the envelope of its two lines capped at `cap0` and `cap1`: the
/// general fold's candidates in its order, sorted as it sorts them, its pieces between them.
#[inline(always)]
fn two_lines(mut acc: Moments, iv: &Meet, cap0: f64, cap1: f64) -> Moments {
    let (a, b) = (iv.a, iv.b);
    let ([m0, m1], [c0, c1]) = (iv.m, iv.c);
    let candidates = [
        a + (cap0 - c0) / m0,
        iv.cross,
        a + (cap1 - c0) / m0,
        a + (cap0 - c1) / m1,
        a + (cap1 - c1) / m1,
    ];
    // Those inside (a, b). A branch, not a count of comparisons: predicted, it lets the
    // stores below find their places before the divisions end.
    let mut inside = [0.0f64; 5];
    let mut n = 0;
    for x in candidates {
        if x > a && x < b {
            inside[n.min(4)] = x;
            n += 1;
        }
    }
    let inside = &mut inside[..n];
    for i in 1..inside.len() {
        let mut j = i;
        while j > 0 && inside[j - 1] > inside[j] {
            inside.swap(j - 1, j);
            j -= 1;
        }
    }
    // The envelope folded from zero over the two lines (their values `y0`, `y1` at a
    // point) in order, as the general fold does (plain comparisons: no operand is NaN).
    let env = |y0: f64, y1: f64| {
        let y0 = if y0 < cap0 { y0 } else { cap0 };
        let e = if y0 > 0.0 { y0 } else { 0.0 };
        let y1 = if y1 < cap1 { y1 } else { cap1 };
        if y1 > e { y1 } else { e }
    };
    let at = |x: f64| env(c0 + m0 * (x - a), c1 + m1 * (x - a));
    let (mut x0, mut y0) = (a, env(iv.at[0][0], iv.at[1][0]));
    for &x1 in inside.iter() {
        if x1 > x0 {
            let y1 = at(x1);
            acc = acc.add([x0, y0, x1, y1]);
            (x0, y0) = (x1, y1);
        }
    }
    if b > x0 {
        acc = acc.add([x0, y0, b, env(iv.at[0][1], iv.at[1][1])]);
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::term::{Shape, Term};

    /// A fixed LCG: the same systems every run.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `n` terms: a partition of triangles and shouldered trapezoids on [-1, n] (at most two
    /// meet anywhere), or trapezoids at random eighths of [0, 10] (often more than two).
    fn terms(rng: &mut Lcg, n: usize, partition: bool) -> Vec<Term> {
        (0..n)
            .map(|t| {
                let mut v: Vec<f64> = if partition {
                    let p = t as f64;
                    let top = if rng.next() < 0.3 { 0.25 } else { 0.0 };
                    vec![p - 1.0 + top, p - top, p + top, p + 1.0 - top]
                } else {
                    (0..4).map(|_| (80.0 * rng.next()).round() / 8.0).collect()
                };
                v.sort_by(f64::total_cmp);
                let [a, b, c, d] = [v[0], v[1], v[2], v[3]];
                Term::new("t", Shape::Trapezoid { a, b, c, d })
            })
            .collect()
    }

    #[test]
    fn the_capped_centroid_equals_the_general_folds_bit_for_bit() {
        let mut rng = Lcg(0x9e37_79b9_7f4a_7c15);
        let (mut fast, mut two) = (0, 0);
        for case in 0..4000 {
            let n = 2 + case % 6;
            let partition = case % 4 != 0;
            let terms = terms(&mut rng, n, partition);
            // Levels zero, fresh, or one shared by several terms (equal caps: candidates that
            // coincide); one case in eight with a scaled level too (the general fold's).
            let shared = rng.next();
            let scaled = case % 8 == 7;
            let levels: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    let r = rng.next();
                    let cap = if r < 0.25 {
                        0.0
                    } else if r < 0.45 {
                        shared
                    } else {
                        rng.next()
                    };
                    let scale = if scaled && rng.next() < 0.5 {
                        rng.next()
                    } else {
                        0.0
                    };
                    [cap, scale]
                })
                .collect();
            let (lo, hi) = if partition {
                (-1.0, n as f64)
            } else {
                (0.0, 10.0)
            };
            let table = PlTable::new(&terms, lo, hi);
            let mut s = PlScratch::default();
            let want = defuzz::centroid_table(&table, &levels, &mut s);
            let got = centroid(&table, &levels, &mut s);
            assert_eq!(got.to_bits(), want.to_bits(), "case {case}: {levels:?}");
            if !table.meets.is_empty() && !scaled {
                fast += 1;
                two += table
                    .meets
                    .iter()
                    .filter(|m| m.n == 2 && m.t.iter().all(|&t| levels[t as usize][0] > 0.0))
                    .count();
            }
        }
        // The capped form was taken, and its two-line intervals were met often.
        assert!(
            fast > 2000 && two > 3000,
            "{fast} capped cases, {two} two-line intervals"
        );
    }

    #[test]
    fn a_table_where_three_terms_meet_has_no_capped_form() {
        let t = |a, b, c| Term::new("t", Shape::Triangle { a, b, c });
        let table = PlTable::new(
            &[t(0.0, 2.0, 4.0), t(1.0, 2.0, 3.0), t(1.5, 2.0, 2.5)],
            0.0,
            4.0,
        );
        assert!(table.meets.is_empty());
        let pair = PlTable::new(&[t(0.0, 1.0, 2.0), t(1.0, 2.0, 3.0)], 0.0, 3.0);
        assert_eq!(
            pair.meets.iter().map(|m| m.n).collect::<Vec<_>>(),
            [1, 2, 1]
        );
        // Two triangles capped at 0.5 and 0.25: the first's trapezoid 0, 0.5, 1.5 falls to
        // 0.25 at 1.75, where the second's plateau takes over to 2.75, then its ramp to 3.
        // By hand: area 0.125 + 0.5 + 0.09375 + 0.25 + 0.03125 = 1, first moment 1/24 + 0.5
        // + 0.151041... + 0.5625 + 0.088541... = 1.34375.
        let mut s = PlScratch::default();
        let levels = [[0.5, 0.0], [0.25, 0.0]];
        let got = centroid(&pair, &levels, &mut s);
        assert!((got - 1.34375).abs() < 1e-12, "{got}");
        let want = defuzz::centroid_table(&pair, &levels, &mut s);
        assert_eq!(got.to_bits(), want.to_bits());
    }
}

//! Defuzzification: exact forms over piecewise-linear aggregates and fuzzylite's numeric forms.

use crate::term::Term;

/// A straight piece `(x0, y0) -> (x1, y1)` of a piecewise-linear aggregate.
pub(crate) type Seg = [f64; 4];

/// One activated term of an exactly integrable aggregate (test reference form): the term, its activation level and
/// whether the implication is the product (else the minimum).
#[cfg(test)]
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlFunc {
    pub term: usize,
    pub level: f64,
    pub product: bool,
}

/// Scratch buffers for the exact path.
#[derive(Debug, Clone, Default)]
pub(crate) struct PlScratch {
    #[cfg(test)]
    pts: Vec<f64>,
    #[cfg(test)]
    local: Vec<f64>,
    #[cfg(test)]
    lines: Vec<(f64, f64)>,
    #[cfg(test)]
    raw: Vec<(f64, f64, f64, bool)>,
    capped: Vec<(f64, f64, f64)>,
    fine: Vec<f64>,
    pub segs: Vec<Seg>,
}

/// The linear function `(slope, value at a)` of a piecewise-linear term on the open interval
/// `(a, b)`, found from two interior samples so that jumps at `a` or `b` do not matter.
#[inline]
fn term_line(t: &Term, a: f64, b: f64) -> (f64, f64) {
    let h = b - a;
    let (p, q) = (a + 0.25 * h, a + 0.75 * h);
    let (fp, fq) = (t.membership(p, &[]), t.membership(q, &[]));
    let m = (fq - fp) / (q - p);
    (m, fp - m * (p - a))
}

fn sort_dedup(v: &mut Vec<f64>) {
    v.sort_unstable_by(f64::total_cmp);
    v.dedup();
}

/// Builds the pieces of `max_k imp(level_k, term_k(x))` over `[min, max]` from the terms
/// directly (the reference for the tabulated form used by the engine).
#[cfg(test)]
pub(crate) fn build_segments(
    terms: &[Term],
    funcs: &[PlFunc],
    min: f64,
    max: f64,
    s: &mut PlScratch,
) {
    s.segs.clear();
    s.pts.clear();
    s.pts.push(min);
    s.pts.push(max);
    for f in funcs {
        let start = s.pts.len();
        terms[f.term].breakpoints(&mut s.pts);
        for x in &mut s.pts[start..] {
            *x = x.clamp(min, max);
        }
    }
    s.pts.retain(|x| x.is_finite());
    sort_dedup(&mut s.pts);
    for w in 0..s.pts.len().saturating_sub(1) {
        let (a, b) = (s.pts[w], s.pts[w + 1]);
        if b <= a {
            continue;
        }
        // Each term is linear on (a, b); a clipped one may bend once where it meets its level.
        s.local.clear();
        s.local.push(a);
        s.local.push(b);
        s.raw.clear();
        for f in funcs {
            let (m, c) = term_line(&terms[f.term], a, b);
            if m == 0.0 && c == 0.0 {
                continue;
            }
            s.raw.push((m, c, f.level, f.product));
            if !f.product && m != 0.0 {
                let x = a + (f.level - c) / m;
                if x > a && x < b {
                    s.local.push(x);
                }
            }
        }
        // Zero pieces add no area and no maximum.
        if s.raw.is_empty() {
            continue;
        }
        envelope(a, s);
    }
}

#[cfg(test)]
/// Upper envelope on `(a, b)` of the lines in `s.raw`, with bends at `s.local` (sorted in
/// here); appends its straight pieces to `s.segs`.
fn envelope(a: f64, s: &mut PlScratch) {
    if s.local.len() > 2 {
        sort_dedup(&mut s.local);
    }
    if let [(m, c, level, product)] = s.raw[..] {
        // One line: no crossings between lines, only the bend where it meets its level.
        let at = |x: f64| c + m * (x - a);
        for v in 0..s.local.len() - 1 {
            let (c0, c1) = (s.local[v], s.local[v + 1]);
            if c1 > c0 {
                let (y0, y1) = if product {
                    (level * at(c0), level * at(c1))
                } else if at(0.5 * (c0 + c1)) >= level {
                    (level, level)
                } else {
                    (at(c0), at(c1))
                };
                s.segs.push([c0, y0.max(0.0), c1, y1.max(0.0)]);
            }
        }
        return;
    }
    for v in 0..s.local.len() - 1 {
        let (c0, c1) = (s.local[v], s.local[v + 1]);
        if c1 <= c0 {
            continue;
        }
        // The clipped terms are straight on (c0, c1); their upper envelope bends only where
        // two of them cross.
        s.lines.clear();
        let mid = 0.5 * (c0 + c1);
        for &(m, c, level, product) in &s.raw {
            let at = |x: f64| c + m * (x - a);
            let line = if product {
                (level * m, level * at(c0))
            } else if at(mid) >= level {
                (0.0, level)
            } else {
                (m, at(c0))
            };
            s.lines.push(line);
        }
        s.fine.clear();
        s.fine.push(c0);
        s.fine.push(c1);
        for i in 0..s.lines.len() {
            for j in i + 1..s.lines.len() {
                let (mi, ci) = s.lines[i];
                let (mj, cj) = s.lines[j];
                if mi != mj {
                    let x = c0 + (cj - ci) / (mi - mj);
                    if x > c0 && x < c1 {
                        s.fine.push(x);
                    }
                }
            }
        }
        if s.fine.len() > 2 {
            sort_dedup(&mut s.fine);
        }
        let env = |x: f64, lines: &[(f64, f64)]| {
            lines
                .iter()
                .fold(0.0f64, |acc, &(m, c)| acc.max(c + m * (x - c0)))
        };
        for u in 0..s.fine.len() - 1 {
            let (e0, e1) = (s.fine[u], s.fine[u + 1]);
            if e1 > e0 {
                s.segs.push([e0, env(e0, &s.lines), e1, env(e1, &s.lines)]);
            }
        }
    }
}

/// The straight pieces of every term of a piecewise-linear output, precomputed at build time:
/// `xs` are all the terms' breakpoints in the output range; on `(xs[k], xs[k+1])` the terms
/// that are not zero are `nz[nz_off[k]..nz_off[k+1]]`, each as (term, slope, value at xs[k]).
#[derive(Debug, Clone)]
pub(crate) struct PlTable {
    xs: Vec<f64>,
    nz: Vec<(usize, f64, f64)>,
    nz_off: Vec<usize>,
    /// Per term, the intervals where it is not zero: `span[t] = (first, last)` inclusive.
    pub(crate) span: Vec<(usize, usize)>,
    /// The intervals as [`crate::caps::Meet`]s (empty when one has more than two terms).
    pub(crate) meets: Vec<crate::caps::Meet>,
    /// Whether some rule can set a scaled (product implication) level of the output; the
    /// engine clears it when none can, and the capped centroid then reads no scaled level.
    pub(crate) may_scale: bool,
}

impl PlTable {
    /// Tabulates `terms` over `[min, max]`.
    pub(crate) fn new(terms: &[Term], min: f64, max: f64) -> PlTable {
        let mut xs = vec![min, max];
        for t in terms {
            let start = xs.len();
            t.breakpoints(&mut xs);
            for x in &mut xs[start..] {
                *x = x.clamp(min, max);
            }
        }
        xs.retain(|x| x.is_finite());
        sort_dedup(&mut xs);
        let mut nz = Vec::new();
        let mut nz_off = vec![0];
        let mut span = vec![(usize::MAX, 0); terms.len()];
        for (k, w) in xs.windows(2).enumerate() {
            for (t, term) in terms.iter().enumerate() {
                let (m, c) = term_line(term, w[0], w[1]);
                if (m, c) != (0.0, 0.0) {
                    nz.push((t, m, c));
                    span[t] = (span[t].0.min(k), k);
                }
            }
            nz_off.push(nz.len());
        }
        for s in &mut span {
            if s.0 == usize::MAX {
                *s = (1, 0);
            }
        }
        PlTable {
            meets: crate::caps::meets(&xs, &nz, &nz_off),
            xs,
            nz,
            nz_off,
            span,
            may_scale: true,
        }
    }
}

/// Folds `f` over the straight pieces `[x0, y0, x1, y1]`, left to right, of
/// `max_t max(min(levels[t][0], term_t(x)), levels[t][1] * term_t(x))` over a precomputed
/// table (zero where no activated term is). `levels[t]` holds term `t`'s min-implication and
/// product-implication levels, zero when not activated. A fold, not a callback that writes
/// through a reference: the accumulator stays in registers.
#[inline]
pub(crate) fn fold_pieces<A>(
    table: &PlTable,
    levels: &[[f64; 2]],
    s: &mut PlScratch,
    init: A,
    mut f: impl FnMut(A, Seg) -> A,
) -> A {
    let mut acc = init;
    // Only the intervals where some activated term is not zero.
    let (mut lo, mut hi) = (usize::MAX, 0);
    for (l, span) in levels.iter().zip(&table.span) {
        if (l[0] > 0.0 || l[1] > 0.0) && span.0 <= span.1 {
            lo = lo.min(span.0);
            hi = hi.max(span.1);
        }
    }
    if lo > hi {
        return acc;
    }
    for k in lo..=hi {
        let (a, b) = (table.xs[k], table.xs[k + 1]);
        // The activated terms on (a, b) as lines `c + m (x - a)` capped at a level (the min
        // implication) or scaled (the product, uncapped).
        let nz = &table.nz[table.nz_off[k]..table.nz_off[k + 1]];
        if let [(t, m, c)] = *nz {
            // One term not zero here (most intervals of a partition): no envelope to find.
            let line = match levels[t] {
                [cap, 0.0] if cap > 0.0 => Some((m, c, cap)),
                [0.0, scale] if scale > 0.0 => Some((scale * m, scale * c, f64::INFINITY)),
                [0.0, 0.0] => continue,
                _ => None,
            };
            if let Some(line) = line {
                acc = one_line(acc, &mut f, a, b, line);
                continue;
            }
        }
        s.capped.clear();
        for &(t, m, c) in nz {
            let [cap, scale] = levels[t];
            if cap > 0.0 {
                s.capped.push((m, c, cap));
            }
            if scale > 0.0 {
                s.capped.push((scale * m, scale * c, f64::INFINITY));
            }
        }
        let lines = &s.capped[..];
        let env = |x: f64| {
            lines.iter().fold(0.0, |acc, &(m, c, cap)| {
                // Plain comparisons (maxsd/minsd): no operand here is NaN.
                let y = c + m * (x - a);
                let y = if y < cap { y } else { cap };
                if y > acc { y } else { acc }
            })
        };
        match *lines {
            [] => continue,
            [line] => {
                acc = one_line(acc, &mut f, a, b, line);
                continue;
            }
            _ => {}
        }
        // The envelope is straight between consecutive candidates: every place where a line
        // meets its cap, and every crossing of one activated term's line or cap with another's.
        // Up to 4 lines (at most 22 inside the interval) they live on the stack.
        let mut buf = [0.0f64; 22];
        let inside: &mut [f64] = if lines.len() <= 4 {
            let mut n = 0;
            candidates(a, b, lines, |x| {
                buf[n] = x;
                n += 1;
            });
            &mut buf[..n]
        } else {
            s.fine.clear();
            candidates(a, b, lines, |x| s.fine.push(x));
            &mut s.fine
        };
        // Insertion sort, inline: a few candidates, and a call here would spill the fold's
        // accumulator around it. Only those inside (a, b): `a` comes first and `b` last.
        for i in 1..inside.len() {
            let mut j = i;
            while j > 0 && inside[j - 1] > inside[j] {
                inside.swap(j - 1, j);
                j -= 1;
            }
        }
        let (mut x0, mut y0) = (a, env(a));
        for &x1 in inside.iter().chain([&b]) {
            if x1 > x0 {
                let y1 = env(x1);
                acc = f(acc, [x0, y0, x1, y1]);
                (x0, y0) = (x1, y1);
            }
        }
    }
    acc
}

/// Folds the pieces on `(a, b)` of one line `c + m (x - a)` capped at `cap` (infinite for the
/// product implication): straight, or bent once where it meets its cap.
#[inline(always)]
fn one_line<A>(
    acc: A,
    f: &mut impl FnMut(A, Seg) -> A,
    a: f64,
    b: f64,
    (m, c, cap): (f64, f64, f64),
) -> A {
    let line = |x: f64| c + m * (x - a);
    one_line_at(acc, f, a, b, (m, c, cap), [line(a), line(b)])
}

/// [`one_line`] from the line's values at `a` and `b` (`c + m (x - a)` there), which a caller
/// may have computed once for every level. A flat line (a plateau) needs no division: where
/// it meets its cap, `a + (cap - c) / 0`, is infinite or NaN, never inside.
#[inline(always)]
pub(crate) fn one_line_at<A>(
    acc: A,
    f: &mut impl FnMut(A, Seg) -> A,
    a: f64,
    b: f64,
    (m, c, cap): (f64, f64, f64),
    ends: [f64; 2],
) -> A {
    // Plain comparisons (maxsd/minsd): no operand here is NaN.
    let clamp = |y: f64| {
        let y = if y < cap { y } else { cap };
        if y > 0.0 { y } else { 0.0 }
    };
    let [ya, yb] = ends.map(clamp);
    if m == 0.0 {
        return f(acc, [a, ya, b, yb]);
    }
    let bend = a + (cap - c) / m;
    if bend > a && bend < b {
        let acc = f(acc, [a, ya, bend, cap]);
        f(acc, [bend, cap, b, yb])
    } else {
        f(acc, [a, ya, b, yb])
    }
}

/// Pushes every point of `(a, b)` where the envelope of the capped `lines` may bend (see
/// [`fold_pieces`]).
#[inline(always)]
fn candidates(a: f64, b: f64, lines: &[(f64, f64, f64)], mut push: impl FnMut(f64)) {
    let mut add = |x: f64| {
        if x > a && x < b {
            push(x);
        }
    };
    for (i, &(mi, ci, capi)) in lines.iter().enumerate() {
        add(a + (capi - ci) / mi);
        for &(mj, cj, capj) in &lines[i + 1..] {
            add(a + (cj - ci) / (mi - mj));
            add(a + (capj - ci) / mi);
            add(a + (capi - cj) / mj);
        }
    }
}

/// Exact centroid of the aggregate of [`fold_pieces`]; NaN when its area is zero. Kept out of
/// line: inlined into the engine's loop, the running sums were spilled to the stack, and the
/// store-to-load round trip per piece was a third of the defuzzification time.
#[inline(never)]
pub(crate) fn centroid_table(table: &PlTable, levels: &[[f64; 2]], s: &mut PlScratch) -> f64 {
    fold_pieces(table, levels, s, Moments::default(), Moments::add).centroid()
}

/// Area and first moment of a piecewise-linear function, accumulated piece by piece (as twice
/// the area and six times the moment: the constant factors cancel in the centroid).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Moments {
    area2: f64,
    moment6: f64,
}

impl Moments {
    /// Adds the straight piece `(x0, y0) -> (x1, y1)`.
    #[inline]
    pub(crate) fn add(self, [x0, y0, x1, y1]: Seg) -> Moments {
        let h = x1 - x0;
        Moments {
            area2: self.area2 + (y0 + y1) * h,
            moment6: self.moment6 + h * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)),
        }
    }

    /// The centroid; NaN when the area is zero.
    pub(crate) fn centroid(&self) -> f64 {
        if self.area2 > 0.0 {
            self.moment6 / (3.0 * self.area2)
        } else {
            f64::NAN
        }
    }
}

/// Exact centroid of a piecewise-linear function; NaN when its area is zero.
#[cfg(test)]
pub(crate) fn centroid_exact(segs: &[Seg]) -> f64 {
    segs.iter()
        .fold(Moments::default(), |m, &g| m.add(g))
        .centroid()
}

/// Exact bisector (the x splitting the area in halves); NaN when the area is zero.
pub(crate) fn bisector_exact(segs: &[Seg]) -> f64 {
    let area: f64 = segs
        .iter()
        .map(|s| 0.5 * (s[1] + s[3]) * (s[2] - s[0]))
        .sum();
    if area <= 0.0 {
        return f64::NAN;
    }
    let mut left = 0.5 * area;
    for &[x0, y0, x1, y1] in segs {
        let h = x1 - x0;
        let a = 0.5 * (y0 + y1) * h;
        if a >= left && a > 0.0 {
            // Solve y0 t + s t^2 / 2 = left for t in [0, h], s the slope, in the form without
            // cancellation: (-y0 + sqrt(y0^2 + 2 s left)) / s loses every digit when the
            // piece is nearly flat (s ~ 1e-16), and this one needs no special case for s = 0.
            let s = (y1 - y0) / h;
            let t = 2.0 * left / (y0 + (y0 * y0 + 2.0 * s * left).max(0.0).sqrt());
            return x0 + t.clamp(0.0, h);
        }
        left -= a;
    }
    segs.last().map_or(f64::NAN, |s| s[2])
}

/// Smallest and largest x of maximum membership of a piecewise-linear function.
pub(crate) fn maxima_exact(segs: &[Seg]) -> (f64, f64) {
    let ymax = segs.iter().fold(0.0f64, |m, s| m.max(s[1]).max(s[3]));
    if ymax <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let tol = 1e-12 * ymax;
    let (mut lo, mut hi) = (f64::NAN, f64::NAN);
    for &[x0, y0, x1, y1] in segs {
        for (x, y) in [(x0, y0), (x1, y1)] {
            if (y - ymax).abs() <= tol {
                if lo.is_nan() {
                    lo = x;
                }
                hi = x;
            }
        }
    }
    (lo, hi)
}

/// fuzzylite's numeric centroid: midpoint rule with `n` samples.
#[cfg(test)]
pub(crate) fn centroid_numeric(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let dx = (max - min) / n as f64;
    let (mut area, mut moment) = (0.0, 0.0);
    for i in 0..n {
        let x = min + (i as f64 + 0.5) * dx;
        let y = f(x);
        area += y;
        moment += x * y;
    }
    if area > 0.0 { moment / area } else { f64::NAN }
}

/// Numeric bisector: midpoint sums, the crossing of half the area interpolated in its sample.
#[cfg(test)]
pub(crate) fn bisector_numeric(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> f64 {
    let dx = (max - min) / n as f64;
    let ys: Vec<f64> = (0..n).map(|i| f(min + (i as f64 + 0.5) * dx)).collect();
    let total: f64 = ys.iter().sum();
    if total <= 0.0 {
        return f64::NAN;
    }
    let mut acc = 0.0;
    for (i, y) in ys.iter().enumerate() {
        if acc + y >= 0.5 * total && *y > 0.0 {
            return min + (i as f64 + (0.5 * total - acc) / y) * dx;
        }
        acc += y;
    }
    max
}

/// Numeric smallest and largest x of maximum membership over `n` midpoint samples.
pub(crate) fn maxima_numeric(f: impl Fn(f64) -> f64, min: f64, max: f64, n: u32) -> (f64, f64) {
    let dx = (max - min) / n as f64;
    let mut ymax = 0.0;
    let (mut lo, mut hi) = (f64::NAN, f64::NAN);
    for i in 0..n {
        let x = min + (i as f64 + 0.5) * dx;
        let y = f(x);
        if y > ymax {
            ymax = y;
            lo = x;
            hi = x;
        } else if y == ymax && ymax > 0.0 {
            hi = x;
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::term::Shape;

    fn tri(a: f64, b: f64, c: f64) -> Term {
        Term::new("t", Shape::Triangle { a, b, c })
    }

    #[test]
    fn single_clipped_triangle_has_the_hand_computed_centroid() {
        // Triangle 0-1-2 clipped at 0.5: a trapezoid 0, 0.5, 1.5, 2 of height 0.5; centroid 1.
        let t = [tri(0.0, 1.0, 2.0)];
        let mut s = PlScratch::default();
        build_segments(
            &t,
            &[PlFunc {
                term: 0,
                level: 0.5,
                product: false,
            }],
            0.0,
            4.0,
            &mut s,
        );
        assert!((centroid_exact(&s.segs) - 1.0).abs() < 1e-15);
        let area: f64 = s
            .segs
            .iter()
            .map(|g| 0.5 * (g[1] + g[3]) * (g[2] - g[0]))
            .sum();
        assert!((area - 0.75).abs() < 1e-15);
        assert!((bisector_exact(&s.segs) - 1.0).abs() < 1e-12);
        assert_eq!(maxima_exact(&s.segs), (0.5, 1.5));
    }

    #[test]
    fn right_triangle_centroid_is_a_third() {
        // Triangle 0-0-3 (right angle at 0) full height: centroid at 1, bisector 3 - 3/sqrt(2).
        let t = [tri(0.0, 0.0, 3.0)];
        let mut s = PlScratch::default();
        build_segments(
            &t,
            &[PlFunc {
                term: 0,
                level: 1.0,
                product: true,
            }],
            0.0,
            3.0,
            &mut s,
        );
        assert!((centroid_exact(&s.segs) - 1.0).abs() < 1e-14);
        let b = 3.0 - 3.0 / 2f64.sqrt();
        assert!((bisector_exact(&s.segs) - b).abs() < 1e-12);
    }

    #[test]
    fn tabulated_segments_equal_direct_ones() {
        let terms = [
            tri(0.0, 2.0, 4.0),
            tri(1.0, 3.0, 6.0),
            Term::new(
                "r",
                Shape::Trapezoid {
                    a: 3.0,
                    b: 5.0,
                    c: 6.0,
                    d: 6.0,
                },
            ),
        ];
        let table = PlTable::new(&terms, 0.0, 6.0);
        for (l0, l1, l2) in [(0.7, 0.4, 0.0), (0.2, 0.9, 0.5), (1.0, 0.0, 0.3)] {
            let levels = [[l0, 0.0], [0.0, l1], [l2, 0.0]];
            let funcs: Vec<PlFunc> = [(0, l0, false), (1, l1, true), (2, l2, false)]
                .into_iter()
                .filter(|f| f.1 > 0.0)
                .map(|(term, level, product)| PlFunc {
                    term,
                    level,
                    product,
                })
                .collect();
            let (mut a, mut b) = (PlScratch::default(), PlScratch::default());
            build_segments(&terms, &funcs, 0.0, 6.0, &mut a);
            b.segs.clear();
            let mut segs = Vec::new();
            fold_pieces(&table, &levels, &mut b, (), |(), g| segs.push(g));
            b.segs = segs;
            assert!((centroid_exact(&a.segs) - centroid_exact(&b.segs)).abs() < 1e-13);
            assert!((bisector_exact(&a.segs) - bisector_exact(&b.segs)).abs() < 1e-12);
        }
    }

    #[test]
    fn bisector_of_nearly_flat_pieces_is_not_lost_to_cancellation() {
        // A plateau of height 0.8577 split into pieces whose ends differ by one ulp: the
        // half-area point is the middle, 2.5 (the old quadratic formula gave a piece's end).
        let y = 0.8577119992185366f64;
        let up = f64::from_bits(y.to_bits() + 1);
        let segs = [[0.0, y, 2.0, up], [2.0, up, 3.0, y], [3.0, y, 5.0, y]];
        assert!(
            (bisector_exact(&segs) - 2.5).abs() < 1e-12,
            "{}",
            bisector_exact(&segs)
        );
    }

    #[test]
    fn streamed_pieces_agree_with_the_reference_envelope_on_random_systems() {
        // A fixed LCG: the same 400 systems every run.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..400 {
            let n = 2 + case % 4;
            let mut terms = Vec::new();
            let mut levels = Vec::new();
            let mut funcs = Vec::new();
            for t in 0..n {
                let mut v: Vec<f64> = (0..4).map(|_| 10.0 * next()).collect();
                v.sort_by(f64::total_cmp);
                let shape = if next() < 0.5 {
                    Shape::Triangle {
                        a: v[0],
                        b: v[1],
                        c: v[3],
                    }
                } else {
                    Shape::Trapezoid {
                        a: v[0],
                        b: v[1],
                        c: v[2],
                        d: v[3],
                    }
                };
                terms.push(Term::new("t", shape));
                let (cap, scale) = match (next() * 4.0) as u32 {
                    0 => (0.0, 0.0),
                    1 => (next(), 0.0),
                    2 => (0.0, next()),
                    _ => (next(), next()),
                };
                levels.push([cap, scale]);
                for (level, product) in [(cap, false), (scale, true)] {
                    if level > 0.0 {
                        funcs.push(PlFunc {
                            term: t,
                            level,
                            product,
                        });
                    }
                }
            }
            let table = PlTable::new(&terms, 0.0, 10.0);
            let (mut a, mut b) = (PlScratch::default(), PlScratch::default());
            build_segments(&terms, &funcs, 0.0, 10.0, &mut a);
            let mut segs = Vec::new();
            fold_pieces(&table, &levels, &mut b, (), |(), g| segs.push(g));
            let (ca, cb) = (centroid_exact(&a.segs), centroid_exact(&segs));
            let cc = centroid_table(&table, &levels, &mut b);
            assert_eq!(ca.is_nan(), cb.is_nan(), "case {case}");
            if !ca.is_nan() {
                let truth = |x: f64| {
                    terms.iter().zip(&levels).fold(0.0f64, |acc, (t, l)| {
                        let m = t.membership(x, &[]);
                        acc.max(l[0].min(m)).max(l[1] * m)
                    })
                };
                let num = centroid_numeric(truth, 0.0, 10.0, 200_000);
                assert!((ca - cb).abs() < 1e-12, "case {case}: {ca} vs {cb}");
                assert!(
                    (ca - num).abs() < 1e-6,
                    "case {case}: {ca} vs numeric {num}"
                );
                assert!((ca - cc).abs() < 1e-12, "case {case}: {ca} vs {cc}");
                let (ba, bb) = (bisector_exact(&a.segs), bisector_exact(&segs));
                let bn = bisector_numeric(truth, 0.0, 10.0, 200_000);
                assert!((ba - bb).abs() < 1e-9, "case {case}: {ba} vs {bb}");
                assert!((ba - bn).abs() < 1e-6, "case {case}: {ba} vs numeric {bn}");
                let (ma, mb) = (maxima_exact(&a.segs), maxima_exact(&segs));
                assert!(
                    (ma.0 - mb.0).abs() < 1e-9 && (ma.1 - mb.1).abs() < 1e-9,
                    "case {case}"
                );
            }
        }
    }

    #[test]
    fn overlapping_terms_envelope_matches_numeric() {
        let (a, b) = (tri(0.0, 2.0, 4.0), tri(1.0, 3.0, 6.0));
        let terms = [a.clone(), b.clone()];
        let funcs = [
            PlFunc {
                term: 0,
                level: 0.7,
                product: false,
            },
            PlFunc {
                term: 1,
                level: 0.4,
                product: true,
            },
        ];
        let mut s = PlScratch::default();
        build_segments(&terms, &funcs, 0.0, 6.0, &mut s);
        let f = |x: f64| (a.membership(x, &[]).min(0.7)).max(0.4 * b.membership(x, &[]));
        let exact = centroid_exact(&s.segs);
        let numeric = centroid_numeric(f, 0.0, 6.0, 200_000);
        assert!((exact - numeric).abs() < 1e-9 * 6.0, "{exact} vs {numeric}");
        let bex = bisector_exact(&s.segs);
        let bnum = bisector_numeric(f, 0.0, 6.0, 200_000);
        assert!((bex - bnum).abs() < 1e-7, "{bex} vs {bnum}");
    }
}

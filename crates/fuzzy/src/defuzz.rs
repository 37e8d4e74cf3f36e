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
    local: Vec<f64>,
    lines: Vec<(f64, f64)>,
    raw: Vec<(f64, f64, f64, bool)>,
    active: Vec<usize>,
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
/// `xs` are all the terms' breakpoints in the output range, and `lines[k][t]` is term `t`'s
/// line `(slope, value at xs[k])` on `(xs[k], xs[k+1])`.
#[derive(Debug, Clone)]
pub(crate) struct PlTable {
    xs: Vec<f64>,
    lines: Vec<Vec<(f64, f64)>>,
    /// Per term, the intervals where it is not zero: `span[t] = (first, last)` inclusive.
    span: Vec<(usize, usize)>,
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
        let lines: Vec<Vec<(f64, f64)>> = xs
            .windows(2)
            .map(|w| terms.iter().map(|t| term_line(t, w[0], w[1])).collect())
            .collect();
        let span = (0..terms.len())
            .map(|t| {
                let nz: Vec<usize> = (0..lines.len())
                    .filter(|&k| lines[k][t] != (0.0, 0.0))
                    .collect();
                match (nz.first(), nz.last()) {
                    (Some(&a), Some(&b)) => (a, b),
                    _ => (1, 0),
                }
            })
            .collect();
        PlTable { xs, lines, span }
    }
}

/// [`build_segments`] over a precomputed table; `levels[t]` = (min-implication level,
/// product-implication level) of term `t`, zero when not activated.
pub(crate) fn build_segments_table(table: &PlTable, levels: &[[f64; 2]], s: &mut PlScratch) {
    s.segs.clear();
    // Only the activated terms, and only over the intervals where they are not zero.
    s.active.clear();
    let (mut lo, mut hi) = (usize::MAX, 0);
    for (t, l) in levels.iter().enumerate() {
        if (l[0] > 0.0 || l[1] > 0.0) && table.span[t].0 <= table.span[t].1 {
            s.active.push(t);
            lo = lo.min(table.span[t].0);
            hi = hi.max(table.span[t].1);
        }
    }
    if s.active.is_empty() {
        return;
    }
    for k in lo..=hi {
        let (a, b) = (table.xs[k], table.xs[k + 1]);
        s.local.clear();
        s.local.push(a);
        s.local.push(b);
        s.raw.clear();
        for &t in &s.active {
            if k < table.span[t].0 || k > table.span[t].1 {
                continue;
            }
            let (m, c) = table.lines[k][t];
            if m == 0.0 && c == 0.0 {
                continue;
            }
            let l = levels[t];
            for (level, product) in [(l[0], false), (l[1], true)] {
                if level <= 0.0 {
                    continue;
                }
                s.raw.push((m, c, level, product));
                if !product && m != 0.0 {
                    let x = a + (level - c) / m;
                    if x > a && x < b {
                        s.local.push(x);
                    }
                }
            }
        }
        if s.raw.is_empty() {
            continue;
        }
        envelope(a, s);
    }
}

/// Exact centroid of a piecewise-linear function; NaN when its area is zero.
pub(crate) fn centroid_exact(segs: &[Seg]) -> f64 {
    let (mut area, mut moment) = (0.0, 0.0);
    for &[x0, y0, x1, y1] in segs {
        let h = x1 - x0;
        area += 0.5 * (y0 + y1) * h;
        moment += h * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0;
    }
    if area > 0.0 { moment / area } else { f64::NAN }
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
            // Solve y0 t + s t^2 / 2 = left for t in [0, h], s the slope.
            let s = (y1 - y0) / h;
            let t = if s.abs() < 1e-300 {
                left / y0
            } else {
                (-y0 + (y0 * y0 + 2.0 * s * left).max(0.0).sqrt()) / s
            };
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
            build_segments_table(&table, &levels, &mut b);
            assert!((centroid_exact(&a.segs) - centroid_exact(&b.segs)).abs() < 1e-13);
            assert!((bisector_exact(&a.segs) - bisector_exact(&b.segs)).abs() < 1e-12);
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

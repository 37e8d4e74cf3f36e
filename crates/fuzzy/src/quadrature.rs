//! Resolution-free integrals of aggregates that are not piecewise linear (Gaussian, bell,
//! sigmoid terms; probabilistic or Einstein aggregation; hedges): adaptive Gauss-Kronrod
//! (7-point Gauss inside 15-point Kronrod) between the terms' characteristic points, each
//! piece halved until its two estimates agree to a relative 1e-12 of the whole integral. The
//! kinks where an activation level clips a term are split at where they are known in closed
//! form ([`crossings`]) and found by the subdivision otherwise.

use crate::sampled;
use crate::term::{Shape, Term};

/// Kronrod abscissae on [-1, 1] (the positive half; index 1, 3, 5 are also Gauss nodes) and
/// weights, from the standard G7-K15 table.
const XK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights for the nodes XK[1], XK[3], XK[5], XK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Relative tolerance of every integral, against the whole.
pub const REL_TOL: f64 = 1e-12;

/// One GK15 step on [a, b] for the area and the first moment: (area, moment, error). The
/// error is QUADPACK's estimate: |K15 - G7| scaled by the integrand's variation, which is far
/// closer to the Kronrod sum's true error than |K15 - G7| itself.
fn gk15(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut ys = [0.0f64; 15];
    let mut xs = [0.0f64; 15];
    xs[7] = c;
    ys[7] = f(c);
    for i in 0..7 {
        let dx = h * XK[i];
        xs[i] = c - dx;
        xs[14 - i] = c + dx;
        ys[i] = f(xs[i]);
        ys[14 - i] = f(xs[14 - i]);
    }
    let w = |i: usize| WK[i.min(14 - i)];
    let (mut k_area, mut k_mom, mut g_area, mut g_mom) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..15 {
        k_area += w(i) * ys[i];
        k_mom += w(i) * ys[i] * xs[i];
        let j = i.min(14 - i);
        if j % 2 == 1 || j == 7 {
            let wg = WG[j / 2];
            g_area += wg * ys[i];
            g_mom += wg * ys[i] * xs[i];
        }
    }
    let mean = 0.5 * k_area;
    let resasc: f64 = (0..15).map(|i| w(i) * (ys[i] - mean).abs()).sum::<f64>() * h;
    let scale = |raw: f64| {
        if resasc > 0.0 && raw > 0.0 {
            resasc * (200.0 * raw / resasc).powf(1.5).min(1.0)
        } else {
            raw
        }
    };
    let (area, mom) = (k_area * h, k_mom * h);
    let e_area = scale(((k_area - g_area) * h).abs());
    let e_mom = ((k_mom - g_mom) * h).abs() / c.abs().max(h).max(1.0);
    let err = e_area.max(scale(e_mom));
    (area, mom, err)
}

/// Where a term's membership crosses `level` (the kinks of `min(level, membership)`), for the
/// shapes whose inverse has a closed form; other shapes leave their kinks to the subdivision.
pub(crate) fn crossings(t: &Term, level: f64, out: &mut Vec<f64>) {
    if t.height.is_nan() || t.height <= 0.0 {
        return;
    }
    let u = level / t.height;
    if u.is_nan() || u <= 0.0 || u >= 1.0 {
        return;
    }
    let l = (-2.0 * u.ln()).sqrt();
    match t.shape {
        Shape::Triangle { a, b, c } => out.extend([a + u * (b - a), c - u * (c - b)]),
        Shape::Trapezoid { a, b, c, d } => out.extend([a + u * (b - a), d - u * (d - c)]),
        Shape::Gaussian { mean, sd } => out.extend([mean - sd.abs() * l, mean + sd.abs() * l]),
        Shape::GaussianProduct {
            mean_a,
            sd_a,
            mean_b,
            sd_b,
        } => out.extend([mean_a - sd_a.abs() * l, mean_b + sd_b.abs() * l]),
        Shape::Bell {
            center,
            width,
            slope,
        } if slope != 0.0 => {
            let d = width.abs() * (1.0 / u - 1.0).powf(1.0 / (2.0 * slope));
            out.extend([center - d, center + d]);
        }
        Shape::Cosine { center, width } => {
            let d = width / std::f64::consts::TAU * (2.0 * u - 1.0).acos();
            out.extend([center - d, center + d]);
        }
        Shape::Spike { center, width } => {
            let d = width.abs() / 10.0 * (-u.ln());
            out.extend([center - d, center + d]);
        }
        Shape::PiShape {
            bottom_left,
            top_left,
            top_right,
            bottom_right,
        } => {
            let s = Shape::SShape {
                start: bottom_left,
                end: top_left,
            };
            let z = Shape::ZShape {
                start: top_right,
                end: bottom_right,
            };
            out.extend(sampled::tsukamoto(&s, u));
            out.extend(sampled::tsukamoto(&z, u));
        }
        ref s => out.extend(sampled::tsukamoto(s, u)),
    }
}

/// A converged piece: `[a, b]`, its area and first moment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Piece {
    pub a: f64,
    pub b: f64,
    pub area: f64,
    pub moment: f64,
}

/// Integrates `f` over `[min, max]`, starting from the pieces between `splits` (sorted or not;
/// those outside the range are ignored). Returns the converged pieces in order.
pub(crate) fn integrate(f: impl Fn(f64) -> f64, min: f64, max: f64, splits: &[f64]) -> Vec<Piece> {
    let mut pts: Vec<f64> = splits
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > min && *x < max)
        .collect();
    // Quarter cuts as well, so that a feature away from every parameter is not missed.
    pts.extend((1..4).map(|k| min + (max - min) * f64::from(k) / 4.0));
    pts.push(min);
    pts.push(max);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    let mut todo: Vec<(f64, f64, f64, f64, f64)> = pts
        .windows(2)
        .map(|w| {
            let (ar, mo, er) = gk15(&f, w[0], w[1]);
            (w[0], w[1], ar, mo, er)
        })
        .collect();
    let mut done: Vec<Piece> = Vec::new();
    // The tolerance is against the whole integral, re-estimated as pieces converge.
    for _round in 0..60 {
        let total: f64 = done.iter().map(|p| p.area.abs()).sum::<f64>()
            + todo.iter().map(|t| t.2.abs()).sum::<f64>();
        let tol = REL_TOL * total.max(f64::MIN_POSITIVE);
        let mut next = Vec::new();
        for (a, b, area, moment, err) in todo {
            // A piece is done when its error is small, or when it can no longer be halved.
            if err <= tol * (b - a) / (max - min) || b - a <= (max - min) * 1e-14 {
                done.push(Piece { a, b, area, moment });
            } else {
                let m = 0.5 * (a + b);
                for (l, r) in [(a, m), (m, b)] {
                    let (ar, mo, er) = gk15(&f, l, r);
                    next.push((l, r, ar, mo, er));
                }
            }
        }
        todo = next;
        if todo.is_empty() {
            break;
        }
    }
    done.extend(
        todo.into_iter()
            .map(|(a, b, area, moment, _)| Piece { a, b, area, moment }),
    );
    done.sort_by(|p, q| p.a.total_cmp(&q.a));
    done
}

/// Centre of area (NaN without area).
pub(crate) fn centroid(f: impl Fn(f64) -> f64, min: f64, max: f64, splits: &[f64]) -> f64 {
    let pieces = integrate(f, min, max, splits);
    let area: f64 = pieces.iter().map(|p| p.area).sum();
    let moment: f64 = pieces.iter().map(|p| p.moment).sum();
    if area > 0.0 { moment / area } else { f64::NAN }
}

/// The point splitting the area in halves (NaN without area): the piece where the running
/// area crosses half, then bisection inside it on integrals of the same tolerance.
pub(crate) fn bisector(f: impl Fn(f64) -> f64, min: f64, max: f64, splits: &[f64]) -> f64 {
    let pieces = integrate(&f, min, max, splits);
    let total: f64 = pieces.iter().map(|p| p.area).sum();
    if total <= 0.0 {
        return f64::NAN;
    }
    let half = 0.5 * total;
    let mut acc = 0.0;
    for p in &pieces {
        if acc + p.area >= half {
            let (mut lo, mut hi) = (p.a, p.b);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let left: f64 = integrate(&f, p.a, mid, &[]).iter().map(|q| q.area).sum();
                if acc + left < half {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return 0.5 * (lo + hi);
        }
        acc += p.area;
    }
    max
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrals_by_hand_to_the_tolerance() {
        // A Gaussian's centre of area on a symmetric range is its mean; its area is sd*sqrt(2pi)
        // up to the tails.
        let g = |x: f64| (-(x - 1.0f64).powi(2) / 2.0).exp();
        assert!((centroid(g, -9.0, 11.0, &[1.0]) - 1.0).abs() < 1e-12);
        let area: f64 = integrate(g, -30.0, 32.0, &[1.0])
            .iter()
            .map(|p| p.area)
            .sum();
        assert!(
            (area / (2.0 * std::f64::consts::PI).sqrt() - 1.0).abs() < 1e-12,
            "{area}"
        );
        // A clipped Gaussian (a kink nobody told the integrator about): min(g, 0.5) over
        // [-9, 11], checked against the closed form with erf-free pieces: the plateau has
        // width 2 sqrt(2 ln 2) and the tails are the Gaussian outside it.
        let c = |x: f64| g(x).min(0.5);
        let w = (2.0 * 2f64.ln()).sqrt();
        let tails: f64 = integrate(g, -30.0, 1.0 - w, &[])
            .iter()
            .map(|p| p.area)
            .sum::<f64>()
            * 2.0;
        let want = tails + 0.5 * 2.0 * w;
        let got: f64 = integrate(c, -30.0, 32.0, &[1.0])
            .iter()
            .map(|p| p.area)
            .sum();
        assert!((got / want - 1.0).abs() < 1e-11, "{got} {want}");
        // The bisector of x on [0, 1] is 1/sqrt(2).
        assert!((bisector(|x| x, 0.0, 1.0, &[]) - 0.5f64.sqrt()).abs() < 1e-12);
        assert!(centroid(|_| 0.0, 0.0, 1.0, &[]).is_nan());
    }
}

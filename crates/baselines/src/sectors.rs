//! Polar sectors of the histogram planners (VFH+, TangentBug): a cell's angular span is a run
//! of sector numbers `k0..=k1` that may pass either end of the circle.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};
use std::ops::Range;

use fuzzypilot_sim::math::{Vec2, ceil, floor};

/// The sector of number `k` on a circle of `n` sectors: `k.rem_euclid(n)`, without the
/// integer division for the numbers a span can take (`-n..2n`), which the planners compute
/// for every cell and sector of every step.
#[inline]
pub(crate) fn sector(k: i64, n: usize) -> usize {
    let m = n as i64;
    if (0..m).contains(&k) {
        k as usize
    } else if (-m..0).contains(&k) {
        (k + m) as usize
    } else if (m..2 * m).contains(&k) {
        (k - m) as usize
    } else {
        k.rem_euclid(m) as usize
    }
}

/// The sectors `sector(k, n)` of `k0..=k1`, in that order (none when `k1 < k0`), as runs of
/// consecutive sectors: one, or two where the span passes sector `n - 1`. The planners visit
/// a dozen sectors for every cell of every step; a range of `i64` with a remainder and a
/// bounds check per sector was a third of TangentBug's work, and a run is a plain slice.
#[inline]
pub(crate) fn runs(k0: i64, k1: i64, n: usize) -> Runs {
    if k1 < k0 {
        return Runs { i: 0, n, left: 0 };
    }
    Runs {
        i: sector(k0, n),
        n,
        left: k1.abs_diff(k0).saturating_add(1),
    }
}

/// The iterator of [`runs`].
#[derive(Debug, Clone)]
pub(crate) struct Runs {
    i: usize,
    n: usize,
    left: u64,
}

impl Iterator for Runs {
    type Item = Range<usize>;

    #[inline]
    fn next(&mut self) -> Option<Range<usize>> {
        if self.left == 0 {
            return None;
        }
        let len = self.left.min((self.n - self.i) as u64) as usize;
        let run = self.i..self.i + len;
        self.left -= len as u64;
        self.i = 0;
        Some(run)
    }
}

/// The rays of a scan that a cell could still shorten, a bit each. TangentBug visits cells
/// nearest first, so the least range a cell can give a ray, `d − radius`, never falls: a ray
/// already that short is closed for the rest of the scan, and skipping it changes nothing.
/// About 85 % of the scan's visits were to such rays (by a profile's line counts).
#[derive(Debug, Clone, Default)]
pub(crate) struct OpenRays {
    words: Vec<u64>,
}

impl OpenRays {
    /// Rays `0..n` all open.
    pub(crate) fn reset(&mut self, n: usize) {
        self.words.clear();
        self.words.resize(n / 64, u64::MAX);
        if !n.is_multiple_of(64) {
            self.words.push((1u64 << (n % 64)) - 1);
        }
    }

    /// Calls `f(k)` for every open ray `k` of `run`, in order, and closes those for which it
    /// returns true.
    #[inline]
    pub(crate) fn visit(&mut self, run: Range<usize>, mut f: impl FnMut(usize) -> bool) {
        for (w, mask) in word_masks(run) {
            for b in set_bits(self.words[w] & mask) {
                if f(w * 64 + b) {
                    self.words[w] &= !(1u64 << b);
                }
            }
        }
    }
}

/// The words that `run` covers, each with the mask of its bits inside `run`, in order.
#[inline(always)]
fn word_masks(run: Range<usize>) -> impl Iterator<Item = (usize, u64)> {
    let mut k = run.start;
    std::iter::from_fn(move || {
        (k < run.end).then(|| {
            let w = k / 64;
            let end = run.end.min((w + 1) * 64);
            let mask = span_mask(k % 64, end - w * 64);
            k = end;
            (w, mask)
        })
    })
}

/// The set bits of `word`, lowest first.
#[inline(always)]
fn set_bits(mut word: u64) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (word != 0).then(|| {
            let b = word.trailing_zeros() as usize;
            word &= word - 1;
            b
        })
    })
}

/// The bits `lo..hi` of a word (`lo < hi <= 64`).
#[inline(always)]
fn span_mask(lo: usize, hi: usize) -> u64 {
    let upper = if hi == 64 { u64::MAX } else { (1u64 << hi) - 1 };
    upper & !((1u64 << lo) - 1)
}

/// A circle of `n` sectors, each `alpha = 2π / n` wide.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Circle {
    alpha: f64,
    per_radian: f64,
    /// How near an integer the series' quotient may fall and still decide (see
    /// [`Circle::span_near`]).
    margin: f64,
}

impl Circle {
    pub(crate) fn of(n: usize) -> Circle {
        let alpha = TAU / n as f64;
        let per_radian = 1.0 / alpha;
        // Each angle is within ATAN_ERROR of libm's (libm is within an ulp of the truth, and
        // `radius / d` rounded moves its γ by under 1e-13 away from the rim). libm's
        // subtraction and division, and the multiplication here, add a few ulps of the
        // quotients, which are under n in size (|β| <= π, γ <= π/2).
        let margin = (2.0 * ATAN_ERROR + 1e-12) * per_radian + 1e-12 * (1.0 + 2.0 * n as f64);
        Circle {
            alpha,
            per_radian,
            margin,
        }
    }

    /// The sector numbers `k0..=k1` that a disc of `radius` at `v` from the vehicle
    /// (`d = |v|`) spans: `k0 = ceil((β − γ) / α)`, `k1 = floor((β + γ) / α)` with
    /// `β = atan2(v.y, v.x)` and `γ = asin(radius / d)` (π/2 when the vehicle is within the
    /// disc), exactly as libm's `atan2` and `asin` give them.
    ///
    /// libm's two calls were 14 % of the local planners' instructions, and only these
    /// integers are kept. So the two angles are first taken from a series whose error is
    /// bounded (see [`atan2_near`]); where neither quotient lies within the error's reach of
    /// an integer the integers are the same, and otherwise (56 of 3.3 M spans in a profiled
    /// run) libm decides.
    #[inline]
    pub(crate) fn span(self, v: Vec2, d: f64, radius: f64) -> (i64, i64) {
        self.span_near(v, d, radius)
            .unwrap_or_else(|| self.span_libm(v, d, radius))
    }

    /// [`Circle::span`] from the series' angles, or None where libm must decide.
    #[inline(always)]
    fn span_near(self, v: Vec2, d: f64, radius: f64) -> Option<(i64, i64)> {
        // Near the disc's rim `asin` is steep, and the rounding of `radius / d` alone could
        // move libm's γ by more than the margin below allows: libm decides there.
        if d > radius && d <= radius * (1.0 + 1e-6) {
            return None;
        }
        let gamma = if d > radius {
            // asin(r / d) = atan2(r, √(d² − r²)); (d − r)(d + r) keeps the root within 2 ulp.
            atan2_near(radius, ((d - radius) * (d + radius)).sqrt())
        } else {
            FRAC_PI_2
        };
        self.span_of(v, gamma, self.margin)
    }

    /// [`Circle::span`] for a disc of `half.radius`, its γ from the table where `d` lies
    /// in it (within the table's error of libm's, which the wider margin covers).
    #[inline]
    pub(crate) fn span_tabled(self, half: &HalfAngles, v: Vec2, d: f64) -> (i64, i64) {
        match half.gamma(d) {
            Some((gamma, error)) => self
                .span_of(v, gamma, self.margin + error * self.per_radian)
                .unwrap_or_else(|| self.span_libm(v, d, half.radius)),
            None => self.span(v, d, half.radius),
        }
    }

    /// The span of `β ± gamma` with `β` from the series, or None where a quotient lies
    /// within `margin` of an integer (libm must decide).
    #[inline(always)]
    fn span_of(self, v: Vec2, gamma: f64, margin: f64) -> Option<(i64, i64)> {
        let beta = atan2_near(v.y, v.x);
        let (lo, hi) = (
            (beta - gamma) * self.per_radian,
            (beta + gamma) * self.per_radian,
        );
        // The quotients are small (under n), so truncation and one comparison give floors.
        let floor_of = |q: f64| {
            let t = q as i64;
            t - i64::from(t as f64 > q)
        };
        let (flo, fhi) = (floor_of(lo), floor_of(hi));
        // Not within the margin of an integer (NaN fails): libm's quotients have the same
        // floors, and `lo`'s ceiling is its floor + 1.
        let clear = |q: f64, f: i64| {
            let frac = q - f as f64;
            frac > margin && frac < 1.0 - margin
        };
        (clear(lo, flo) && clear(hi, fhi)).then_some((flo + 1, fhi))
    }

    /// [`Circle::span`] by libm's `atan2` and `asin`: the reference its series must equal.
    #[inline(never)]
    pub(crate) fn span_libm(self, v: Vec2, d: f64, radius: f64) -> (i64, i64) {
        let beta = v.y.atan2(v.x);
        let gamma = if d > radius {
            (radius / d).asin()
        } else {
            FRAC_PI_2
        };
        (
            ceil((beta - gamma) / self.alpha) as i64,
            floor((beta + gamma) / self.alpha) as i64,
        )
    }
}

/// The half-angle `γ(d) = asin(radius / d)` of a disc of `radius` seen from `d`, tabulated
/// at 512 intervals of `[1.5 radius, d_max]` and read by linear interpolation: a load and a
/// multiply where the series took a root and a division on its chain, for every cell of
/// every step of VFH+ and TangentBug. `γ` is convex there, so the interpolation errs by at
/// most `h² γ''/8` on an interval of width `h`, and `γ''` falls with `d`: each interval's
/// bound is taken at its left end, with room for the roundings.
#[derive(Debug, Clone)]
pub(crate) struct HalfAngles {
    radius: f64,
    d_max: f64,
    lo: f64,
    hi: f64,
    per_interval: f64,
    /// Per interval: γ at its left end, its rise to the right end, and the interval's
    /// bound on `|gamma(d) − libm's asin(radius / d)|`.
    table: Vec<[f64; 3]>,
}

impl HalfAngles {
    const INTERVALS: usize = 512;

    /// The table for discs of `radius` seen from up to `d_max` (empty when `d_max` is not
    /// beyond its start).
    pub(crate) fn new(radius: f64, d_max: f64) -> HalfAngles {
        let (lo, hi) = (1.5 * radius, d_max);
        let n = Self::INTERVALS;
        let h = (hi - lo) / n as f64;
        let gamma = |d: f64| (radius / d).asin();
        // γ'' = r (2d² − r²) / (d² (d² − r²)^(3/2)).
        let second = |d: f64| {
            let (d2, r2) = (d * d, radius * radius);
            radius * (2.0 * d2 - r2) / (d2 * (d2 - r2).powf(1.5))
        };
        let usable = radius > 0.0 && h > 0.0 && h.is_finite();
        // γ at every knot once; each interval takes its two ends.
        let knots: Vec<(f64, f64)> = (0..if usable { n + 1 } else { 0 })
            .map(|i| {
                let d = lo + i as f64 * h;
                (d, gamma(d))
            })
            .collect();
        let table = knots
            .windows(2)
            .map(|w| {
                let ((a, ga), (_, gb)) = (w[0], w[1]);
                // 1 % and 1e-14 of room: libm's asin (an ulp), the rounding of radius / d,
                // of the interpolation and of its place in the table are each under 1e-15.
                let error = h * h / 8.0 * second(a) * 1.01 + 1e-14;
                [ga, gb - ga, error]
            })
            .collect();
        HalfAngles {
            radius,
            d_max,
            lo,
            hi,
            per_interval: 1.0 / h,
            table,
        }
    }

    /// The table of `radius` and `d_max` kept in `slot`, made there first if the slot is
    /// empty or holds another's (a planner learns r_s only from its first observation).
    pub(crate) fn cached(slot: &mut Option<HalfAngles>, radius: f64, d_max: f64) -> &HalfAngles {
        if slot
            .as_ref()
            .is_some_and(|h| (h.radius, h.d_max) != (radius, d_max))
        {
            *slot = None;
        }
        slot.get_or_insert_with(|| HalfAngles::new(radius, d_max))
    }

    /// `γ(d)` and its bound of error, where `d` lies in the table.
    #[inline(always)]
    pub(crate) fn gamma(&self, d: f64) -> Option<(f64, f64)> {
        if !(d >= self.lo && d < self.hi) {
            return None;
        }
        let x = (d - self.lo) * self.per_interval;
        let i = (x as usize).min(self.table.len().checked_sub(1)?);
        let [g, rise, error] = self.table[i];
        Some((g + (x - i as f64) * rise, error))
    }
}

/// A bound on `|atan2_near(y, x) − atan2(y, x)|`: five times the series' own bound (1.8e-8,
/// below), which leaves room for the rounding of its arithmetic (a few ulps of π).
pub(crate) const ATAN_ERROR: f64 = 1e-7;

/// `atan2(y, x)` within [`ATAN_ERROR`], with libm's signs (the sign bit of `y`, zero
/// included, gives the half plane, that of `x` the side); NaN for two zeros, two infinities
/// or a NaN. One division: the octant's reduction puts the series' argument within
/// `tan(π/8)` of zero, by `atan t = π/4 + atan((t − 1)/(t + 1))` between `tan(π/8)` and its
/// inverse and `atan t = π/2 − atan(1/t)` above. The series `u − u³/3 + u⁵/5 − …` alternates
/// with falling terms, so stopping after `−u¹⁵/15` errs by less than the next term,
/// `tan(π/8)¹⁷ / 17 < 1.8e-8`. Its eight terms are summed by Estrin's scheme: a short chain,
/// since libm's call pipelines well and a long one was slower than libm.
#[inline(always)]
pub(crate) fn atan2_near(y: f64, x: f64) -> f64 {
    const TAN_PI_8: f64 = 0.414_213_562_373_095;
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den, base) = if ay <= TAN_PI_8 * ax {
        (ay, ax, 0.0)
    } else if ax <= TAN_PI_8 * ay {
        (-ax, ay, FRAC_PI_2)
    } else {
        (ay - ax, ay + ax, FRAC_PI_4)
    };
    let u = num / den;
    let z = u * u;
    let z2 = z * z;
    let z4 = z2 * z2;
    let p01 = 1.0 - z * (1.0 / 3.0);
    let p23 = 1.0 / 5.0 - z * (1.0 / 7.0);
    let p45 = 1.0 / 9.0 - z * (1.0 / 11.0);
    let p67 = 1.0 / 13.0 - z * (1.0 / 15.0);
    let p = (p01 + z2 * p23) + z4 * (p45 + z2 * p67);
    let mut a = base + u * p;
    if x.is_sign_negative() {
        a = PI - a;
    }
    if y.is_sign_negative() { -a } else { a }
}

#[cfg(test)]
mod tests {
    use super::{Circle, HalfAngles, atan2_near, runs, sector};
    use fuzzypilot_sim::math::Vec2;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::{PI, TAU};

    #[test]
    fn the_series_stays_within_its_bound_of_libm() {
        // The series' bound is 1.8e-8, rounding adds ulps: ATAN_ERROR (1e-7) has room.
        let mut worst = 0.0f64;
        let mut check = |t: f64| {
            let e = (atan2_near(t, 1.0) - t.atan()).abs();
            worst = worst.max(e);
        };
        for k in 0..=2_000_000 {
            check(k as f64 / 1_000_000.0); // [0, 2]: all three octant reductions
        }
        for e in -300..300 {
            check(10f64.powf(e as f64 / 10.0));
        }
        // The reductions' seams, where the series' argument is largest.
        let c = (PI / 8.0).tan();
        for t in [
            c,
            c * (1.0 - 1e-15),
            c * (1.0 + 1e-15),
            1.0 / c,
            1.0 / c * (1.0 + 1e-15),
        ] {
            check(t);
        }
        assert!(worst < 2e-8, "worst {worst:e}");
    }

    #[test]
    fn atan2_near_keeps_libms_quadrants_and_signed_zeros() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200_000 {
            let th: f64 = rng.random_range(-PI..PI);
            let r: f64 = 10f64.powf(rng.random_range(-3.0..3.0));
            let (y, x) = (r * th.sin(), r * th.cos());
            let e = (atan2_near(y, x) - y.atan2(x)).abs();
            assert!(e < 2e-8, "atan2({y}, {x}) off by {e:e}");
        }
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (1.0, -0.0),
            (-1.0, 0.0),
            (-1.0, -0.0),
            (2.0, 2.0),
            (-2.0, -2.0),
        ] {
            assert_eq!(atan2_near(y, x), y.atan2(x), "atan2({y}, {x})");
        }
        for (y, x) in [
            (1.0, f64::INFINITY),
            (-1.0, f64::NEG_INFINITY),
            (f64::INFINITY, 2.0),
        ] {
            assert!(
                (atan2_near(y, x) - y.atan2(x)).abs() < 1e-15,
                "atan2({y}, {x})"
            );
        }
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, -0.0),
            (f64::INFINITY, f64::INFINITY),
            (f64::NAN, 1.0),
        ] {
            assert!(atan2_near(y, x).is_nan(), "atan2({y}, {x})");
        }
    }

    /// Spans of discs drawn at random and of discs whose tangents fall on a sector's edge
    /// (within 1e-15 to 1e-7 radians of it, both sides), against libm's: by the series and
    /// by the tabulated half-angles.
    #[test]
    fn a_span_is_libms_at_random_and_on_sector_edges() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut fast, mut tabled, mut all) = (0u32, 0u32, 0u32);
        let radii = [0.2, 0.7, 3.1, 7.9, 12.5];
        let tables: Vec<HalfAngles> = radii.iter().map(|&r| HalfAngles::new(r, 60.0)).collect();
        for n in [36usize, 72, 90, 180, 360] {
            let alpha = TAU / n as f64;
            let circle = Circle::of(n);
            for i in 0..40_000 {
                let which = rng.random_range(0..radii.len());
                let (radius, half) = (radii[which], &tables[which]);
                let d: f64 = match i % 4 {
                    0 => rng.random_range(0.0..radius),
                    1 => radius * (1.0 + 10f64.powf(rng.random_range(-12.0..-3.0))),
                    _ => rng.random_range(radius..60.0),
                };
                let th: f64 = if i % 2 == 0 {
                    rng.random_range(-PI..PI)
                } else {
                    // A tangent (or, within the disc, the bearing ± π/2) on an edge k α.
                    let gamma = if d > radius {
                        (radius / d).asin()
                    } else {
                        PI / 2.0
                    };
                    let k = rng.random_range(-(n as i64)..n as i64) as f64;
                    let off = 10f64.powf(rng.random_range(-15.0..-7.0))
                        * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    let side = if rng.random_bool(0.5) { gamma } else { -gamma };
                    k * alpha + side + off
                };
                let v = Vec2::new(d * th.cos(), d * th.sin());
                let d = v.norm();
                let want = circle.span_libm(v, d, radius);
                let msg = format!("v {v:?}, r {radius}, n {n}");
                assert_eq!(circle.span(v, d, radius), want, "{msg}");
                assert_eq!(circle.span_tabled(half, v, d), want, "tabled: {msg}");
                let near = circle.span_near(v, d, radius);
                if let Some(got) = near {
                    assert_eq!(got, want);
                }
                let from_table = half
                    .gamma(d)
                    .and_then(|(g, e)| circle.span_of(v, g, circle.margin + e * circle.per_radian));
                if let Some(got) = from_table {
                    assert_eq!(got, want, "tabled: {msg}");
                }
                // A disc drawn at random, off its rim.
                if i % 2 == 0 && i % 4 != 1 {
                    fast += u32::from(near.is_some());
                    tabled += u32::from(from_table.is_some() || half.gamma(d).is_none());
                    all += 1;
                }
            }
        }
        // Discs at random, off their rim, nearly always take the series or the table.
        assert!(fast as f64 > 0.999 * all as f64, "{fast} of {all}");
        assert!(tabled as f64 > 0.998 * all as f64, "{tabled} of {all}");
    }

    /// The tabulated half-angles stay within their intervals' stated errors of libm's
    /// `asin(r / d)`, at random, at the knots and just beside them, for radii and ranges from
    /// a decimetre to the study's; and those errors are small enough to pay (the default
    /// planners' are under 1e-5 rad, and under 2e-6 beyond 30 m).
    #[test]
    fn half_angles_stay_within_their_bound_of_libm() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (radius, d_max) in [
            (0.1, 5.0),
            (2.0, 50.0),
            (12.5, 50.0),
            (12.5, 62.5),
            (30.0, 400.0),
        ] {
            let t = HalfAngles::new(radius, d_max);
            let mut worst = 0.0f64;
            let mut check = |d: f64| {
                if let Some((g, e)) = t.gamma(d) {
                    let off = (g - (radius / d).asin()).abs();
                    assert!(off <= e, "r {radius}, d_max {d_max}, d {d}: {off} > {e}");
                    worst = worst.max(off / e);
                } else {
                    assert!(!(d >= 1.5 * radius && d < d_max), "{d} is in the table");
                }
            };
            let h = (d_max - 1.5 * radius) / HalfAngles::INTERVALS as f64;
            for i in 0..=HalfAngles::INTERVALS {
                let knot = 1.5 * radius + i as f64 * h;
                for x in [knot, knot + 0.5 * h, knot.next_up(), knot.next_down()] {
                    check(x);
                }
            }
            for _ in 0..200_000 {
                check(rng.random_range(radius..d_max * 1.1));
            }
            // The bounds are not slack by orders of magnitude either.
            assert!(
                worst > 0.2,
                "r {radius}, d_max {d_max}: at most {worst} of the bound"
            );
        }
        let t = HalfAngles::new(12.5, 62.5);
        assert!(t.gamma(18.75).unwrap().1 < 1e-5 && t.gamma(30.0).unwrap().1 < 2e-6);
        // No table where the range ends before it would start.
        assert_eq!(HalfAngles::new(12.5, 10.0).gamma(15.0), None);
    }

    #[test]
    fn open_rays_visit_and_close_as_a_list_of_flags_does() {
        use super::OpenRays;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        for n in [8usize, 63, 64, 65, 72, 128, 360, 361] {
            let mut open = OpenRays::default();
            open.reset(n);
            let mut flags = vec![true; n];
            for _ in 0..400 {
                let a = rng.random_range(0..n);
                let b = rng.random_range(a..=n);
                let close: Vec<bool> = (0..n).map(|_| rng.random_bool(0.3)).collect();
                let want: Vec<usize> = (a..b).filter(|&k| flags[k]).collect();
                let mut got = Vec::new();
                open.visit(a..b, |k| {
                    got.push(k);
                    close[k]
                });
                assert_eq!(got, want, "n {n}, {a}..{b}");
                for &k in &want {
                    flags[k] &= !close[k];
                }
            }
            let mut left = Vec::new();
            open.visit(0..n, |k| {
                left.push(k);
                false
            });
            assert_eq!(left, (0..n).filter(|&k| flags[k]).collect::<Vec<_>>());
        }
    }

    fn flat(k0: i64, k1: i64, n: usize) -> Vec<usize> {
        runs(k0, k1, n).flatten().collect()
    }

    #[test]
    fn runs_visit_the_sectors_of_their_numbers_in_order() {
        for n in [1usize, 2, 5, 72, 180] {
            let m = n as i64;
            for k0 in -2 * m..2 * m {
                for k1 in k0 - 2..k0 + m + 3 {
                    let want: Vec<usize> = (k0..=k1).map(|k| sector(k, n)).collect();
                    assert_eq!(flat(k0, k1, n), want, "{k0}..={k1}, n {n}");
                    // A span shorter than the circle is at most two runs.
                    if k1 - k0 < m {
                        assert!(runs(k0, k1, n).count() <= 2);
                    }
                }
            }
        }
        assert_eq!(flat(i64::MAX, i64::MAX, 72), [sector(i64::MAX, 72)]);
        assert_eq!(runs(3, i64::MIN, 72).count(), 0);
    }

    #[test]
    fn sector_is_the_euclidean_remainder() {
        for n in [1usize, 2, 5, 72, 180] {
            for k in -5 * n as i64..5 * n as i64 {
                assert_eq!(
                    sector(k, n),
                    k.rem_euclid(n as i64) as usize,
                    "k {k}, n {n}"
                );
            }
        }
        assert_eq!(sector(i64::MIN, 72), i64::MIN.rem_euclid(72) as usize);
        assert_eq!(sector(i64::MAX, 72), i64::MAX.rem_euclid(72) as usize);
    }
}

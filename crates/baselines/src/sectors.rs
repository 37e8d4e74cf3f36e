//! Polar sectors of the histogram planners (VFH+, TangentBug): a cell's angular span is a run
//! of sector numbers `k0..=k1` that may pass either end of the circle.

use std::ops::Range;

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

#[cfg(test)]
mod tests {
    use super::{runs, sector};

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

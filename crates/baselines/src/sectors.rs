//! Polar sectors of the histogram planners (VFH+, TangentBug): a cell's angular span is a run
//! of sector numbers `k0..=k1` that may pass either end of the circle.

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

#[cfg(test)]
mod tests {
    use super::sector;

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

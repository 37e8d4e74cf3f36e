//! A world's boundary cells listed by block (`BLOCK` x `BLOCK` cells), with their centres and
//! their bits within the block: what the sensor reads every step.
//!
//! The cells arrive row by row. A band of `BLOCK` rows holds whole blocks, so each band is
//! bucketed by block column on its own (a counting sort over one band's cells, which stay in
//! cache) and appended: the same lists as one counting sort of the whole map by block, in the
//! same order (a block's cells row by row), without a pass over every block's count.

use crate::grid::{BLOCK, BitGrid};
use crate::math::Point;

/// Boundary cells by block, built a band of rows at a time (see the module docs).
pub(crate) struct BlockLists {
    w: usize,
    bh: usize,
    cell_m: f64,
    /// The band being gathered, and its cells `(i, j)` row by row.
    band: usize,
    cells: Vec<(u32, u32)>,
    /// Per block column of the band: its count, then where its next cell goes.
    at: Vec<u32>,
    /// `start[b]..start[b + 1]` are block `b`'s entries in the lists below.
    pub(crate) start: Vec<u32>,
    /// Each cell as `j * w + i`.
    pub(crate) cells_of: Vec<u32>,
    /// Each cell's centre.
    pub(crate) centers: Vec<Point>,
    /// Each cell's bit within its block (row-major, `BLOCK` a row).
    pub(crate) local: Vec<u8>,
    /// A bit per block that holds any cell.
    pub(crate) blocks: BitGrid,
}

impl BlockLists {
    /// Empty lists for a `w` x `h` grid of `cell_m` cells, room for `capacity` cells.
    pub(crate) fn new(w: usize, h: usize, cell_m: f64, capacity: usize) -> BlockLists {
        let (bw, bh) = (w.div_ceil(BLOCK), h.div_ceil(BLOCK));
        let mut start = Vec::with_capacity(bw * bh + 1);
        start.push(0);
        BlockLists {
            w,
            bh,
            cell_m,
            band: 0,
            cells: Vec::with_capacity(4 * BLOCK * bw),
            at: vec![0; bw],
            start,
            cells_of: Vec::with_capacity(capacity),
            centers: Vec::with_capacity(capacity),
            local: Vec::with_capacity(capacity),
            blocks: BitGrid::new(bw, bh),
        }
    }

    /// Adds cell `(i, j)`; cells come row by row, a row's left to right.
    #[inline]
    pub(crate) fn push(&mut self, i: usize, j: usize) {
        let band = j / BLOCK;
        while self.band < band {
            self.flush();
        }
        self.cells.push((i as u32, j as u32));
    }

    /// Appends the band gathered, its cells bucketed by block column, and starts the next.
    fn flush(&mut self) {
        let at = &mut self.at;
        at.fill(0);
        for &(i, _) in &self.cells {
            at[i as usize / BLOCK] += 1;
        }
        let mut next = self.cells_of.len() as u32;
        for (bi, slot) in at.iter_mut().enumerate() {
            let n = *slot;
            if n > 0 {
                self.blocks.set(bi, self.band);
            }
            *slot = next;
            next += n;
            // Block (bi + 1)'s start, the band's last block's end.
            self.start.push(next);
        }
        let end = next as usize;
        self.cells_of.resize(end, 0);
        self.centers.resize(end, Point::origin());
        self.local.resize(end, 0);
        for &(i, j) in &self.cells {
            let k = at[i as usize / BLOCK] as usize;
            at[i as usize / BLOCK] += 1;
            let (i, j) = (i as usize, j as usize);
            self.cells_of[k] = (j * self.w + i) as u32;
            self.centers[k] = crate::grid::cell_center(i, j, self.cell_m);
            self.local[k] = ((j % BLOCK) * BLOCK + i % BLOCK) as u8;
        }
        self.cells.clear();
        self.band += 1;
    }

    /// The lists, every band appended.
    pub(crate) fn finish(mut self) -> BlockLists {
        while self.band < self.bh {
            self.flush();
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::BlockLists;
    use crate::grid::{BLOCK, cell_center};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 200,
            rng_seed: proptest::test_runner::RngSeed::Fixed(5),
            ..ProptestConfig::default()
        })]

        /// The band-wise lists are those of one sort of every cell by block (stable, so a
        /// block's cells row by row), on maps whose sides are not whole blocks, with empty
        /// bands and blocks among them.
        #[test]
        fn lists_built_by_band_equal_one_sort_by_block(
            w in 1usize..90,
            h in 1usize..90,
            picks in proptest::collection::vec(proptest::bool::weighted(0.08), 1..500),
        ) {
            let cells: Vec<(usize, usize)> = (0..h)
                .flat_map(|j| (0..w).map(move |i| (i, j)))
                .filter(|&(i, j)| picks[(j * w + i) % picks.len()])
                .collect();
            let mut lists = BlockLists::new(w, h, 0.5, 0);
            for &(i, j) in &cells {
                lists.push(i, j);
            }
            let got = lists.finish();
            let (bw, bh) = (w.div_ceil(BLOCK), h.div_ceil(BLOCK));
            let block = |&(i, j): &(usize, usize)| (j / BLOCK) * bw + i / BLOCK;
            let mut sorted = cells.clone();
            sorted.sort_by_key(block);
            let mut start = vec![0u32; bw * bh + 1];
            for c in &cells {
                start[block(c) + 1] += 1;
            }
            for b in 1..start.len() {
                start[b] += start[b - 1];
            }
            prop_assert_eq!(&got.start, &start);
            let want: Vec<u32> = sorted.iter().map(|&(i, j)| (j * w + i) as u32).collect();
            prop_assert_eq!(&got.cells_of, &want);
            let local: Vec<u8> =
                sorted.iter().map(|&(i, j)| ((j % BLOCK) * BLOCK + i % BLOCK) as u8).collect();
            prop_assert_eq!(&got.local, &local);
            let centers: Vec<_> = sorted.iter().map(|&(i, j)| cell_center(i, j, 0.5)).collect();
            prop_assert_eq!(&got.centers, &centers);
            for bj in 0..bh {
                for bi in 0..bw {
                    let b = bj * bw + bi;
                    let any = start[b + 1] > start[b];
                    prop_assert_eq!(got.blocks.get(bi as i64, bj as i64), any);
                }
            }
        }
    }
}

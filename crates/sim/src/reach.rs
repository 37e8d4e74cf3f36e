//! The generator's reachability check: which points a disc of the route clearance can reach
//! from the start, on a coarse lattice. It runs for every kept draw, so it works on bit rows:
//! the blocked lattice is a bit dilation of the occupancy, and the flood fill spreads along
//! whole rows of bits at once (a few sweeps instead of a queue of every lattice cell).

use crate::grid::{BitGrid, World};
use crate::math::Point;
use crate::raster::Spans;
use crate::scenario::WorldSpec;

/// The bit rows (`nx` bits each, `nx.div_ceil(64)` words a row) of `bits` dilated by the
/// square of radius `r`: a bit is set when a set bit lies within Chebyshev distance `r`.
fn dilate(bits: &[u64], nx: usize, ny: usize, r: usize) -> Vec<u64> {
    let wl = nx.div_ceil(64);
    let tail = tail_mask(nx);
    // Along each row, one cell at a time; bits past the row's end are cleared each time.
    let mut h = bits.to_vec();
    let mut grown = vec![0u64; wl];
    for _ in 0..r {
        for row in h.chunks_mut(wl) {
            for k in 0..wl {
                let left = (row[k] << 1) | if k > 0 { row[k - 1] >> 63 } else { 0 };
                let right = (row[k] >> 1) | if k + 1 < wl { row[k + 1] << 63 } else { 0 };
                grown[k] = row[k] | left | right;
            }
            grown[wl - 1] &= tail;
            row.copy_from_slice(&grown);
        }
    }
    // Across rows: the OR of the rows within r.
    let mut out = vec![0u64; wl * ny];
    for y in 0..ny {
        let (y0, y1) = (y.saturating_sub(r), (y + r).min(ny - 1));
        let dst = &mut out[y * wl..(y + 1) * wl];
        for src in h[y0 * wl..(y1 + 1) * wl].chunks(wl) {
            for (d, s) in dst.iter_mut().zip(src) {
                *d |= *s;
            }
        }
    }
    out
}

/// The bits of a row's last word that lie on the row.
fn tail_mask(nx: usize) -> u64 {
    if nx.is_multiple_of(64) {
        u64::MAX
    } else {
        (1u64 << (nx % 64)) - 1
    }
}

/// The runs of `free` that hold a bit of `seed` (a subset of `free`), from each run's lowest
/// seed up to its end, into `out`. One add a word: the sum's carry runs up from a seed
/// through the run's ones, clearing them, and stops at the run's end (a free bit is never
/// set past a row's end, so no carry leaves the row).
fn fill_up(seed: &[u64], free: &[u64], out: &mut [u64]) {
    let mut carry = false;
    for ((o, &s), &f) in out.iter_mut().zip(seed).zip(free) {
        let (sum, c1) = f.overflowing_add(s);
        let (sum, c2) = sum.overflowing_add(u64::from(carry));
        carry = c1 | c2;
        // A second seed in a run keeps its bit in the sum; `| s` puts it back.
        *o = (f & !sum) | s;
    }
}

/// Scratch rows for [`fill_row`]: a row's seed, free cells and fill, mirrored.
struct RowScratch {
    seed: Vec<u64>,
    free: Vec<u64>,
    fill: Vec<u64>,
}

/// The row mirrored: words in reverse order, each with its bits reversed.
fn mirror(src: &[u64], dst: &mut [u64]) {
    for (d, &w) in dst.iter_mut().zip(src.iter().rev()) {
        *d = w.reverse_bits();
    }
}

/// The runs of `free` (a row) that hold a bit of `seed`, filled, into `out`: the cells a
/// seed reaches along its row. Filled up from each run's lowest seed, and down from its
/// highest, as a fill up of the mirrored row.
fn fill_row(seed: &[u64], free: &[u64], s: &mut RowScratch, out: &mut [u64]) {
    fill_up(seed, free, out);
    mirror(seed, &mut s.seed);
    mirror(free, &mut s.free);
    fill_up(&s.seed, &s.free, &mut s.fill);
    for (o, &w) in out.iter_mut().zip(s.fill.iter().rev()) {
        *o |= w.reverse_bits();
    }
}

/// The 4-connected components of `free` (bit rows, `nx` x `ny` cells) that hold a bit of
/// `seed` (a subset of `free`): sweeps down and up the rows, each taking in what the rows
/// beside reached and filling along the free runs, until a pair of sweeps adds nothing.
fn flood(free: &[u64], seed: &[u64], nx: usize, ny: usize) -> Vec<u64> {
    let wl = nx.div_ceil(64);
    let mut r = seed.to_vec();
    // A row is closed once filled along its runs; it is filled again only when it grows.
    let mut closed = vec![false; ny];
    let mut s = RowScratch {
        seed: vec![0; wl],
        free: vec![0; wl],
        fill: vec![0; wl],
    };
    let (mut grow, mut filled) = (vec![0u64; wl], vec![0u64; wl]);
    let mut changed = true;
    while changed {
        changed = false;
        for down in [true, false] {
            for step in 0..ny {
                let y = if down { step } else { ny - 1 - step };
                let row = y * wl;
                let mut grew = false;
                for w in 0..wl {
                    let mut v = 0;
                    if y > 0 {
                        v |= r[row - wl + w];
                    }
                    if y + 1 < ny {
                        v |= r[row + wl + w];
                    }
                    grow[w] = (v & free[row + w]) | r[row + w];
                    grew |= grow[w] != r[row + w];
                }
                if !grew && (closed[y] || grow.iter().all(|&w| w == 0)) {
                    continue;
                }
                fill_row(&grow, &free[row..row + wl], &mut s, &mut filled);
                closed[y] = true;
                if filled[..] != r[row..row + wl] {
                    r[row..row + wl].copy_from_slice(&filled);
                    changed = true;
                }
            }
        }
    }
    r
}

/// Which points a disc of radius `clearance` can reach from the start, on a coarse lattice.
pub struct Reachability {
    cell: f64,
    nx: usize,
    ny: usize,
    /// Reached lattice cells, bit rows of `nx.div_ceil(64)` words.
    reached: Vec<u64>,
}

impl Reachability {
    /// Flood fill from `start` over lattice cells whose centre is at least `clearance` from
    /// every occupied fine cell (a Chebyshev distance on the lattice, never an overestimate).
    pub fn new(world: &World, start: Point, clearance: f64) -> Self {
        Reachability::on_grid(&world.occ, &world.spec, start, clearance)
    }

    /// [`Reachability::new`] on the occupancy `occ` of a map `spec` (see
    /// [`World::occupancy`]).
    pub fn on_grid(occ: &BitGrid, spec: &WorldSpec, start: Point, clearance: f64) -> Self {
        let (nx, ny) = lattice(spec);
        let near = blocked_near(occ, spec, LATTICE_M, nx, ny, clearance);
        Reachability::from_near(near, nx, ny, start)
    }

    /// [`Reachability::on_grid`] on the occupancy that [`World::occupancy_of`] draws from
    /// `spans`, read from its runs of cells (the border ring's among them) instead of its
    /// grid: the same lattice cells hold an occupied cell.
    pub fn on_spans(spans: &Spans, spec: &WorldSpec, start: Point, clearance: f64) -> Self {
        let (nx, ny) = lattice(spec);
        let blocked = blocked_of_runs(spans, spec, LATTICE_M, nx, ny);
        let near = dilate_blocked(&blocked, nx, ny, LATTICE_M, clearance);
        Reachability::from_near(near, nx, ny, start)
    }

    /// The flood from `start` over the lattice cells not `near` an occupied cell.
    fn from_near(near: Vec<u64>, nx: usize, ny: usize, start: Point) -> Self {
        let cell = LATTICE_M;
        let wl = nx.div_ceil(64);
        let tail = tail_mask(nx);
        let mut free: Vec<u64> = near.iter().map(|w| !w).collect();
        for row in free.chunks_mut(wl) {
            row[wl - 1] &= tail;
        }
        let bit = |x: usize, y: usize| (y * wl + x / 64, 1u64 << (x % 64));
        let (sx, sy) = (
            ((start.x / cell) as usize).min(nx - 1),
            ((start.y / cell) as usize).min(ny - 1),
        );
        // The start itself is validated separately; its cell is reached even if near a wall,
        // and the fill goes on from its free neighbours.
        let mut seed = vec![0u64; wl * ny];
        let mut neighbours = vec![(sx, sy)];
        if sy > 0 {
            neighbours.push((sx, sy - 1));
        }
        if sx > 0 {
            neighbours.push((sx - 1, sy));
        }
        if sx + 1 < nx {
            neighbours.push((sx + 1, sy));
        }
        if sy + 1 < ny {
            neighbours.push((sx, sy + 1));
        }
        for (x, y) in neighbours {
            let (w, m) = bit(x, y);
            seed[w] |= free[w] & m;
        }
        let mut reached = flood(&free, &seed, nx, ny);
        let (w, m) = bit(sx, sy);
        reached[w] |= m;
        Reachability {
            cell,
            nx,
            ny,
            reached,
        }
    }

    /// Is the lattice cell of `p` reachable?
    pub fn reachable(&self, p: Point) -> bool {
        let (x, y) = ((p.x / self.cell) as usize, (p.y / self.cell) as usize);
        let wl = self.nx.div_ceil(64);
        x < self.nx && y < self.ny && self.reached[y * wl + x / 64] >> (x % 64) & 1 == 1
    }
}

/// The lattice cells (bit rows) that lie within the clearance of an occupied fine cell: the
/// lattice cells holding one, dilated.
fn blocked_near(
    occ: &BitGrid,
    spec: &WorldSpec,
    cell: f64,
    nx: usize,
    ny: usize,
    clearance: f64,
) -> Vec<u64> {
    let f = spec.cell_m;
    let (fw, fh) = (occ.w, occ.h);
    let mut acc = vec![0u64; fw.div_ceil(64)];
    let cols = lattice_spans(nx, cell, f, fw);
    // A column's fine cells as masks of at most two words (a lattice cell of 10 m spans
    // them for fine cells down to 0.16 m; wider spans take `any_in`).
    let masks: Vec<Option<(usize, u64, usize, u64)>> = cols
        .iter()
        .map(|&(i0, i1)| {
            if i1 <= i0 || (i1 - 1) / 64 > i0 / 64 + 1 {
                return None;
            }
            let (k0, k1) = (i0 / 64, (i1 - 1) / 64);
            let lo = u64::MAX << (i0 % 64);
            let hi = u64::MAX >> (63 - (i1 - 1) % 64);
            Some(if k0 == k1 {
                (k0, lo & hi, k1, 0)
            } else {
                (k0, lo, k1, hi)
            })
        })
        .collect();
    // The columns whose fine cells meet word k of a row: `by_word[k]..by_word[k + 1]`
    // (the spans' ends rise with the column).
    let by_word: Vec<(usize, usize)> = (0..acc.len())
        .map(|k| {
            let lo = cols.partition_point(|&(_, i1)| i1 <= 64 * k);
            let hi = cols.partition_point(|&(i0, _)| i0 < 64 * (k + 1));
            (lo, hi.max(lo))
        })
        .collect();
    // Lattice cells holding an occupied fine cell, one bit each: OR the fine rows of each
    // lattice row together, then test the columns of its words that are not empty (most
    // are: a test per column of the 350 x 350 lattice was a tenth of a learning batch).
    let wl = nx.div_ceil(64);
    let mut blocked = vec![0u64; wl * ny];
    for (cj, &(j0, j1)) in lattice_spans(ny, cell, f, fh).iter().enumerate() {
        acc.iter_mut().for_each(|a| *a = 0);
        for j in j0..j1 {
            for (a, w) in acc.iter_mut().zip(occ.row(j)) {
                *a |= *w;
            }
        }
        for (&a, &(c0, c1)) in acc.iter().zip(&by_word) {
            if a == 0 {
                continue;
            }
            for ci in c0..c1 {
                let (i0, i1) = cols[ci];
                let hit = match masks[ci] {
                    Some((k0, lo, k1, hi)) => (acc[k0] & lo) | (acc[k1] & hi) != 0,
                    None => BitGrid::any_in(&acc, i0, i1),
                };
                if hit {
                    blocked[cj * wl + ci / 64] |= 1 << (ci % 64);
                }
            }
        }
    }
    dilate_blocked(&blocked, nx, ny, cell, clearance)
}

/// The lattice cells within `clearance` of a blocked one (see [`blocked_near`]).
fn dilate_blocked(blocked: &[u64], nx: usize, ny: usize, cell: f64, clearance: f64) -> Vec<u64> {
    // A cell at Chebyshev distance k (in lattice cells) from every blocked cell has its
    // centre at least (k - 0.5) cells from any occupied fine cell. It is free when k >=
    // need, that is when no blocked cell lies within the square of radius need - 1
    // around it: the blocked bits dilated by that square.
    let need = (clearance / cell + 0.5).ceil() as u32;
    if need == 0 {
        vec![0u64; nx.div_ceil(64) * ny]
    } else {
        dilate(blocked, nx, ny, (need - 1) as usize)
    }
}

/// The side of the reachability lattice's cells (m).
const LATTICE_M: f64 = 10.0;

/// The lattice's columns and rows on a map.
fn lattice(spec: &WorldSpec) -> (usize, usize) {
    (
        (spec.width_m / LATTICE_M).ceil() as usize,
        (spec.height_m / LATTICE_M).ceil() as usize,
    )
}

/// The fine cells `[start, end)` of each lattice column (or row) of side `cell`, on a fine
/// grid of `n` cells of side `f`.
fn lattice_spans(count: usize, cell: f64, f: f64, n: usize) -> Vec<(usize, usize)> {
    (0..count)
        .map(|ci| {
            (
                ((ci as f64 * cell) / f).floor() as usize,
                ((((ci + 1) as f64 * cell) / f).ceil() as usize).min(n),
            )
        })
        .collect()
}

/// The blocked lattice of [`blocked_near`] (before its dilation) from the runs of cells of
/// `spans` and the border ring. A run `i0..=i1` meets the lattice columns whose fine cells
/// start at or before `i1` and end after `i0`: a range, since both ends rise with the
/// column, found from two tables over the fine columns.
fn blocked_of_runs(spans: &Spans, spec: &WorldSpec, cell: f64, nx: usize, ny: usize) -> Vec<u64> {
    let (fw, fh) = spec.cells();
    let f = spec.cell_m;
    let cols = lattice_spans(nx, cell, f, fw);
    // first[i]: the first column ending after fine column i; last[i]: one past the last
    // starting at or before it. Both rise with i: one sweep each.
    let count_upto = |key: fn(&(usize, usize)) -> usize| {
        let mut n = 0;
        (0..fw)
            .map(|i| {
                while n < cols.len() && key(&cols[n]) <= i {
                    n += 1;
                }
                n as u32
            })
            .collect::<Vec<u32>>()
    };
    let first = count_upto(|c| c.1);
    let last = count_upto(|c| c.0);
    let wl = nx.div_ceil(64);
    let mut blocked = vec![0u64; wl * ny];
    let mut runs = Vec::new();
    for (cj, &(j0, j1)) in lattice_spans(ny, cell, f, fh).iter().enumerate() {
        let row = &mut blocked[cj * wl..(cj + 1) * wl];
        for j in j0..j1 {
            runs.clear();
            spans.row_with_border(j, &mut runs);
            for &(a, b) in &runs {
                let (lo, hi) = (first[a as usize] as usize, last[b as usize] as usize);
                if lo < hi {
                    or_bits(row, lo, hi - 1);
                }
            }
        }
    }
    blocked
}

/// Sets bits `lo..=hi` of a row of words.
fn or_bits(row: &mut [u64], lo: usize, hi: usize) {
    let (k0, k1) = (lo / 64, hi / 64);
    let (a, b) = (u64::MAX << (lo % 64), u64::MAX >> (63 - hi % 64));
    if k0 == k1 {
        row[k0] |= a & b;
    } else {
        row[k0] |= a;
        row[k0 + 1..k1].fill(u64::MAX);
        row[k1] |= b;
    }
}

/// [`flood`] by a queue of cells: the reference the bit sweeps are tested against.
#[cfg(test)]
fn flood_queue(free: &[u64], seed: &[u64], nx: usize, ny: usize) -> Vec<u64> {
    let wl = nx.div_ceil(64);
    let get = |v: &[u64], x: usize, y: usize| v[y * wl + x / 64] >> (x % 64) & 1 == 1;
    let mut r = seed.to_vec();
    let mut q: Vec<(usize, usize)> = (0..ny)
        .flat_map(|y| (0..nx).map(move |x| (x, y)))
        .filter(|&(x, y)| get(seed, x, y))
        .collect();
    while let Some((x, y)) = q.pop() {
        let mut visit = |a: usize, b: usize| {
            if get(free, a, b) && !get(&r, a, b) {
                r[b * wl + a / 64] |= 1 << (a % 64);
                q.push((a, b));
            }
        };
        if y > 0 {
            visit(x, y - 1);
        }
        if x > 0 {
            visit(x - 1, y);
        }
        if x + 1 < nx {
            visit(x + 1, y);
        }
        if y + 1 < ny {
            visit(x, y + 1);
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::{
        LATTICE_M, Reachability, RowScratch, blocked_near, blocked_of_runs, dilate, fill_row,
        flood, flood_queue, lattice, tail_mask,
    };
    use crate::math::Point;
    use proptest::prelude::*;

    #[test]
    fn dilation_sets_exactly_the_bits_within_chebyshev_radius() {
        // Rows of 70 bits (two words, the second partial), a few set cells at the edges too.
        let (nx, ny) = (70, 9);
        let wl = 2;
        let set = [(0, 0), (63, 4), (64, 4), (69, 8), (30, 2)];
        let mut bits = vec![0u64; wl * ny];
        for &(x, y) in &set {
            bits[y * wl + x / 64] |= 1 << (x % 64);
        }
        for r in 0..4usize {
            let d = dilate(&bits, nx, ny, r);
            for y in 0..ny {
                for x in 0..nx {
                    let want = set
                        .iter()
                        .any(|&(a, b)| a.abs_diff(x) <= r && b.abs_diff(y) <= r);
                    let got = d[y * wl + x / 64] >> (x % 64) & 1 == 1;
                    assert_eq!(got, want, "r {r} at ({x}, {y})");
                }
            }
            // Nothing past the row's end.
            assert!(d.chunks(wl).all(|row| row[1] >> (nx % 64) == 0), "r {r}");
        }
    }

    /// Random free masks with a few seeds in them, as bit rows.
    fn rows(
        nx: usize,
        ny: usize,
        free_bits: &[bool],
        seeds: &[(usize, usize)],
    ) -> (Vec<u64>, Vec<u64>) {
        let wl = nx.div_ceil(64);
        let (mut free, mut seed) = (vec![0u64; wl * ny], vec![0u64; wl * ny]);
        for y in 0..ny {
            for x in 0..nx {
                if free_bits[(y * nx + x) % free_bits.len()] {
                    free[y * wl + x / 64] |= 1 << (x % 64);
                }
            }
        }
        for &(x, y) in seeds {
            let (x, y) = (x % nx, y % ny);
            seed[y * wl + x / 64] |= free[y * wl + x / 64] & (1 << (x % 64));
        }
        (free, seed)
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 200,
            rng_seed: proptest::test_runner::RngSeed::Fixed(11),
            ..ProptestConfig::default()
        })]

        /// A row's fill by carries is the cell-by-cell walk from every seed both ways along
        /// its free run: runs across words, several seeds in a run, runs at both ends.
        #[test]
        fn a_row_filled_by_carries_is_the_walk_from_its_seeds(
            nx in 1usize..300,
            free_bits in proptest::collection::vec(proptest::bool::weighted(0.8), 1..400),
            seeds in proptest::collection::vec(0usize..300, 0..6),
        ) {
            let (free, seed) = rows(nx, 1, &free_bits, &seeds.iter().map(|&x| (x, 0)).collect::<Vec<_>>());
            let wl = nx.div_ceil(64);
            let get = |v: &[u64], x: usize| v[x / 64] >> (x % 64) & 1 == 1;
            let mut want = vec![0u64; wl];
            for x in (0..nx).filter(|&x| get(&seed, x)) {
                let (mut a, mut b) = (x, x);
                while a > 0 && get(&free, a - 1) {
                    a -= 1;
                }
                while b + 1 < nx && get(&free, b + 1) {
                    b += 1;
                }
                for c in a..=b {
                    want[c / 64] |= 1 << (c % 64);
                }
            }
            let mut s = RowScratch { seed: vec![0; wl], free: vec![0; wl], fill: vec![0; wl] };
            let mut got = vec![0u64; wl];
            fill_row(&seed, &free, &mut s, &mut got);
            prop_assert_eq!(got, want);
        }

        /// The bit sweeps reach exactly the cells the queue reaches, rows across words too.
        #[test]
        fn bit_flood_equals_the_queue(
            nx in 1usize..200,
            ny in 1usize..40,
            free_bits in proptest::collection::vec(proptest::bool::weighted(0.6), 1..500),
            seeds in proptest::collection::vec((0usize..200, 0usize..40), 0..4),
        ) {
            let (free, seed) = rows(nx, ny, &free_bits, &seeds);
            let got = flood(&free, &seed, nx, ny);
            prop_assert_eq!(&got, &flood_queue(&free, &seed, nx, ny));
            // Nothing outside the free cells, nothing past a row's end.
            let wl = nx.div_ceil(64);
            for (k, (g, f)) in got.iter().zip(&free).enumerate() {
                prop_assert_eq!(g & !f, 0);
                if k % wl == wl - 1 {
                    prop_assert_eq!(g & !tail_mask(nx), 0);
                }
            }
        }
    }

    #[test]
    fn blocked_lattice_cells_are_those_holding_an_occupied_cell() {
        use super::blocked_near;
        use crate::grid::BitGrid;
        use crate::scenario::WorldSpec;
        // Fine cells of 1 m (two-word masks) and 0.125 m (spans of 80 bits: any_in); dense
        // and sparse occupancy (most words of a lattice row empty, and skipped).
        for (cell_m, points) in [(1.0, 300), (0.125, 300), (1.0, 12), (0.125, 12)] {
            let spec = WorldSpec {
                width_m: 730.0,
                height_m: 50.0,
                cell_m,
            };
            let (w, h) = spec.cells();
            let mut occ = BitGrid::new(w, h);
            let mut k = 7usize;
            for _ in 0..points {
                k = (k * 1103515245 + 12345) % (1 << 31);
                occ.set(k % w, (k / w) % h);
            }
            let (nx, ny) = (73, 5);
            // Clearance 0: no dilation, the blocked lattice itself.
            let got = blocked_near(&occ, &spec, 10.0, nx, ny, 0.0);
            let mut want = vec![0u64; 2 * ny];
            for j in 0..h {
                for i in 0..w {
                    if occ.get(i as i64, j as i64) {
                        let (ci, cj) = (
                            (i as f64 * cell_m / 10.0) as usize,
                            (j as f64 * cell_m / 10.0) as usize,
                        );
                        want[cj * 2 + ci / 64] |= 1 << (ci % 64);
                    }
                }
            }
            assert!(want.iter().any(|&w| w != 0));
            assert_eq!(got, want, "cell {cell_m}, {points} points");
        }
    }

    proptest::proptest! {
        /// The lattice read from the runs of cells is the lattice read from the drawn grid,
        /// blocked cells and reached cells, on fine cells that divide the lattice's (1 m,
        /// 0.125 m: spans of 80 bits) and that do not (3 m, 7 m: columns that share a cell).
        #[test]
        fn the_lattice_of_runs_equals_the_lattice_of_the_grid(
            polys in proptest::collection::vec(
                proptest::collection::vec((0u32..200, 0u32..60), 3..9),
                0..6,
            ),
            cell_m in proptest::sample::select(vec![1.0, 0.125, 3.0, 7.0]),
            clearance in 0.0f64..40.0,
        ) {
            use crate::grid::World;
            use crate::scenario::WorldSpec;
            let spec = WorldSpec { width_m: 730.0, height_m: 55.0, cell_m };
            let polys: Vec<Vec<[f64; 2]>> = polys
                .iter()
                .map(|p| p.iter().map(|&(x, y)| [x as f64 * 3.7 - 10.0, y as f64]).collect())
                .collect();
            let spans = World::obstacle_spans(spec, polys.iter().map(|p| p.as_slice()));
            let occ = World::occupancy_of(spec, &spans);
            let (nx, ny) = lattice(&spec);
            prop_assert_eq!(
                blocked_of_runs(&spans, &spec, LATTICE_M, nx, ny),
                blocked_near(&occ, &spec, LATTICE_M, nx, ny, 0.0)
            );
            let start = Point::new(31.0, 27.0);
            prop_assert_eq!(
                Reachability::on_spans(&spans, &spec, start, clearance).reached,
                Reachability::on_grid(&occ, &spec, start, clearance).reached
            );
        }
    }

    #[test]
    fn a_spiral_corridor_is_followed_to_its_end() {
        // A corridor that winds inwards: every turn needs another sweep, up or down.
        let (nx, ny) = (130, 41);
        let mut wall = vec![vec![false; nx]; ny];
        for (k, y) in (0..ny).step_by(4).enumerate() {
            for cell in wall[y].iter_mut() {
                *cell = y > 0;
            }
            // A gap at alternating ends links each corridor row to the next.
            if y > 0 {
                let gap = if k % 2 == 0 { 1 } else { nx - 2 };
                wall[y][gap] = false;
            }
        }
        let bits: Vec<bool> = wall.iter().flatten().map(|w| !w).collect();
        let (free, seed) = rows(nx, ny, &bits, &[(0, 0)]);
        let got = flood(&free, &seed, nx, ny);
        assert_eq!(got, flood_queue(&free, &seed, nx, ny));
        // The innermost corridor is reached.
        let wl = nx.div_ceil(64);
        assert_eq!(got[(ny - 2) * wl], u64::MAX);
    }
}

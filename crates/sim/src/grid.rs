//! The occupancy grid: obstacles rasterized into cells, the border as a wall, and the boundary
//! cells indexed by coarse blocks so that range queries skip empty space.

use crate::blocks::BlockLists;
use crate::math::{Point, floor};
use crate::raster::{Spans, boundary_of_runs};
use crate::scenario::{Scenario, WorldSpec};

/// Side of a coarse block, in cells.
pub const BLOCK: usize = 16;
// A cell's bit within its block fits a byte (`World::block_boundary_bits`).
const _: () = assert!(BLOCK * BLOCK <= 256);

/// A fixed-size bit set over the cells of a grid.
#[derive(Debug, Clone)]
pub struct BitGrid {
    /// Cells per row.
    pub w: usize,
    /// Rows.
    pub h: usize,
    words_per_row: usize,
    bits: Vec<u64>,
}

impl BitGrid {
    /// All-clear grid.
    pub fn new(w: usize, h: usize) -> Self {
        let words_per_row = w.div_ceil(64);
        BitGrid {
            w,
            h,
            words_per_row,
            bits: vec![0; words_per_row * h],
        }
    }

    /// Is cell `(i, j)` set? Out-of-range cells read as set (the outside is a wall).
    #[inline]
    pub fn get(&self, i: i64, j: i64) -> bool {
        if i < 0 || j < 0 || i as usize >= self.w || j as usize >= self.h {
            return true;
        }
        let (i, j) = (i as usize, j as usize);
        self.bits[j * self.words_per_row + i / 64] >> (i % 64) & 1 == 1
    }

    /// Sets a cell; returns true when it was clear before.
    #[inline]
    pub fn set(&mut self, i: usize, j: usize) -> bool {
        let w = &mut self.bits[j * self.words_per_row + i / 64];
        let m = 1u64 << (i % 64);
        let was = *w & m != 0;
        *w |= m;
        !was
    }

    /// Calls `f(i, j)` for every set cell with `i0 <= i <= i1` and `j0 <= j <= j1`, row by
    /// row, a word at a time (empty words cost one test).
    pub fn for_each_set(
        &self,
        (i0, i1, j0, j1): (usize, usize, usize, usize),
        mut f: impl FnMut(usize, usize),
    ) {
        let (k0, k1) = (i0 / 64, i1 / 64);
        for j in j0..=j1 {
            let row = self.row(j);
            for (k, &word) in row.iter().enumerate().take(k1 + 1).skip(k0) {
                let mut m = word;
                if k == k0 {
                    m &= u64::MAX << (i0 % 64);
                }
                if k == k1 {
                    m &= u64::MAX >> (63 - i1 % 64);
                }
                while m != 0 {
                    f(k * 64 + m.trailing_zeros() as usize, j);
                    m &= m - 1;
                }
            }
        }
    }

    /// Clears a cell.
    pub fn unset(&mut self, i: usize, j: usize) {
        self.bits[j * self.words_per_row + i / 64] &= !(1u64 << (i % 64));
    }

    /// Sets cells `i0..=i1` of row `j`, a word at a time; returns how many were not set.
    pub fn set_span(&mut self, j: usize, i0: usize, i1: usize) -> u64 {
        let row = &mut self.bits[j * self.words_per_row..(j + 1) * self.words_per_row];
        let (k0, k1) = (i0 / 64, i1 / 64);
        let lo = u64::MAX << (i0 % 64);
        let hi = u64::MAX >> (63 - i1 % 64);
        // The newly set bits of an edge word: `mask & !old`.
        let set = |w: &mut u64, mask: u64| -> u64 {
            let new = mask & !*w;
            *w |= mask;
            u64::from(new.count_ones())
        };
        if k0 == k1 {
            set(&mut row[k0], lo & hi)
        } else {
            let mut n = set(&mut row[k0], lo) + set(&mut row[k1], hi);
            for w in &mut row[k0 + 1..k1] {
                // Most words a polygon covers were empty: no bit count (a dozen
                // instructions on baseline x86-64) for those.
                n += if *w == 0 {
                    64
                } else {
                    u64::from(w.count_zeros())
                };
                *w = u64::MAX;
            }
            n
        }
    }

    /// Sets cells `i0..=i1` of row `j`, a word at a time, without counting them.
    pub fn fill_span(&mut self, j: usize, i0: usize, i1: usize) {
        let row = &mut self.bits[j * self.words_per_row..(j + 1) * self.words_per_row];
        let (k0, k1) = (i0 / 64, i1 / 64);
        let lo = u64::MAX << (i0 % 64);
        let hi = u64::MAX >> (63 - i1 % 64);
        if k0 == k1 {
            row[k0] |= lo & hi;
        } else {
            row[k0] |= lo;
            row[k0 + 1..k1].fill(u64::MAX);
            row[k1] |= hi;
        }
    }

    /// True when any of cells `i0..i1` (exclusive) of a row given as words is set.
    pub fn any_in(row: &[u64], i0: usize, i1: usize) -> bool {
        if i1 <= i0 {
            return false;
        }
        let i1 = i1 - 1;
        let (k0, k1) = (i0 / 64, i1 / 64);
        let lo = u64::MAX << (i0 % 64);
        let hi = u64::MAX >> (63 - i1 % 64);
        if k0 == k1 {
            row[k0] & lo & hi != 0
        } else {
            row[k0] & lo != 0 || row[k0 + 1..k1].iter().any(|w| *w != 0) || row[k1] & hi != 0
        }
    }

    /// Number of set cells.
    pub fn count(&self) -> u64 {
        // Most words of a map are empty; skipping them skips the bit count, which x86-64's
        // baseline instruction set does in software.
        self.bits
            .iter()
            .filter(|&&w| w != 0)
            .map(|w| w.count_ones() as u64)
            .sum()
    }

    /// The words of row `j` (bit `i % 64` of word `i / 64` is cell `i`).
    pub fn row(&self, j: usize) -> &[u64] {
        &self.bits[j * self.words_per_row..(j + 1) * self.words_per_row]
    }
}

/// Visits every cell the segment `a -> b` (in cell units) passes through (Amanatides-Woo),
/// so that no diagonal step leaks between two cells. Works for any direction, vertical too.
pub fn for_each_cell_on_segment(a: (f64, f64), b: (f64, f64), mut f: impl FnMut(i64, i64)) {
    all_cells_on_segment(a, b, |i, j| {
        f(i, j);
        true
    });
}

/// Whether `pred` holds for every cell the segment `a -> b` passes through, visited in order as
/// by [`for_each_cell_on_segment`]; stops at the first cell where it does not.
pub fn all_cells_on_segment(
    a: (f64, f64),
    b: (f64, f64),
    mut pred: impl FnMut(i64, i64) -> bool,
) -> bool {
    let (mut i, mut j) = (floor(a.0) as i64, floor(a.1) as i64);
    let (ie, je) = (floor(b.0) as i64, floor(b.1) as i64);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (si, sj) = (dx.signum() as i64, dy.signum() as i64);
    let t_delta_x = if dx != 0.0 {
        1.0 / dx.abs()
    } else {
        f64::INFINITY
    };
    let t_delta_y = if dy != 0.0 {
        1.0 / dy.abs()
    } else {
        f64::INFINITY
    };
    let frac = |v: f64, s: i64| {
        if s > 0 {
            floor(v) + 1.0 - v
        } else {
            v - floor(v)
        }
    };
    let mut t_max_x = if dx != 0.0 {
        frac(a.0, si) * t_delta_x
    } else {
        f64::INFINITY
    };
    let mut t_max_y = if dy != 0.0 {
        frac(a.1, sj) * t_delta_y
    } else {
        f64::INFINITY
    };
    if !pred(i, j) {
        return false;
    }
    let n = (ie - i).abs() + (je - j).abs();
    for _ in 0..n {
        if t_max_x < t_max_y {
            i += si;
            t_max_x += t_delta_x;
        } else {
            j += sj;
            t_max_y += t_delta_y;
        }
        if !pred(i, j) {
            return false;
        }
    }
    true
}

/// Room for a map's boundary cells: fewer than one cell in 128 is one on the study's maps
/// (one in 400 on moderate environment 0), so one allocation, not a dozen growths.
fn boundary_capacity(w: usize, h: usize) -> usize {
    w * h / 128
}

/// Centre of cell `(i, j)` of a grid of `cell_m` cells.
#[inline]
pub fn cell_center(i: usize, j: usize, cell_m: f64) -> Point {
    Point::new((i as f64 + 0.5) * cell_m, (j as f64 + 0.5) * cell_m)
}

/// The true world: occupancy, boundary cells by block, obstacle area fraction.
#[derive(Debug, Clone)]
pub struct World {
    /// Map and cell size.
    pub spec: WorldSpec,
    /// Occupied cells, the border ring included.
    pub occ: BitGrid,
    /// Blocks per row.
    pub bw: usize,
    /// Block rows.
    pub bh: usize,
    block_start: Vec<u32>,
    block_cells: Vec<u32>,
    /// The centre of every cell of `block_cells` (the sensor reads them every step; computing
    /// them from the index costs an integer division each).
    block_centers: Vec<Point>,
    /// Each cell of `block_cells` as its bit within its block (row-major, `BLOCK` a row): the
    /// sensor tests the memory's bits of a cell with it, without dividing its index.
    block_local: Vec<u8>,
    /// One bit per block that holds boundary cells: most blocks of a map hold none, and the
    /// sensor visits only those that do.
    boundary_blocks: BitGrid,
    /// Obstacle cells / all cells, measured before the border ring is added.
    pub obstacle_area_frac: f64,
}

impl World {
    /// Rasterizes a scenario's obstacles and border.
    pub fn build(s: &Scenario) -> World {
        World::from_polygons(s.world, s.obstacles.iter().map(|o| o.vertices.as_slice()))
    }

    /// Rasterizes polygons into a map.
    pub fn from_polygons<'a>(
        spec: WorldSpec,
        polys: impl IntoIterator<Item = &'a [[f64; 2]]>,
    ) -> World {
        let spans = World::obstacle_spans(spec, polys);
        let area = World::area_frac(spec, &spans);
        World::from_spans(spec, World::occupancy_of(spec, &spans), &spans, area)
    }

    /// The occupancy of polygons on a map, its border ring included, and the obstacle area
    /// fraction measured before the ring is added: what a generator needs to accept or reject
    /// a draw before it pays for [`World::from_occupancy`].
    pub fn occupancy<'a>(
        spec: WorldSpec,
        polys: impl IntoIterator<Item = &'a [[f64; 2]]>,
    ) -> (BitGrid, f64) {
        let spans = World::obstacle_spans(spec, polys);
        let frac = World::area_frac(spec, &spans);
        (World::occupancy_of(spec, &spans), frac)
    }

    /// The runs of cells of polygons on a map: its obstacle cells, counted before any grid
    /// is drawn (see [`World::area_frac`] and [`World::occupancy_of`]).
    pub fn obstacle_spans<'a>(
        spec: WorldSpec,
        polys: impl IntoIterator<Item = &'a [[f64; 2]]>,
    ) -> Spans {
        let (w, h) = spec.cells();
        Spans::of(w, h, spec.cell_m, polys)
    }

    /// Obstacle cells / all cells of a map, the border ring not included.
    pub fn area_frac(spec: WorldSpec, spans: &Spans) -> f64 {
        let (w, h) = spec.cells();
        spans.cells() as f64 / (w * h) as f64
    }

    /// The occupancy of a map's obstacle runs, its border ring included.
    pub fn occupancy_of(spec: WorldSpec, spans: &Spans) -> BitGrid {
        let (w, h) = spec.cells();
        let mut occ = BitGrid::new(w, h);
        World::draw_occupancy(spans, &mut occ);
        occ
    }

    /// [`World::occupancy_of`] into a clear grid of the map's size.
    pub fn draw_occupancy(spans: &Spans, occ: &mut BitGrid) {
        let (w, h) = (occ.w, occ.h);
        spans.draw(occ);
        for i in 0..w {
            occ.set(i, 0);
            occ.set(i, h - 1);
        }
        for j in 0..h {
            occ.set(0, j);
            occ.set(w - 1, j);
        }
    }

    /// The world of an occupancy from [`World::occupancy`]: its boundary cells by block.
    pub fn from_occupancy(spec: WorldSpec, occ: BitGrid, obstacle_area_frac: f64) -> World {
        let (w, h) = (occ.w, occ.h);
        let mut lists = BlockLists::new(w, h, spec.cell_m, boundary_capacity(w, h));
        boundary_cells(&occ, |i, j| lists.push(i, j));
        World::with_boundary(spec, occ, lists.finish(), obstacle_area_frac)
    }

    /// [`World::from_occupancy`] for the occupancy `occ` that [`World::occupancy_of`] drew
    /// from `spans`: the same world, its boundary cells found from the runs of each row (the
    /// border ring's among them) instead of a pass over every word of the grid.
    pub fn from_spans(
        spec: WorldSpec,
        occ: BitGrid,
        spans: &Spans,
        obstacle_area_frac: f64,
    ) -> World {
        let (w, h) = (occ.w, occ.h);
        let mut lists = BlockLists::new(w, h, spec.cell_m, boundary_capacity(w, h));
        let row = |j: usize, runs: &mut Vec<(u32, u32)>| spans.row_with_border(j, runs);
        boundary_of_runs(w, h, row, |i, j| lists.push(i, j));
        World::with_boundary(spec, occ, lists.finish(), obstacle_area_frac)
    }

    /// The world of an occupancy and its boundary cells by block.
    fn with_boundary(
        spec: WorldSpec,
        occ: BitGrid,
        lists: BlockLists,
        obstacle_area_frac: f64,
    ) -> World {
        let (w, h) = (occ.w, occ.h);
        World {
            spec,
            occ,
            bw: w.div_ceil(BLOCK),
            bh: h.div_ceil(BLOCK),
            block_start: lists.start,
            block_cells: lists.cells_of,
            block_centers: lists.centers,
            block_local: lists.local,
            boundary_blocks: lists.blocks,
            obstacle_area_frac,
        }
    }

    /// Width in cells.
    pub fn w(&self) -> usize {
        self.occ.w
    }

    /// Height in cells.
    pub fn h(&self) -> usize {
        self.occ.h
    }

    /// Cell containing a point (may be outside the map).
    #[inline]
    pub fn cell_of(&self, p: Point) -> (i64, i64) {
        (
            floor(p.x / self.spec.cell_m) as i64,
            floor(p.y / self.spec.cell_m) as i64,
        )
    }

    /// Centre of a cell.
    #[inline]
    pub fn center(&self, c: u32) -> Point {
        let w = self.occ.w;
        cell_center(c as usize % w, c as usize / w, self.spec.cell_m)
    }

    /// Is the point in an occupied cell or off the map?
    #[inline]
    pub fn blocked(&self, p: Point) -> bool {
        let (i, j) = self.cell_of(p);
        self.occ.get(i, j)
    }

    /// Boundary cells (occupied with a free 4-neighbour) of block `b`.
    #[inline]
    pub fn block_boundary(&self, b: usize) -> &[u32] {
        &self.block_cells[self.block_start[b] as usize..self.block_start[b + 1] as usize]
    }

    /// Calls `f(bi, bj)` for every block of columns `bi0..=bi1` and rows `bj0..=bj1` that
    /// holds boundary cells, row by row and left to right (the order of a plain double loop).
    #[inline]
    pub fn for_each_boundary_block(
        &self,
        rect: (usize, usize, usize, usize),
        f: impl FnMut(usize, usize),
    ) {
        self.boundary_blocks.for_each_set(rect, f);
    }

    /// The bits within their block of [`World::block_boundary`]`(b)`, in the same order.
    #[inline]
    pub fn block_boundary_bits(&self, b: usize) -> &[u8] {
        &self.block_local[self.block_start[b] as usize..self.block_start[b + 1] as usize]
    }

    /// The centres of [`World::block_boundary`]`(b)`, in the same order.
    #[inline]
    pub fn block_boundary_centers(&self, b: usize) -> &[Point] {
        &self.block_centers[self.block_start[b] as usize..self.block_start[b + 1] as usize]
    }

    /// Index range of the blocks overlapping the disc of `radius` around `p`, as
    /// `(bi0, bi1, bj0, bj1)` inclusive.
    #[inline]
    pub fn blocks_around(&self, p: Point, radius: f64) -> (usize, usize, usize, usize) {
        let bs = BLOCK as f64 * self.spec.cell_m;
        let clamp = |v: f64, n: usize| (floor(v).max(0.0) as usize).min(n - 1);
        (
            clamp((p.x - radius) / bs, self.bw),
            clamp((p.x + radius) / bs, self.bw),
            clamp((p.y - radius) / bs, self.bh),
            clamp((p.y + radius) / bs, self.bh),
        )
    }

    /// Distance from `p` to the rectangle of block `(bi, bj)`.
    #[inline]
    pub fn block_distance(&self, p: Point, bi: usize, bj: usize) -> f64 {
        self.block_distance2(p, bi, bj).sqrt()
    }

    /// The square of [`World::block_distance`] (its square root is that distance, bit for
    /// bit), for callers that compare it without taking the root.
    #[inline]
    pub fn block_distance2(&self, p: Point, bi: usize, bj: usize) -> f64 {
        let bs = BLOCK as f64 * self.spec.cell_m;
        let (x0, y0) = (bi as f64 * bs, bj as f64 * bs);
        let dx = (x0 - p.x).max(p.x - x0 - bs).max(0.0);
        let dy = (y0 - p.y).max(p.y - y0 - bs).max(0.0);
        dx * dx + dy * dy
    }

    /// Distance from `p` to the nearest boundary cell centre within `radius` (None beyond).
    pub fn nearest_obstacle(&self, p: Point, radius: f64) -> Option<f64> {
        let (bi0, bi1, bj0, bj1) = self.blocks_around(p, radius);
        let mut best = f64::INFINITY;
        for bj in bj0..=bj1 {
            for bi in bi0..=bi1 {
                if self.block_distance(p, bi, bj) > radius.min(best) {
                    continue;
                }
                for &c in self.block_boundary(bj * self.bw + bi) {
                    best = best.min((self.center(c) - p).norm());
                }
            }
        }
        (best <= radius).then_some(best)
    }
}

/// Occupied cells with at least one free 4-neighbour, in row-major order (word-parallel).
fn boundary_cells(g: &BitGrid, mut visit: impl FnMut(usize, usize)) {
    let wpr = g.words_per_row;
    // Bits beyond the map's last column, which read as occupied.
    let pad = if g.w.is_multiple_of(64) {
        0
    } else {
        !((1u64 << (g.w % 64)) - 1)
    };
    let pad_of = |k: usize| if k + 1 == wpr { pad } else { 0 };
    let ones = vec![u64::MAX; wpr];
    let mut edge = vec![0u64; wpr];
    for j in 0..g.h {
        let r = g.row(j);
        let up = if j + 1 < g.h { g.row(j + 1) } else { &ones };
        let down = if j > 0 { g.row(j - 1) } else { &ones };
        // The boundary bits of word k: occupied, and not occupied on all four sides (outside
        // the map is occupied).
        let edge_of = |k: usize| {
            let padk = pad_of(k);
            let cur = r[k] | padk;
            let prev = if k > 0 { r[k - 1] } else { u64::MAX };
            let next = if k + 1 < wpr {
                r[k + 1] | pad_of(k + 1)
            } else {
                u64::MAX
            };
            let left = (cur << 1) | (prev >> 63);
            let right = (cur >> 1) | (next << 63);
            (r[k] & !padk) & !(cur & left & right & (up[k] | padk) & (down[k] | padk))
        };
        // The words between the first and the last have both neighbours and no padding: one
        // branch-free pass (a branch per word on whether it is empty, taken and not taken
        // at every obstacle's edge, was slower; generate/world_from_occupancy_moderate_0).
        if wpr > 2 {
            // Slices of one length: no bounds check in the loop.
            let m = wpr - 2;
            let (before, cur, after) = (&r[..m], &r[1..m + 1], &r[2..m + 2]);
            let (up, down, e) = (&up[1..m + 1], &down[1..m + 1], &mut edge[1..m + 1]);
            for i in 0..m {
                let c = cur[i];
                let left = (c << 1) | (before[i] >> 63);
                let right = (c >> 1) | (after[i] << 63);
                e[i] = c & !(left & right & up[i] & down[i]);
            }
        }
        edge[0] = edge_of(0);
        edge[wpr - 1] = edge_of(wpr - 1);
        for (k, &e) in edge.iter().enumerate() {
            let mut b = e;
            while b != 0 {
                visit(k * 64 + b.trailing_zeros() as usize, j);
                b &= b - 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::ceil;
    use crate::raster::rasterize_polygon;

    fn square_world() -> World {
        let spec = WorldSpec {
            width_m: 100.0,
            height_m: 80.0,
            cell_m: 1.0,
        };
        let sq = [[10.0, 10.0], [30.0, 10.0], [30.0, 20.0], [10.0, 20.0]];
        World::from_polygons(spec, [sq.as_slice()])
    }

    #[test]
    fn rasterized_area_and_boundary_match_hand_count() {
        let w = square_world();
        // Centres 10.5..29.5 by 10.5..19.5: 20 x 10 cells.
        assert_eq!(w.obstacle_area_frac, 200.0 / 8000.0);
        assert!(w.blocked(Point::new(15.0, 15.0)));
        assert!(!w.blocked(Point::new(5.0, 15.0)));
        assert!(w.blocked(Point::new(-1.0, 15.0)));
        let boundary: usize = (0..w.bw * w.bh).map(|b| w.block_boundary(b).len()).sum();
        // Square perimeter 2*(20+10)-4 = 56; border ring 2*100 + 2*78 = 356 less its 4 corners,
        // whose neighbours are all wall.
        assert_eq!(boundary, 56 + 352);
        assert_eq!(w.nearest_obstacle(Point::new(40.5, 15.5), 50.0), Some(11.0));
    }

    /// A `w` x `h` grid whose cell `(i, j)` is set when `cells` (repeated) says so.
    fn grid_of(w: usize, h: usize, cells: &[bool]) -> BitGrid {
        let mut g = BitGrid::new(w, h);
        for j in 0..h {
            for i in 0..w {
                if cells[(j * w + i) % cells.len()] {
                    g.set(i, j);
                }
            }
        }
        g
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 100,
            rng_seed: proptest::test_runner::RngSeed::Fixed(5),
            ..proptest::prelude::ProptestConfig::default()
        })]

        /// Boundary cells are the occupied cells with a free 4-neighbour (outside the map
        /// counts as occupied), in row-major order, for widths across word boundaries.
        #[test]
        fn boundary_cells_equal_their_definition(
            w in 1usize..300,
            h in 1usize..12,
            cells in proptest::collection::vec(proptest::bool::weighted(0.55), 1..400),
        ) {
            let g = grid_of(w, h, &cells);
            let mut got = vec![];
            boundary_cells(&g, |i, j| got.push((i, j)));
            let mut want = vec![];
            for j in 0..h as i64 {
                for i in 0..w as i64 {
                    let free = |a: i64, b: i64| !g.get(a, b);
                    if g.get(i, j) && (free(i - 1, j) || free(i + 1, j) || free(i, j - 1) || free(i, j + 1)) {
                        want.push((i as usize, j as usize));
                    }
                }
            }
            proptest::prop_assert_eq!(got, want);
        }

        /// The boundary found from each row's maximal runs is the grid pass's, cell for cell
        /// and in its order, on the same random grids.
        #[test]
        fn boundary_of_runs_equals_the_pass_over_the_grid(
            w in 1usize..300,
            h in 1usize..12,
            cells in proptest::collection::vec(proptest::bool::weighted(0.55), 1..400),
        ) {
            let g = grid_of(w, h, &cells);
            let mut want = vec![];
            boundary_cells(&g, |i, j| want.push((i, j)));
            let row = |j: usize, runs: &mut Vec<(u32, u32)>| {
                for i in 0..w {
                    if !g.get(i as i64, j as i64) {
                        continue;
                    }
                    match runs.last_mut() {
                        Some(r) if r.1 as usize + 1 == i => r.1 = i as u32,
                        _ => runs.push((i as u32, i as u32)),
                    }
                }
            };
            let mut got = vec![];
            boundary_of_runs(w, h, row, |i, j| got.push((i, j)));
            proptest::prop_assert_eq!(got, want);
        }

        /// A world built from its polygons' runs is the world of their drawn grid: the same
        /// occupancy, boundary cells, blocks and centres, for overlapping polygons that touch
        /// the border and stick out of the map.
        #[test]
        fn a_world_from_runs_equals_the_world_from_its_grid(
            polys in proptest::collection::vec(
                proptest::collection::vec((0u32..140, 0u32..100), 3..9),
                0..5,
            ),
        ) {
            let spec = WorldSpec { width_m: 60.0, height_m: 45.0, cell_m: 0.5 };
            let polys: Vec<Vec<[f64; 2]>> = polys
                .iter()
                .map(|p| p.iter().map(|&(x, y)| [x as f64 * 0.5 - 5.0, y as f64 * 0.5 - 2.0]).collect())
                .collect();
            let got = World::from_polygons(spec, polys.iter().map(|p| p.as_slice()));
            let (occ, area) = World::occupancy(spec, polys.iter().map(|p| p.as_slice()));
            let want = World::from_occupancy(spec, occ, area);
            proptest::prop_assert_eq!(&got.occ.bits, &want.occ.bits);
            proptest::prop_assert_eq!(&got.block_start, &want.block_start);
            proptest::prop_assert_eq!(&got.block_cells, &want.block_cells);
            proptest::prop_assert_eq!(&got.block_local, &want.block_local);
            proptest::prop_assert_eq!(&got.boundary_blocks.bits, &want.boundary_blocks.bits);
            let bits = |v: &[Point]| v.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&got.block_centers), bits(&want.block_centers));
            proptest::prop_assert_eq!(got.obstacle_area_frac, want.obstacle_area_frac);
        }

        /// The active-edge rasterizer sets the cells of the loop over every edge per row
        /// that it replaced, for polygons of any shape (self-crossing ones too), with
        /// vertices on the rows' centre lines and horizontal edges among them.
        #[test]
        fn rasterizing_by_active_edges_equals_every_edge_per_row(
            verts in proptest::collection::vec((0u32..80, 0u32..80, proptest::bool::ANY), 3..14),
        ) {
            // Half of the coordinates on the half-cell lattice: exact ties with row centres.
            let poly: Vec<[f64; 2]> = verts
                .iter()
                .map(|&(x, y, snap)| match snap {
                    true => [x as f64 * 0.5, y as f64 * 0.5],
                    false => [x as f64 * 0.37 + 0.011, y as f64 * 0.41 + 0.007],
                })
                .collect();
            let (w, h) = (45, 40);
            let mut got = BitGrid::new(w, h);
            let added = rasterize_polygon(&mut got, &poly, 1.0);
            let mut want = BitGrid::new(w, h);
            for j in 0..h {
                let y = j as f64 + 0.5;
                let mut xs = vec![];
                let mut a = *poly.last().unwrap();
                for &b in &poly {
                    if (a[1] > y) != (b[1] > y) {
                        xs.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
                    }
                    a = b;
                }
                xs.sort_unstable_by(f64::total_cmp);
                for p in xs.chunks_exact(2) {
                    let i0 = ceil(p[0] - 0.5).max(0.0);
                    let i1 = floor(p[1] - 0.5).min(w as f64 - 1.0);
                    if i1 >= i0 {
                        want.set_span(j, i0 as usize, i1 as usize);
                    }
                }
            }
            proptest::prop_assert_eq!(&got.bits, &want.bits);
            proptest::prop_assert_eq!(added, want.count());
        }

        /// The cells newly set by overlapping spans and polygons, summed, are the grid's
        /// count: the obstacle area a draw is judged by.
        #[test]
        fn newly_set_cells_sum_to_the_count(
            w in 1usize..300,
            spans in proptest::collection::vec((0usize..4, 0usize..300, 0usize..300), 1..40),
            squares in proptest::collection::vec((0.0f64..300.0, 0.0f64..4.0, 1.0f64..150.0), 0..6),
        ) {
            let mut g = BitGrid::new(w, 4);
            let mut added = 0;
            for (j, a, b) in spans {
                let (i0, i1) = (a.min(b) % w, a.max(b) % w);
                added += g.set_span(j, i0.min(i1), i0.max(i1));
            }
            for (x, y, side) in squares {
                let sq = [[x, y], [x + side, y], [x + side, y + side], [x, y + side]];
                added += rasterize_polygon(&mut g, &sq, 1.0);
            }
            proptest::prop_assert_eq!(added, g.count());
        }
    }

    #[test]
    fn boundary_blocks_are_the_blocks_holding_boundary_cells_in_loop_order() {
        // A map wider than 64 blocks, so that block rows span words.
        let spec = WorldSpec {
            width_m: 1100.0,
            height_m: 300.0,
            cell_m: 1.0,
        };
        let polys = [
            [[10.0, 10.0], [30.0, 10.0], [30.0, 20.0], [10.0, 20.0]],
            [
                [500.0, 100.0],
                [1060.0, 100.0],
                [1060.0, 140.0],
                [500.0, 140.0],
            ],
        ];
        let w = World::from_polygons(spec, polys.iter().map(|p| p.as_slice()));
        assert!(w.bw > 64);
        for range in [
            (0, w.bw - 1, 0, w.bh - 1),
            (3, w.bw - 1, 2, 9),
            (64, 64, 0, 5),
            (30, 67, 6, 8),
        ] {
            let (bi0, bi1, bj0, bj1) = range;
            let mut want = vec![];
            for bj in bj0..=bj1 {
                for bi in bi0..=bi1 {
                    if !w.block_boundary(bj * w.bw + bi).is_empty() {
                        want.push((bi, bj));
                    }
                }
            }
            let mut got = vec![];
            w.for_each_boundary_block(range, |bi, bj| got.push((bi, bj)));
            assert!(!want.is_empty());
            assert_eq!(got, want, "{range:?}");
        }
    }

    #[test]
    fn segment_traversal_covers_vertical_and_diagonal_segments() {
        let mut cells = vec![];
        for_each_cell_on_segment((2.5, 1.5), (2.5, 5.5), |i, j| cells.push((i, j)));
        assert_eq!(cells, vec![(2, 1), (2, 2), (2, 3), (2, 4), (2, 5)]);
        let mut cells = vec![];
        for_each_cell_on_segment((0.5, 0.5), (3.5, 2.5), |i, j| cells.push((i, j)));
        assert_eq!(cells.first(), Some(&(0, 0)));
        assert_eq!(cells.last(), Some(&(3, 2)));
        // 4-connected: each step changes one coordinate by one.
        for w in cells.windows(2) {
            assert_eq!((w[1].0 - w[0].0).abs() + (w[1].1 - w[0].1).abs(), 1);
        }
        // The predicate form visits the same cells in order and stops at the first refusal.
        let mut seen = vec![];
        let all = all_cells_on_segment((0.5, 0.5), (3.5, 2.5), |i, j| {
            seen.push((i, j));
            (i, j) != cells[3]
        });
        assert!(!all);
        assert_eq!(seen, cells[..4]);
        assert!(all_cells_on_segment((0.5, 0.5), (3.5, 2.5), |_, _| true));
    }
}

//! Polygons rasterized by cell centres, as runs of cells in rows. The generator judges a draw
//! by the cells its obstacles cover, overlaps once; [`Spans`] counts them from the runs alone,
//! so that a draw it rejects is never drawn into a grid (3500 x 3500 cells on the study's maps).

use crate::grid::BitGrid;
use crate::math::{ceil, floor};

/// Calls `span(j, i0, i1)` for each run `i0..=i1` of cells of row `j` of a `w` x `h` grid
/// whose centres `vertices` cover (even-odd rule), rows in increasing order and a row's runs
/// left to right. Runs of one row may touch or overlap where the outline does.
pub fn polygon_spans(
    vertices: &[[f64; 2]],
    cell: f64,
    w: usize,
    h: usize,
    mut span: impl FnMut(usize, usize, usize),
) {
    let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vertices {
        ymin = ymin.min(v[1]);
        ymax = ymax.max(v[1]);
    }
    let j0 = (ceil(ymin / cell - 0.5).max(0.0)) as usize;
    let j1 = floor(ymax / cell - 0.5).min(h as f64 - 1.0);
    if j1 < 0.0 {
        return;
    }
    let Some(&last) = vertices.last() else {
        return;
    };
    let mut xs: Vec<f64> = Vec::with_capacity(8);
    // Each edge from the vertex before, as (lower y, upper y, from, to), by lower y: a row
    // at `y` crosses the edge when `lower <= y < upper` (exactly one end above it), so the
    // rows visit only the edges they cross (a row of a tall polygon crosses two of its
    // ten or so). The crossings are sorted, so the order of the edges does not matter.
    let mut edges: Vec<(f64, f64, [f64; 2], [f64; 2])> = Vec::with_capacity(vertices.len());
    let mut a = last;
    for &b in vertices {
        if a[1] != b[1] {
            edges.push((a[1].min(b[1]), a[1].max(b[1]), a, b));
        }
        a = b;
    }
    edges.sort_unstable_by(|e, f| e.0.total_cmp(&f.0));
    let mut active: Vec<(f64, [f64; 2], [f64; 2])> = Vec::with_capacity(edges.len());
    let mut next = 0;
    // The lowest upper end of the active edges: rows below it retire none.
    let mut retire = f64::NEG_INFINITY;
    // Whether the last row's crossings hold for this one: the same active edges, all of
    // them vertical. A vertical edge crosses every row at `a + (y - ay) * 0 / dy`, which is
    // `a` itself (or a zero of the other sign, which rounds to the same cells), so the runs
    // repeat. The study's rectangles and C shapes are made of such edges.
    let mut repeat = false;
    let mut runs: Vec<(usize, usize)> = Vec::with_capacity(4);
    for j in j0..=(j1 as usize) {
        let y = (j as f64 + 0.5) * cell;
        let mut changed = false;
        while next < edges.len() && edges[next].0 <= y {
            let (_, upper, a, b) = edges[next];
            active.push((upper, a, b));
            next += 1;
            changed = true;
        }
        if changed || retire <= y {
            let before = active.len();
            active.retain(|e| e.0 > y);
            changed |= active.len() != before;
            retire = active.iter().fold(f64::INFINITY, |m, e| m.min(e.0));
        }
        if changed {
            repeat = false;
        }
        if !repeat {
            xs.clear();
            for &(_, a, b) in &active {
                xs.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
            }
            if xs.len() == 2 {
                // The common case, ordered without a call into the sort.
                if xs[0].total_cmp(&xs[1]).is_gt() {
                    xs.swap(0, 1);
                }
            } else {
                xs.sort_unstable_by(f64::total_cmp);
            }
            runs.clear();
            for pair in xs.chunks_exact(2) {
                let i0 = ceil(pair[0] / cell - 0.5).max(0.0);
                let i1 = floor(pair[1] / cell - 0.5).min(w as f64 - 1.0);
                if i1 >= i0 {
                    runs.push((i0 as usize, i1 as usize));
                }
            }
            repeat = active.iter().all(|&(_, a, b)| a[0] == b[0]);
        }
        for &(i0, i1) in &runs {
            span(j, i0, i1);
        }
    }
}

/// Rasterizes a polygon by cell centres (even-odd rule) into `grid`; returns how many of its
/// cells were not set before.
pub fn rasterize_polygon(grid: &mut BitGrid, vertices: &[[f64; 2]], cell: f64) -> u64 {
    let mut added = 0;
    let (w, h) = (grid.w, grid.h);
    polygon_spans(vertices, cell, w, h, |j, i0, i1| {
        added += grid.set_span(j, i0, i1)
    });
    added
}

/// The working lists of [`Spans::of`].
#[derive(Default)]
struct Scratch {
    raw: Vec<(u32, u32, u32)>,
    start: Vec<u32>,
    fill: Vec<u32>,
    runs: Vec<(u32, u32)>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The runs of cells of a set of polygons on a `w` x `h` grid, by row, and the number of
/// cells they cover (overlapping runs and polygons once), known before any grid is drawn.
#[derive(Debug, Clone)]
pub struct Spans {
    w: usize,
    h: usize,
    /// Row `j`'s maximal runs are `runs[start[j]..start[j + 1]]`, as `(i0, i1)` left to right.
    start: Vec<u32>,
    runs: Vec<(u32, u32)>,
    cells: u64,
}

impl Spans {
    /// The runs of `polys` rasterized with square cells of side `cell`.
    pub fn of<'a>(
        w: usize,
        h: usize,
        cell: f64,
        polys: impl IntoIterator<Item = &'a [[f64; 2]]>,
    ) -> Spans {
        // The working lists are kept per thread: made afresh for every draw, they changed
        // where the allocator put the world built after them, which then came from fresh
        // pages for every environment (a page fault every 4 kB; docs/performance.md).
        SCRATCH.with_borrow_mut(|s| {
            s.raw.clear();
            for p in polys {
                polygon_spans(p, cell, w, h, |j, i0, i1| {
                    s.raw.push((j as u32, i0 as u32, i1 as u32))
                });
            }
            Spans::merged(w, h, s)
        })
    }

    /// The maximal runs of each row from the runs in `s.raw`.
    fn merged(w: usize, h: usize, s: &mut Scratch) -> Spans {
        // Bucketed by row (a counting sort); the few runs of a row are then sorted by start.
        let Scratch {
            raw,
            start,
            fill,
            runs,
        } = s;
        start.clear();
        start.resize(h + 1, 0);
        for &(j, _, _) in raw.iter() {
            start[j as usize + 1] += 1;
        }
        for j in 1..start.len() {
            start[j] += start[j - 1];
        }
        fill.clear();
        fill.extend_from_slice(start);
        runs.clear();
        runs.resize(raw.len(), (0, 0));
        for &(j, i0, i1) in raw.iter() {
            runs[fill[j as usize] as usize] = (i0, i1);
            fill[j as usize] += 1;
        }
        // Each row's runs merged where they overlap or touch: the row's maximal runs.
        let mut merged: Vec<(u32, u32)> = Vec::with_capacity(raw.len());
        let mut row_start = Vec::with_capacity(h + 1);
        row_start.push(0u32);
        for j in 0..h {
            let row = &mut runs[start[j] as usize..start[j + 1] as usize];
            if row.len() > 1 {
                row.sort_unstable();
            }
            let first = merged.len();
            for &(i0, i1) in row.iter() {
                let n = merged.len();
                if n > first && i0 <= merged[n - 1].1 + 1 {
                    merged[n - 1].1 = merged[n - 1].1.max(i1);
                } else {
                    merged.push((i0, i1));
                }
            }
            row_start.push(merged.len() as u32);
        }
        let cells = merged.iter().map(|&(i0, i1)| u64::from(i1 - i0 + 1)).sum();
        Spans {
            w,
            h,
            start: row_start,
            runs: merged,
            cells,
        }
    }

    /// Row `j`'s maximal runs of covered cells `(i0, i1)`, inclusive, left to right.
    pub fn row(&self, j: usize) -> &[(u32, u32)] {
        &self.runs[self.start[j] as usize..self.start[j + 1] as usize]
    }

    /// Row `j`'s maximal runs with the cells of a border ring around the grid (the whole of
    /// the first and last rows, the first and last cell of the others), into `out`.
    pub fn row_with_border(&self, j: usize, out: &mut Vec<(u32, u32)>) {
        let last = self.w.saturating_sub(1) as u32;
        if j == 0 || j + 1 == self.h {
            out.push((0, last));
            return;
        }
        let mut add = |(a, b): (u32, u32)| match out.last_mut() {
            Some(r) if a <= r.1 + 1 => r.1 = r.1.max(b),
            _ => out.push((a, b)),
        };
        add((0, 0));
        self.row(j).iter().for_each(|&r| add(r));
        add((last, last));
    }

    /// The cells covered, each once.
    pub fn cells(&self) -> u64 {
        self.cells
    }

    /// Sets the covered cells of `grid` (of this size).
    pub fn draw(&self, grid: &mut BitGrid) {
        assert_eq!(
            (grid.w, grid.h),
            (self.w, self.h),
            "spans drawn on another grid"
        );
        for j in 0..self.h {
            for &(i0, i1) in self.row(j) {
                grid.fill_span(j, i0 as usize, i1 as usize);
            }
        }
    }
}

/// The occupied cells with a free 4-neighbour (outside the map counts as occupied), row by
/// row and left to right, found from each row's maximal runs of occupied cells (`row(j,
/// runs)` fills `runs`, left to right): a row's boundary is its runs less their inside, the
/// cells whose row neighbours are in the run and whose column neighbours are occupied too.
/// A few interval operations a row instead of a pass over its words.
pub(crate) fn boundary_of_runs(
    w: usize,
    h: usize,
    mut row: impl FnMut(usize, &mut Vec<(u32, u32)>),
    mut visit: impl FnMut(usize, usize),
) {
    if w == 0 || h == 0 {
        return;
    }
    let last = (w - 1) as u32;
    let full = [(0u32, last)];
    let mut down: Vec<(u32, u32)> = full.to_vec();
    let mut cur = Vec::new();
    row(0, &mut cur);
    let mut up = Vec::new();
    let (mut eroded, mut both, mut inside) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..h {
        up.clear();
        if j + 1 < h {
            row(j + 1, &mut up);
        } else {
            up.extend_from_slice(&full);
        }
        // A run's end cells have a free row neighbour, except at the map's sides.
        eroded.clear();
        eroded.extend(cur.iter().filter_map(|&(a, b)| {
            let a = if a == 0 { 0 } else { a + 1 };
            let b = if b == last { b } else { b.checked_sub(1)? };
            (a <= b).then_some((a, b))
        }));
        intersect(&eroded, &up, &mut both);
        intersect(&both, &down, &mut inside);
        // `inside` lies within the runs: each run's cells outside it are its boundary.
        let mut p = 0;
        for &(a, b) in &cur {
            let mut i = a;
            loop {
                while p < inside.len() && inside[p].1 < i {
                    p += 1;
                }
                match inside.get(p) {
                    Some(&(c, d)) if c <= b => {
                        for k in i..c {
                            visit(k as usize, j);
                        }
                        i = d + 1;
                        p += 1;
                        if i > b {
                            break;
                        }
                    }
                    _ => {
                        for k in i..=b {
                            visit(k as usize, j);
                        }
                        break;
                    }
                }
            }
        }
        std::mem::swap(&mut down, &mut cur);
        std::mem::swap(&mut cur, &mut up);
    }
}

/// The intersection of two lists of disjoint inclusive intervals, each left to right.
fn intersect(a: &[(u32, u32)], b: &[(u32, u32)], out: &mut Vec<(u32, u32)>) {
    out.clear();
    let (mut i, mut k) = (0, 0);
    while i < a.len() && k < b.len() {
        let (lo, hi) = (a[i].0.max(b[k].0), a[i].1.min(b[k].1));
        if lo <= hi {
            out.push((lo, hi));
        }
        if a[i].1 < b[k].1 {
            i += 1;
        } else {
            k += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// The runs count and draw what rasterizing the polygons one by one into a grid sets,
        /// for overlapping polygons of any shape (self-crossing ones, vertices on the rows'
        /// centre lines and runs that touch among them) and for grids they stick out of.
        #[test]
        fn spans_count_and_draw_what_rasterizing_sets(
            polys in proptest::collection::vec(
                proptest::collection::vec((0u32..90, 0u32..90, proptest::bool::ANY), 3..10),
                0..6,
            ),
            (w, h) in (1usize..50, 1usize..45),
        ) {
            let polys: Vec<Vec<[f64; 2]>> = polys
                .iter()
                .map(|p| {
                    p.iter()
                        .map(|&(x, y, snap)| match snap {
                            true => [x as f64 * 0.5, y as f64 * 0.5],
                            false => [x as f64 * 0.53 + 0.011, y as f64 * 0.47 + 0.007],
                        })
                        .collect()
                })
                .collect();
            let mut want = BitGrid::new(w, h);
            let mut added = 0;
            for p in &polys {
                added += rasterize_polygon(&mut want, p, 1.0);
            }
            let spans = Spans::of(w, h, 1.0, polys.iter().map(|p| p.as_slice()));
            let mut got = BitGrid::new(w, h);
            spans.draw(&mut got);
            proptest::prop_assert_eq!(spans.cells(), added);
            proptest::prop_assert_eq!(spans.cells(), want.count());
            for j in 0..h as i64 {
                for i in 0..w as i64 {
                    proptest::prop_assert_eq!(got.get(i, j), want.get(i, j), "cell {} {}", i, j);
                }
            }
        }
    }

    #[test]
    fn two_overlapping_squares_cover_their_union_once() {
        let a = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let b = [[5.0, 5.0], [15.0, 5.0], [15.0, 15.0], [5.0, 15.0]];
        let s = Spans::of(20, 20, 1.0, [a.as_slice(), b.as_slice()]);
        // 100 + 100 cells, 25 of them shared.
        assert_eq!(s.cells(), 175);
    }
}

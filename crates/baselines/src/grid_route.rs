//! The exact any-angle shortest path on a grid map, and the 8-connected octile optimum that
//! Moving AI's `.scen` files give, as its check.
//!
//! The blocked region is the union of the blocked cells; its boundary is traced into the
//! region's convex corners: grid points with exactly one blocked cell among the four around
//! them. A shortest path among polygons bends only at convex vertices, so the path is a
//! shortest path in the visibility graph of the start, the goal and those corners. The graph
//! is searched by A* with the Euclidean heuristic, and only over the sparse visibility graph:
//! an edge is used only if it is tangent to the corner's blocked cell at both ends, and it
//! leaves a corner only on the side its blocked cell lies (a path that bends at a corner
//! wraps it). The octile path pulled taut bounds the search from above, so a corner whose
//! `g + |uv| + h(v)` exceeds it is never tried.
//!
//! Geometry is exact: points are kept in doubled integer cell coordinates (corners even,
//! cell centres odd) and line of sight walks the cells a segment crosses with integer
//! comparisons. A segment may touch a blocked cell's corner or run along its side, but never
//! enters a blocked cell, never runs between two blocked cells that share a side, and never
//! passes between two blocked cells that touch only at a corner.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use fuzzypilot_sim::astar::{AStar, Grid8, Length};
use fuzzypilot_sim::maps::GridMap;

/// An any-angle route on a grid map, in cell units (x right, y up; cell `(i, j)` spans
/// `[i, i+1] x [j, j+1]`).
#[derive(Debug, Clone, PartialEq)]
pub struct GridRoute {
    /// Start, the corners it bends at, goal.
    pub points: Vec<[f64; 2]>,
    /// Its length (cells).
    pub length: f64,
    /// The 8-connected octile optimum between the same cell centres (cells).
    pub octile: f64,
}

#[derive(Clone, Copy, PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // A min-heap on f, ties by index (deterministic).
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The octile length between the centres of two free cells: 8-connected moves of cost 1 and
/// √2, a diagonal move only when both cells beside it are free (Moving AI's rule). None when
/// the goal cannot be reached.
pub fn octile_length(map: &GridMap, start: (usize, usize), goal: (usize, usize)) -> Option<f64> {
    octile_path(map, start, goal).map(|(len, _)| len)
}

/// A map's free cells as the grid A* sees them: steps of 1 and √2 towards `goal`.
struct Octile<'a> {
    map: &'a GridMap,
    goal: (usize, usize),
}

impl Grid8 for Octile<'_> {
    type Cost = Length;
    fn size(&self) -> (usize, usize) {
        (self.map.width, self.map.height)
    }
    fn enterable(&self, i: i64, j: i64, _: usize) -> bool {
        !self.map.is_blocked(i, j)
    }
    fn step(&self, _: usize, diagonal: bool) -> Length {
        Length(if diagonal {
            std::f64::consts::SQRT_2
        } else {
            1.0
        })
    }
    fn heuristic(&self, n: usize, _: usize) -> Length {
        let (i, j) = (n % self.map.width, n / self.map.width);
        let (dx, dy) = (
            i.abs_diff(self.goal.0) as f64,
            j.abs_diff(self.goal.1) as f64,
        );
        Length(dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
    }
}

/// [`octile_length`] with the path's cells, start first.
fn octile_path(
    map: &GridMap,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<(f64, Vec<(usize, usize)>)> {
    if map.is_blocked(start.0 as i64, start.1 as i64)
        || map.is_blocked(goal.0 as i64, goal.1 as i64)
    {
        return None;
    }
    let w = map.width;
    let grid = Octile { map, goal };
    let (len, cells) =
        AStar::new(w * map.height).search(&grid, start.1 * w + start.0, goal.1 * w + goal.0)?;
    Some((len.0, cells.into_iter().map(|c| (c % w, c / w)).collect()))
}

/// Is the segment between two points in doubled cell coordinates free (see the module docs)?
pub fn line_of_sight(map: &GridMap, a: (i64, i64), b: (i64, i64)) -> bool {
    let (fx, fy) = (b.0 < a.0, b.1 < a.1);
    // Mirror so that the segment runs towards +x, +y; `cell` maps mirrored indices back.
    let cell = |ci: i64, cj: i64| {
        let i = if fx { -ci - 1 } else { ci };
        let j = if fy { -cj - 1 } else { cj };
        map.is_blocked(i, j)
    };
    let (ax, ay) = (if fx { -a.0 } else { a.0 }, if fy { -a.1 } else { a.1 });
    let (dx, dy) = ((b.0 - a.0).abs(), (b.1 - a.1).abs());
    match (dx, dy) {
        (0, 0) => true,
        (_, 0) => along_axis(ax, ay, dx, &cell),
        (0, _) => along_axis(ay, ax, dy, &|u, v| cell(v, u)),
        _ => {
            let (mut ci, mut cj) = (ax.div_euclid(2), ay.div_euclid(2));
            if cell(ci, cj) {
                return false;
            }
            let (mut kx, mut my) = (2 * (ci + 1), 2 * (cj + 1));
            let end = dx * dy;
            loop {
                // The next vertical and horizontal grid lines, as times scaled by dx * dy.
                let (nx, ny) = ((kx - ax) * dy, (my - ay) * dx);
                if nx >= end && ny >= end {
                    return true;
                }
                match nx.cmp(&ny) {
                    Ordering::Less => {
                        ci += 1;
                        kx += 2;
                    }
                    Ordering::Greater => {
                        cj += 1;
                        my += 2;
                    }
                    Ordering::Equal => {
                        // Through a grid point: not between two cells touching at it.
                        if cell(ci + 1, cj) && cell(ci, cj + 1) {
                            return false;
                        }
                        ci += 1;
                        cj += 1;
                        kx += 2;
                        my += 2;
                    }
                }
                if cell(ci, cj) {
                    return false;
                }
            }
        }
    }
}

/// A segment from `u0` to `u0 + du` (du > 0) along the axis `u`, at `v` across it;
/// `cell(cu, cv)`.
fn along_axis(u0: i64, v: i64, du: i64, cell: &impl Fn(i64, i64) -> bool) -> bool {
    let (c0, c1) = (u0.div_euclid(2), (u0 + du + 1).div_euclid(2) - 1);
    if v.rem_euclid(2) == 1 {
        // Through the cells of one row.
        let cv = v.div_euclid(2);
        return (c0..=c1).all(|cu| !cell(cu, cv));
    }
    // Along a grid line between two rows: never with blocked cells on both sides, along a
    // side or at a grid point passed.
    let (lo, hi) = (v / 2 - 1, v / 2);
    if (c0..=c1).any(|cu| cell(cu, lo) && cell(cu, hi)) {
        return false;
    }
    let mut k = u0.div_euclid(2) + 1;
    while 2 * k < u0 + du {
        if 2 * k > u0 && (cell(k - 1, lo) || cell(k, lo)) && (cell(k - 1, hi) || cell(k, hi)) {
            return false;
        }
        k += 1;
    }
    true
}

/// The exact any-angle shortest path between the centres of two free cells, with the octile
/// optimum beside it. None when the goal cannot be reached.
///
/// ```
/// use fuzzypilot_baselines::any_angle_path;
/// use fuzzypilot_sim::maps::parse_movingai;
/// let m = parse_movingai("a.map".as_ref(), "type octile\nheight 3\nwidth 5\nmap\n.....\n..@..\n.....\n").unwrap();
/// let r = any_angle_path(&m, (0, 1), (4, 1)).unwrap();
/// // Around the middle cell's two corners on one side: start, (2, 2), (3, 2), goal.
/// assert_eq!(r.points.len(), 4);
/// assert!(r.length < r.octile && r.length > 4.0);
/// ```
pub fn any_angle_path(
    map: &GridMap,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<GridRoute> {
    let (octile, cells) = octile_path(map, start, goal)?;
    let s = (2 * start.0 as i64 + 1, 2 * start.1 as i64 + 1);
    let t = (2 * goal.0 as i64 + 1, 2 * goal.1 as i64 + 1);
    let half = |p: (i64, i64)| [p.0 as f64 / 2.0, p.1 as f64 / 2.0];
    let dist =
        |a: (i64, i64), b: (i64, i64)| (((b.0 - a.0).pow(2) + (b.1 - a.1).pow(2)) as f64).sqrt();
    if line_of_sight(map, s, t) {
        return Some(GridRoute {
            points: vec![half(s), half(t)],
            length: dist(s, t) / 2.0,
            octile,
        });
    }
    // The bound: the octile path pulled taut (each point joined to the farthest later one in
    // sight, walking forward) is a free any-angle path no longer than the octile one, and
    // much tighter; it shrinks the ellipse of candidate corners. Doubled, with slack for
    // rounding.
    let centre = |(i, j): (usize, usize)| (2 * i as i64 + 1, 2 * j as i64 + 1);
    let mut pulled = 0.0;
    let mut anchor = centre(cells[0]);
    let mut last = anchor;
    for &c in &cells[1..] {
        let p = centre(c);
        if !line_of_sight(map, anchor, p) {
            pulled += dist(anchor, last);
            anchor = last;
        }
        last = p;
    }
    pulled += dist(anchor, last);
    let ub = pulled.min(2.0 * octile) * (1.0 + 1e-12) + 1e-9;
    // Nodes: start, goal, then the convex corners inside the ellipse the bound allows, with
    // the quadrant (sx, sy) of their one blocked cell.
    let mut pos: Vec<(i64, i64)> = vec![s, t];
    let mut quad: Vec<(i8, i8)> = vec![(0, 0), (0, 0)];
    for j in 1..map.height as i64 {
        for i in 1..map.width as i64 {
            let cells = [
                (i - 1, j - 1, -1, -1),
                (i, j - 1, 1, -1),
                (i - 1, j, -1, 1),
                (i, j, 1, 1),
            ];
            let mut n = 0;
            let mut q = (0, 0);
            for (ci, cj, sx, sy) in cells {
                if map.is_blocked(ci, cj) {
                    n += 1;
                    q = (sx, sy);
                }
            }
            let p = (2 * i, 2 * j);
            if n == 1 && dist(s, p) + dist(p, t) <= ub {
                pos.push(p);
                quad.push(q);
            }
        }
    }
    let n = pos.len();
    // A line through a corner along d is tangent to its blocked cell unless d or -d points
    // strictly into the cell's quadrant.
    let tangent = |k: usize, d: (i64, i64)| {
        let (sx, sy) = (quad[k].0 as i64, quad[k].1 as i64);
        (sx == 0) || !((d.0 * sx > 0 && d.1 * sy > 0) || (d.0 * sx < 0 && d.1 * sy < 0))
    };
    let h: Vec<f64> = pos.iter().map(|&p| dist(p, t)).collect();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut closed = vec![false; n];
    let mut heap = BinaryHeap::new();
    g[0] = 0.0;
    heap.push(Entry(h[0], 0));
    while let Some(Entry(_, u)) = heap.pop() {
        let u = u as usize;
        if closed[u] {
            continue;
        }
        closed[u] = true;
        if u == 1 {
            break;
        }
        // A shortest path that bends at a corner turns around the corner's blocked cell:
        // the turn parent -> u -> v goes the way the cell lies (taut paths; straight is
        // allowed).
        let turn = if parent[u] != u32::MAX && u >= 2 {
            let pp = pos[parent[u] as usize];
            let a = (pos[u].0 - pp.0, pos[u].1 - pp.1);
            let cell = (pos[u].0 + quad[u].0 as i64, pos[u].1 + quad[u].1 as i64);
            let side = a.0 * (cell.1 - pos[u].1) - a.1 * (cell.0 - pos[u].0);
            Some((a, side.signum()))
        } else {
            None
        };
        for v in 1..n {
            if closed[v] {
                continue;
            }
            let d = (pos[v].0 - pos[u].0, pos[v].1 - pos[u].1);
            if !(tangent(u, d) && tangent(v, d)) {
                continue;
            }
            if let Some((a, side)) = turn {
                let c = (a.0 * d.1 - a.1 * d.0).signum();
                if c != 0 && c != side {
                    continue;
                }
            }
            let ng = g[u] + dist(pos[u], pos[v]);
            if ng >= g[v] || ng + h[v] > ub {
                continue;
            }
            if !line_of_sight(map, pos[u], pos[v]) {
                continue;
            }
            g[v] = ng;
            parent[v] = u as u32;
            heap.push(Entry(ng + h[v], v as u32));
        }
    }
    if !g[1].is_finite() {
        // Unreachable by the exact search within the bound: cannot happen when the octile
        // path exists (its corners bound a path at least as short), but never loop.
        return None;
    }
    let mut pts = vec![half(pos[1])];
    let mut k = 1;
    while parent[k] != u32::MAX {
        k = parent[k] as usize;
        pts.push(half(pos[k]));
    }
    pts.reverse();
    Some(GridRoute {
        points: pts,
        length: g[1] / 2.0,
        octile,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzypilot_sim::maps::parse_movingai;

    fn map(rows: &[&str]) -> GridMap {
        let text = format!(
            "type octile\nheight {}\nwidth {}\nmap\n{}\n",
            rows.len(),
            rows[0].len(),
            rows.join("\n")
        );
        parse_movingai("t.map".as_ref(), &text).unwrap()
    }

    #[test]
    fn line_of_sight_touches_corners_and_sides_but_never_squeezes() {
        // j counts from the bottom: the top row is j = 3.
        let m = map(&["....", ".@..", "..@.", "...."]);
        // Cells (1, 2) and (2, 1) touch at the grid point (2, 2) = doubled (4, 4).
        assert!(
            !line_of_sight(&m, (1, 1), (7, 7)),
            "squeezed between corner-touching cells"
        );
        assert!(
            !line_of_sight(&m, (0, 4), (8, 4)),
            "slid through the pinch along a grid line"
        );
        // Through the top-right corner of cell (1, 2) with only that cell blocked there: a
        // touch, allowed.
        assert!(line_of_sight(&m, (2, 8), (6, 4)));
        assert!(line_of_sight(&m, (0, 2), (8, 2)), "along a free row's line");
        assert!(
            line_of_sight(&m, (2, 6), (2, 4)),
            "along the side of a blocked cell"
        );
        assert!(!line_of_sight(&m, (1, 5), (5, 5)), "through a blocked cell");
        // Symmetric in its ends.
        for (a, b) in [
            ((1, 1), (7, 7)),
            ((0, 4), (8, 4)),
            ((1, 5), (5, 5)),
            ((1, 7), (7, 1)),
        ] {
            assert_eq!(
                line_of_sight(&m, a, b),
                line_of_sight(&m, b, a),
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn between_two_blocks_sharing_a_side_is_not_free() {
        let m = map(&["...", ".@.", ".@.", "..."]);
        // The vertical line x = 1 (doubled 2) runs along the left side of both cells: free.
        assert!(line_of_sight(&m, (2, 0), (2, 8)));
        let m2 = map(&["....", ".@@.", "...."]);
        // Between (1, 1) and (2, 1) along x = 2 (doubled 4): both sides blocked.
        assert!(!line_of_sight(&m2, (4, 0), (4, 6)));
    }

    #[test]
    fn the_any_angle_path_is_between_the_straight_line_and_the_octile_path() {
        let m = map(&[
            "..........",
            "...@@@....",
            "...@......",
            "...@..@@@.",
            "......@...",
            "..........",
        ]);
        for (s, g) in [
            ((0, 0), (9, 5)),
            ((0, 5), (9, 0)),
            ((4, 2), (8, 4)),
            ((0, 2), (9, 2)),
        ] {
            let r = any_angle_path(&m, s, g).unwrap();
            let straight =
                ((g.0 as f64 - s.0 as f64).powi(2) + (g.1 as f64 - s.1 as f64).powi(2)).sqrt();
            assert!(
                r.length <= r.octile + 1e-9,
                "{s:?} {g:?}: {} > {}",
                r.length,
                r.octile
            );
            assert!(r.length >= straight - 1e-9);
            for w in r.points.windows(2) {
                let a = ((2.0 * w[0][0]) as i64, (2.0 * w[0][1]) as i64);
                let b = ((2.0 * w[1][0]) as i64, (2.0 * w[1][1]) as i64);
                assert!(line_of_sight(&m, a, b));
            }
        }
    }
}

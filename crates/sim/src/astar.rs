//! The one 8-connected grid A* of the project: the FLC's route extension searches its
//! planning grid with it, and the map routes search a map's cells (the octile path that bounds
//! the exact any-angle search). A diagonal step is taken only when both cells beside it may
//! be entered, so no path squeezes between two cells that touch at a corner (Moving AI's
//! rule). What a cell costs and which cells may be entered is the grid's: [`Grid8`].

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::ops::Add;

/// A path cost: whole steps (`u32`) or lengths ([`Length`]). Ordered totally, so that the
/// search is deterministic.
pub trait Cost: Copy + Ord + Add<Output = Self> + Default {}
impl Cost for u32 {}

/// A length in cells, ordered by `f64::total_cmp`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Length(pub f64);
impl Eq for Length {}
impl Ord for Length {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0)
    }
}
impl PartialOrd for Length {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Add for Length {
    type Output = Length;
    fn add(self, o: Length) -> Length {
        Length(self.0 + o.0)
    }
}
impl Cost for Length {}

/// A grid of `width x height` cells (cell `(i, j)` is index `j * width + i`) that A* searches.
pub trait Grid8 {
    /// The cost type.
    type Cost: Cost;
    /// Width and height in cells.
    fn size(&self) -> (usize, usize);
    /// May a path to `target` enter cell `(i, j)`? Called for cells off the grid too.
    fn enterable(&self, i: i64, j: i64, target: usize) -> bool;
    /// The cost of a step into cell `n`, straight or diagonal.
    fn step(&self, n: usize, diagonal: bool) -> Self::Cost;
    /// A consistent lower bound of the cost from `n` to `target`.
    fn heuristic(&self, n: usize, target: usize) -> Self::Cost;
}

/// The search's scratch, reused across searches of grids of one size (nothing is cleared
/// between searches: a cell's cost is valid only when stamped with the current search).
#[derive(Debug, Clone, Default)]
pub struct AStar<C> {
    g: Vec<C>,
    parent: Vec<u32>,
    visit: Vec<u32>,
    search: u32,
    heap: BinaryHeap<Reverse<(C, C, u32)>>,
}

const MOVES: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

impl<C: Cost> AStar<C> {
    /// Scratch for grids of `cells` cells.
    pub fn new(cells: usize) -> AStar<C> {
        AStar {
            g: vec![C::default(); cells],
            parent: vec![0; cells],
            visit: vec![0; cells],
            search: 0,
            heap: BinaryHeap::new(),
        }
    }

    /// The cheapest path from `s` to `t`: its cost and its cells, start first; None when `t`
    /// cannot be reached. Ties go to the entry of lower heuristic, then lower index.
    pub fn search<G: Grid8<Cost = C>>(
        &mut self,
        grid: &G,
        s: usize,
        t: usize,
    ) -> Option<(C, Vec<usize>)> {
        let (w, h) = grid.size();
        if self.g.len() != w * h {
            *self = AStar::new(w * h);
        }
        self.search += 1;
        let id = self.search;
        self.heap.clear();
        self.g[s] = C::default();
        self.visit[s] = id;
        let h0 = grid.heuristic(s, t);
        self.heap.push(Reverse((h0, h0, s as u32)));
        while let Some(Reverse((f, hc, c))) = self.heap.pop() {
            let c = c as usize;
            // An entry left behind by a cheaper one. The heuristic is consistent, so a cell's
            // first current entry is final: nothing needs marking closed.
            if f > self.g[c] + hc {
                continue;
            }
            if c == t {
                return Some((self.g[t], self.path(s, t)));
            }
            let (ci, cj) = ((c % w) as i64, (c / w) as i64);
            for (di, dj) in MOVES {
                let (ni, nj) = (ci + di, cj + dj);
                if !grid.enterable(ni, nj, t) {
                    continue;
                }
                let diagonal = di != 0 && dj != 0;
                if diagonal && !(grid.enterable(ci + di, cj, t) && grid.enterable(ci, cj + dj, t)) {
                    continue;
                }
                let n = (nj as usize) * w + ni as usize;
                let ng = self.g[c] + grid.step(n, diagonal);
                if self.visit[n] != id || ng < self.g[n] {
                    self.visit[n] = id;
                    self.g[n] = ng;
                    self.parent[n] = c as u32;
                    let hn = grid.heuristic(n, t);
                    self.heap.push(Reverse((ng + hn, hn, n as u32)));
                }
            }
        }
        None
    }

    fn path(&self, s: usize, t: usize) -> Vec<usize> {
        let mut cells = vec![t];
        let mut x = t;
        while x != s {
            x = self.parent[x] as usize;
            cells.push(x);
        }
        cells.reverse();
        cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit steps of 10 and 14 over a grid with blocked cells.
    struct Plain {
        w: usize,
        h: usize,
        blocked: Vec<bool>,
    }
    impl Grid8 for Plain {
        type Cost = u32;
        fn size(&self) -> (usize, usize) {
            (self.w, self.h)
        }
        fn enterable(&self, i: i64, j: i64, _: usize) -> bool {
            i >= 0
                && j >= 0
                && (i as usize) < self.w
                && (j as usize) < self.h
                && !self.blocked[j as usize * self.w + i as usize]
        }
        fn step(&self, _: usize, diagonal: bool) -> u32 {
            if diagonal { 14 } else { 10 }
        }
        fn heuristic(&self, a: usize, b: usize) -> u32 {
            let dx = (a % self.w).abs_diff(b % self.w) as u32;
            let dy = (a / self.w).abs_diff(b / self.w) as u32;
            14 * dx.min(dy) + 10 * (dx.max(dy) - dx.min(dy))
        }
    }

    #[test]
    fn the_cost_is_the_octile_distance_around_a_wall_and_corners_are_not_squeezed() {
        // 5 x 5, a wall at x = 2 for y = 0..=3: from (0, 0) to (4, 0) around its top.
        let mut g = Plain {
            w: 5,
            h: 5,
            blocked: vec![false; 25],
        };
        for y in 0..4 {
            g.blocked[y * 5 + 2] = true;
        }
        let mut a = AStar::new(25);
        let (cost, cells) = a.search(&g, 0, 4).unwrap();
        // Over the wall's end through (2, 4), which is entered straight from (1, 4) and left
        // straight to (3, 4): the diagonals beside the wall's top cell (2, 3) are closed.
        // (0,0) to (1,4) costs 14 + 3 * 10, the two straight steps 20, (3,4) to (4,0) 44.
        assert_eq!(cost, 44 + 20 + 44);
        assert!(cells.contains(&(4 * 5 + 1)) && cells.contains(&(4 * 5 + 3)));
        assert_eq!(cells.first(), Some(&0));
        assert_eq!(cells.last(), Some(&4));
        assert!(cells.iter().all(|&c| !g.blocked[c]));
        // Two cells touching at a corner close the diagonal between them.
        let mut d = Plain {
            w: 2,
            h: 2,
            blocked: vec![false, true, true, false],
        };
        assert_eq!(a.search(&d, 0, 3), None);
        d.blocked = vec![false; 4];
        assert_eq!(a.search(&d, 0, 3).unwrap().0, 14);
    }
}

//! The range sensor, the vehicle's memory map and obstacle redefinition (paper 4.3, eq. 10-12).
//!
//! The sensor sees the true boundary cells within `r_s` and within `±fov` of the heading. Each
//! newly seen cell enters the memory map; then it is joined to every known cell within `r_f` of
//! it that is also within `r_s` of the vehicle (eq. 10-11) by a rasterized segment (eq. 12,
//! done with a proper grid traversal so vertical segments work). Pairs are formed when the later
//! of their two points is first sensed, which gives the all-pairs loop's result for every pair
//! that is in view together, at a cost proportional to what is new. A pair whose midpoint is
//! already an obstacle in memory is skipped: its segment runs along a known wall or through a
//! filled region and would add nothing that changes what the planner reads (the nearest cell).

use crate::grid::{BLOCK, BitGrid, World, cell_center, for_each_cell_on_segment};
use crate::logodds::{Belief, MemoryConfig, MemoryModel, Redefinition};
use crate::math::{Point, Vec2, floor, sqrt_gt};

mod pass;
mod spare;
pub(crate) use pass::sense_aimed;
pub use pass::{Quiet, QuietBounds, SensePass, SenseSummary, sense};

/// What the sensor returns for the planner: the nearest obstacle in the field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Distance to the cell centre (m).
    pub distance: f64,
    /// Bearing relative to the heading (radians, counter-clockwise positive).
    pub bearing: f64,
    /// The cell centre.
    pub point: Point,
}

/// The nearest of `cells` (centres of cells in view) from `pos` with `heading`: the least
/// distance, ties to the lower row, then the lower column (the memory's tie rule, by cell
/// index). None when `cells` is empty.
pub fn nearest_of(cells: &[Point], pos: Point, heading: f64) -> Option<Nearest> {
    let mut best: Option<(f64, Point)> = None;
    for &p in cells {
        let d2 = (p - pos).norm_squared();
        let better = best.is_none_or(|(b2, q)| d2 < b2 || (d2 == b2 && (p.y, p.x) < (q.y, q.x)));
        if better {
            best = Some((d2, p));
        }
    }
    best.map(|(d2, p)| {
        let v = p - pos;
        Nearest {
            distance: d2.sqrt(),
            bearing: crate::math::wrap_angle(v.y.atan2(v.x) - heading),
            point: p,
        }
    })
}

/// The vehicle's own map of what it has sensed and redefined.
#[derive(Debug, Clone)]
pub struct MemoryMap {
    /// The map's size in cells.
    w: usize,
    h: usize,
    bw: usize,
    cell_m: f64,
    /// Per block: 0 when the vehicle has learnt nothing there, else 1 + its index in `blocks`.
    /// A flight touches few of a map's blocks, so they are allocated when first touched (a
    /// table of every block, or a bit grid of every cell, cost megabytes of set-up per
    /// flight).
    slot: Vec<u32>,
    blocks: Vec<BlockMemory>,
    /// One bit per block the vehicle has learnt something in (a `slot` that is not 0): the
    /// nearest-cell query visits only those (most blocks around the vehicle hold nothing).
    mem_blocks: BitGrid,
    redefined: Vec<u32>,
    /// Every memory obstacle cell, in the order it was added (sensed or redefined).
    added: Vec<u32>,
    /// The log-odds memory's beliefs (None: the paper's append-only memory).
    belief: Option<Box<Belief>>,
    /// Which memory cells a newly sensed one is joined to.
    redefinition: Redefinition,
    /// Scratch of `learn`: the cells a newly sensed one is joined to (kept, so that learning
    /// a cell allocates nothing).
    partners: Vec<(u32, Point)>,
}

impl Drop for MemoryMap {
    fn drop(&mut self) {
        if !self.slot.is_empty() {
            self.leave_table();
        }
    }
}

impl MemoryMap {
    /// Leaves the block table, its used slots cleared, for the next memory (see [`spare`]).
    /// Every slot that is not 0 has its block's bit in `mem_blocks` (`block_mut` sets both).
    /// Out of line: a flight's drop stays small.
    #[inline(never)]
    fn leave_table(&mut self) {
        let mut table = std::mem::take(&mut self.slot);
        let (bw, bh) = (self.bw, table.len() / self.bw);
        self.mem_blocks
            .for_each_set((0, bw - 1, 0, bh - 1), |bi, bj| table[bj * bw + bi] = 0);
        spare::give(table);
    }
}

/// What the memory holds of one block.
#[derive(Debug, Clone, Default)]
struct BlockMemory {
    /// One bit per cell (row-major within the block): sensed, and in memory.
    known_bits: [u64; BLOCK * BLOCK / 64],
    mem_bits: [u64; BLOCK * BLOCK / 64],
    /// Sensed cells with their centres (their count skips blocks whose boundary is all known).
    known: Vec<(u32, Point)>,
    /// Memory obstacle cells, with their centres (see `World::block_centers`).
    mem: Vec<(u32, Point)>,
    /// A box holding the centres of `mem` (`[x0, y0, x1, y1]`; meaningless while `mem` is
    /// empty, and a cell taken out leaves it as it was): the nearest-cell query orders and
    /// cuts off blocks by it, which is tighter than the block's square.
    mem_box: [f64; 4],
}

impl BlockMemory {
    /// Adds a memory cell with its centre, growing the box.
    fn push_mem(&mut self, c: u32, p: Point) {
        self.mem_box = match self.mem.is_empty() {
            true => [p.x, p.y, p.x, p.y],
            false => {
                let [x0, y0, x1, y1] = self.mem_box;
                [x0.min(p.x), y0.min(p.y), x1.max(p.x), y1.max(p.y)]
            }
        };
        self.mem.push((c, p));
    }

    /// The squared distance from `p` to the box of the memory cells. No cell's squared
    /// distance, as `(centre - p).norm_squared()` rounds it, is below it: a difference of
    /// coordinates, its square and their sum all round monotonically.
    fn mem_distance2(&self, p: Point) -> f64 {
        let [x0, y0, x1, y1] = self.mem_box;
        let dx = (x0 - p.x).max(p.x - x1).max(0.0);
        let dy = (y0 - p.y).max(p.y - y1).max(0.0);
        dx * dx + dy * dy
    }
}

impl MemoryMap {
    fn block(&self, b: usize) -> Option<&BlockMemory> {
        match self.slot[b] {
            0 => None,
            k => Some(&self.blocks[k as usize - 1]),
        }
    }

    fn block_mut(&mut self, b: usize) -> &mut BlockMemory {
        if self.slot[b] == 0 {
            self.blocks.push(BlockMemory::default());
            self.slot[b] = self.blocks.len() as u32;
            self.mem_blocks.set(b % self.bw, b / self.bw);
        }
        &mut self.blocks[self.slot[b] as usize - 1]
    }

    /// Block `b`'s count of sensed cells and their bits (None: nothing sensed there).
    fn known_bits(&self, b: usize) -> Option<(usize, &[u64; BLOCK * BLOCK / 64])> {
        self.block(b).map(|m| (m.known.len(), &m.known_bits))
    }

    /// Cell `(i, j)`'s block, and its word and bit in the block's bit sets.
    #[inline]
    fn bit_of(&self, i: usize, j: usize) -> (usize, usize, u64) {
        let k = (j % BLOCK) * BLOCK + i % BLOCK;
        ((j / BLOCK) * self.bw + i / BLOCK, k / 64, 1 << (k % 64))
    }

    /// Sets cell `(i, j)`'s bit in the set `pick` chooses; true when it was not set.
    fn set_bit(&mut self, i: usize, j: usize, pick: fn(&mut BlockMemory) -> &mut [u64]) -> bool {
        let (b, w, m) = self.bit_of(i, j);
        let word = &mut pick(self.block_mut(b))[w];
        let fresh = *word & m == 0;
        *word |= m;
        fresh
    }

    fn unset_bit(&mut self, i: usize, j: usize, pick: fn(&mut BlockMemory) -> &mut [u64]) {
        let (b, w, m) = self.bit_of(i, j);
        pick(self.block_mut(b))[w] &= !m;
    }

    /// Has cell `(i, j)` been sensed (it is on the map)?
    fn is_known(&self, i: usize, j: usize) -> bool {
        let (b, w, m) = self.bit_of(i, j);
        self.block(b).is_some_and(|k| k.known_bits[w] & m != 0)
    }

    /// An empty memory of the size of `world`.
    pub fn new(world: &World) -> Self {
        let n = world.bw * world.bh;
        MemoryMap {
            w: world.w(),
            h: world.h(),
            bw: world.bw,
            cell_m: world.spec.cell_m,
            slot: spare::take(n),
            blocks: Vec::new(),
            mem_blocks: BitGrid::new(world.bw, world.bh),
            redefined: Vec::new(),
            added: Vec::new(),
            belief: None,
            redefinition: Redefinition::Paper,
            partners: Vec::new(),
        }
    }

    /// The same memory redefining as `r` says (`[memory] redefinition`).
    pub fn with_redefinition(mut self, r: Redefinition) -> Self {
        self.redefinition = r;
        self
    }

    /// An empty memory of the size of `world` with the model of `[memory]`.
    pub fn with_model(world: &World, cfg: &MemoryConfig) -> Self {
        let mut m = MemoryMap::new(world).with_redefinition(cfg.redefinition);
        if cfg.model == MemoryModel::LogOdds {
            m.belief = Some(Box::new(Belief::new(cfg)));
        }
        m
    }

    /// A memory that holds nothing, for planners that read none (no allocation).
    pub fn empty() -> Self {
        MemoryMap {
            w: 0,
            h: 0,
            bw: 0,
            cell_m: 1.0,
            slot: Vec::new(),
            blocks: Vec::new(),
            mem_blocks: BitGrid::new(0, 0),
            redefined: Vec::new(),
            added: Vec::new(),
            belief: None,
            redefinition: Redefinition::Paper,
            partners: Vec::new(),
        }
    }

    /// Is cell `(i, j)` an obstacle in memory (sensed or redefined)?
    pub fn is_obstacle(&self, i: i64, j: i64) -> bool {
        if i < 0 || j < 0 || i as usize >= self.w || j as usize >= self.h {
            return false;
        }
        let (b, w, m) = self.bit_of(i as usize, j as usize);
        self.block(b).is_some_and(|k| k.mem_bits[w] & m != 0)
    }

    /// Cells added by redefinition (not sensed), in the order they were added.
    pub fn redefined_cells(&self) -> &[u32] {
        &self.redefined
    }

    /// Every memory obstacle cell (sensed or redefined), in the order it was added: a reader
    /// that keeps the length it has seen reads only what is new.
    pub fn obstacle_cells(&self) -> &[u32] {
        &self.added
    }

    /// Number of sensed cells.
    pub fn n_known(&self) -> usize {
        self.blocks.iter().map(|b| b.known.len()).sum()
    }

    /// Cell `c` at `(i, j)` enters the memory (when not there already).
    fn add_mem(&mut self, i: usize, j: usize, c: u32, redefined: bool) {
        if self.set_bit(i, j, |b| &mut b.mem_bits) {
            let p = cell_center(i, j, self.cell_m);
            let b = (j / BLOCK) * self.bw + i / BLOCK;
            self.block_mut(b).push_mem(c, p);
            self.added.push(c);
            if redefined {
                self.redefined.push(c);
            }
        }
    }

    /// Records a sensed point (a noisy sensor's report, in the believed frame) as its cell and
    /// redefines around it; points off the map are dropped.
    pub fn learn_point(&mut self, world: &World, p: Point, vehicle: Point, r_s: f64, r_f: f64) {
        let (i, j) = world.cell_of(p);
        if i < 0 || j < 0 || i as usize >= world.w() || j as usize >= world.h() {
            return;
        }
        let c = (j as usize * world.w() + i as usize) as u32;
        self.learn(world, c, vehicle, r_s, r_f);
    }

    /// Records a newly sensed cell and redefines around it (see the module docs).
    fn learn(&mut self, world: &World, c: u32, vehicle: Point, r_s: f64, r_f: f64) {
        let w = world.w();
        let (ci, cj) = (c as usize % w, c as usize / w);
        if !self.set_bit(ci, cj, |b| &mut b.known_bits) {
            return;
        }
        let p = world.center(c);
        let (bi0, bi1, bj0, bj1) = world.blocks_around(p, r_f);
        let cell = world.spec.cell_m;
        let mut partners = std::mem::take(&mut self.partners);
        partners.clear();
        let redefine = self.redefinition;
        for bj in bj0..=bj1 {
            for bi in bi0..=bi1 {
                if redefine == Redefinition::Off || sqrt_gt(world.block_distance2(p, bi, bj), r_f) {
                    continue;
                }
                let Some(block) = self.block(bj * self.bw + bi) else {
                    continue;
                };
                let cells = match redefine {
                    Redefinition::Chained => &block.mem,
                    _ => &block.known,
                };
                for &(q, qp) in cells {
                    // The tests of the distances' roots, decided on their squares (the root
                    // is taken only within a hair of a bound: the same answers, bit for bit).
                    let d2 = (qp - p).norm_squared();
                    // Neighbouring cells leave no gap to close.
                    if !sqrt_gt(d2, r_f)
                        && sqrt_gt(d2, 1.5 * cell)
                        && !sqrt_gt((qp - vehicle).norm_squared(), r_s)
                    {
                        partners.push((q, qp));
                    }
                }
            }
        }
        let b = (cj / BLOCK) * self.bw + ci / BLOCK;
        self.block_mut(b).known.push((c, p));
        self.add_mem(ci, cj, c, false);
        if let Some(bel) = self.belief.as_mut() {
            bel.hold(c);
        }
        for &(q, qp) in &partners {
            let mid = Point::from((p.coords + qp.coords) * 0.5);
            let (mi, mj) = world.cell_of(mid);
            if self.is_obstacle(mi, mj) {
                continue;
            }
            let a = (p.x / cell, p.y / cell);
            let b = (qp.x / cell, qp.y / cell);
            let (wi, hi) = (w as i64, world.h() as i64);
            // The segment's cells, kept only for the log-odds memory's bookkeeping.
            let keep = self.belief.is_some();
            let mut cells = Vec::new();
            for_each_cell_on_segment(a, b, |i, j| {
                if i >= 0 && j >= 0 && i < wi && j < hi {
                    let idx = (j as usize * w + i as usize) as u32;
                    self.add_mem(i as usize, j as usize, idx, true);
                    if keep {
                        cells.push(idx);
                    }
                }
            });
            if let Some(bel) = self.belief.as_mut() {
                bel.add_segment(c, q, cells);
            }
        }
        self.partners = partners;
    }

    /// One sensor update's reports (points in the believed frame, seen from `vehicle` with
    /// `heading`): with the paper's memory, each is learnt; with log-odds, each is a hit, and
    /// every sensed memory cell in view that no report fell on is a miss (see
    /// [`crate::MemoryConfig`]).
    pub fn update(
        &mut self,
        world: &World,
        t: f64,
        reports: &[Point],
        vehicle: Point,
        heading: f64,
        pass: SensePass,
    ) {
        let (r_s, r_f) = (pass.r_s, pass.r_f);
        let Some(bel) = self.belief.as_mut() else {
            for &q in reports {
                self.learn_point(world, q, vehicle, r_s, r_f);
            }
            return;
        };
        bel.begin_update();
        let w = world.w();
        for &q in reports {
            let (i, j) = world.cell_of(q);
            if i < 0 || j < 0 || i as usize >= w || j as usize >= world.h() {
                continue;
            }
            let c = (j as usize * w + i as usize) as u32;
            let l = self.belief_mut().hit(c, t);
            if l > 0.0 && !self.is_known(i as usize, j as usize) {
                self.learn(world, c, vehicle, r_s, r_f);
            }
        }
        // Misses: the sensed cells in view that this update reported nothing at.
        let mut missed = Vec::new();
        let r2 = r_s * r_s;
        let cone = ViewCone::new(heading, pass.fov_half, r2);
        let bel = self.belief.as_ref().expect("a log-odds memory");
        let (bi0, bi1, bj0, bj1) = world.blocks_around(vehicle, r_s);
        for bj in bj0..=bj1 {
            for bi in bi0..=bi1 {
                let Some(block) = self.block(bj * self.bw + bi) else {
                    continue;
                };
                for &(c, p) in &block.known {
                    let v = p - vehicle;
                    let d2 = v.norm_squared();
                    if d2 <= r2 && cone.sees(v, d2) && !bel.reported_now(c) {
                        missed.push(c);
                    }
                }
            }
        }
        for c in missed {
            if self.belief_mut().miss(c) <= 0.0 {
                self.forget(w, c);
            }
        }
        // Cells no report has confirmed for the decay time, wherever they are.
        for c in self.belief_mut().expired(t) {
            if self.is_known(c as usize % w, c as usize / w) {
                self.forget(w, c);
            }
        }
    }

    fn belief_mut(&mut self) -> &mut Belief {
        self.belief.as_mut().expect("a log-odds memory")
    }

    /// Sensed cell `c` leaves what the vehicle knows, and the memory cells that nothing holds
    /// any more (it, the segments it anchored) leave the memory.
    fn forget(&mut self, w: usize, c: u32) {
        let (i, j) = (c as usize % w, c as usize / w);
        self.unset_bit(i, j, |b| &mut b.known_bits);
        let b = (j / BLOCK) * self.bw + i / BLOCK;
        self.block_mut(b).known.retain(|&(k, _)| k != c);
        for x in self.belief_mut().release(c) {
            let (i, j) = (x as usize % w, x as usize / w);
            self.unset_bit(i, j, |b| &mut b.mem_bits);
            let b = (j / BLOCK) * self.bw + i / BLOCK;
            self.block_mut(b).mem.retain(|&(k, _)| k != x);
        }
    }

    /// Calls `f(point, distance, bearing)` for every memory obstacle cell (its centre) within
    /// `r_s` of `pos` and within `fov_half` of `heading` (the bearing relative to the heading,
    /// counter-clockwise positive), block by block. Reads only the memory: what the vehicle
    /// has sensed and redefined.
    pub fn for_each_in_view(
        &self,
        pos: Point,
        heading: f64,
        r_s: f64,
        fov_half: f64,
        mut f: impl FnMut(Point, f64, f64),
    ) {
        if self.bw == 0 || self.blocks.is_empty() {
            return;
        }
        let bh = self.slot.len() / self.bw;
        let bs = BLOCK as f64 * self.cell_m;
        let span = |lo: f64, hi: f64, n: usize| {
            let a = floor(lo / bs).max(0.0) as usize;
            let b = (floor(hi / bs).max(0.0) as usize).min(n - 1);
            (a.min(n - 1), b)
        };
        let (bi0, bi1) = span(pos.x - r_s, pos.x + r_s, self.bw);
        let (bj0, bj1) = span(pos.y - r_s, pos.y + r_s, bh);
        let dir = Vec2::new(heading.cos(), heading.sin());
        let cos_fov = fov_half.cos();
        let r2 = r_s * r_s;
        for bj in bj0..=bj1 {
            for bi in bi0..=bi1 {
                let Some(block) = self.block(bj * self.bw + bi) else {
                    continue;
                };
                for &(_, p) in &block.mem {
                    let v = p - pos;
                    let d2 = v.norm_squared();
                    if d2 > r2 {
                        continue;
                    }
                    let d = d2.sqrt();
                    if d > 0.0 && v.dot(&dir) < cos_fov * d {
                        continue;
                    }
                    let bearing = crate::math::wrap_angle(v.y.atan2(v.x) - heading);
                    f(p, d, bearing);
                }
            }
        }
    }

    /// The nearest memory obstacle within `r_s` and within `fov_half` of `heading`.
    pub fn nearest_in_view(
        &self,
        world: &World,
        pos: Point,
        heading: f64,
        r_s: f64,
        fov_half: f64,
    ) -> Option<Nearest> {
        self.nearest_in_view_hinted(world, pos, heading, r_s, fov_half, &mut None)
    }

    /// [`MemoryMap::nearest_in_view`], starting from `hint` (a memory cell, such as the last
    /// step's answer), which it then holds the answer's cell. When the hint is still in
    /// memory and in view, it is the best so far and the query visits only the blocks
    /// within its distance: a nearer cell, or one as near with a lower index, lies there.
    /// The answer is the same as without the hint.
    pub fn nearest_in_view_hinted(
        &self,
        world: &World,
        pos: Point,
        heading: f64,
        r_s: f64,
        fov_half: f64,
        hint: &mut Option<u32>,
    ) -> Option<Nearest> {
        self.nearest_aimed(world, pos, &Aim::new(heading, fov_half.cos()), r_s, hint)
    }

    /// [`MemoryMap::nearest_in_view_hinted`] along `aim`.
    pub(crate) fn nearest_aimed(
        &self,
        world: &World,
        pos: Point,
        aim: &Aim,
        r_s: f64,
        hint: &mut Option<u32>,
    ) -> Option<Nearest> {
        if self.slot.len() != world.bw * world.bh {
            // Not this world's memory (an empty one): nothing remembered.
            *hint = None;
            return None;
        }
        let r2 = r_s * r_s;
        // The sensor's own field-of-view test, for the hint and the scan below.
        let cone = ViewCone::of(aim, r2);
        let heading = aim.heading;
        // The best so far as (squared distance, cell, distance): the square root is taken
        // only for a cell that could beat it (it was the scan's critical path).
        let mut best: Option<(f64, u32, f64)> = None;
        let mut reach = r_s;
        if let Some(c) = hint.take() {
            let w = world.w();
            let p = world.center(c);
            let v = p - pos;
            let d2 = v.norm_squared();
            // The same tests as the scan's below.
            if self.is_obstacle((c as usize % w) as i64, (c as usize / w) as i64)
                && d2 <= r2
                && cone.sees(v, d2)
            {
                let d = d2.sqrt();
                best = Some((d2, c, d));
                reach = d;
            }
        }
        let (bi0, bi1, bj0, bj1) = world.blocks_around(pos, reach);
        let mut blocks: [(f64, usize); 64] = [(0.0, 0); 64];
        let mut nb = 0;
        let mut overflow = false;
        let bs = BLOCK as f64 * world.spec.cell_m;
        self.mem_blocks
            .for_each_set((bi0, bi1, bj0, bj1), |bi, bj| {
                let b = bj * self.bw + bi;
                let Some(m) = self.block(b).filter(|m| !overflow && !m.mem.is_empty()) else {
                    return;
                };
                // Squared: the blocks are ordered and cut off by it without a root each.
                let d2 = m.mem_distance2(pos);
                if sqrt_gt(d2, reach) {
                    return;
                }
                if cone.wholly_behind(pos, bi, bj, bs) {
                    return;
                }
                if nb == blocks.len() {
                    overflow = true;
                    return;
                }
                blocks[nb] = (d2, b);
                nb += 1;
            });
        let list = &mut blocks[..nb];
        list.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let scan = |b: usize, best: &mut Option<(f64, u32, f64)>| {
            let Some(block) = self.block(b) else {
                return;
            };
            for &(c, p) in &block.mem {
                let v = p - pos;
                let d2 = v.norm_squared();
                if d2 > r2 || best.is_some_and(|(b2, bc, _)| d2 > b2 || (d2 == b2 && c > bc)) {
                    continue;
                }
                if !cone.sees(v, d2) {
                    continue;
                }
                *best = Some((d2, c, d2.sqrt()));
            }
        };
        if overflow {
            for bj in bj0..=bj1 {
                for bi in bi0..=bi1 {
                    scan(bj * self.bw + bi, &mut best);
                }
            }
        } else {
            // Nearest boxes first, until a box is farther than the best cell: a root above
            // the best's means a square above the best's square, and no cell of that block
            // or a later one is nearer (`BlockMemory::mem_distance2`). The best is the least
            // (distance, cell) of the cells scanned, whatever their order.
            for &(d2, b) in list.iter() {
                if best.is_some_and(|(_, _, bd)| sqrt_gt(d2, bd)) {
                    break;
                }
                scan(b, &mut best);
            }
        }
        *hint = best.map(|(_, c, _)| c);
        best.map(|(_, c, d)| {
            let p = world.center(c);
            let v = p - pos;
            let bearing = crate::math::wrap_angle(v.y.atan2(v.x) - heading);
            Nearest {
                distance: d,
                bearing,
                point: p,
            }
        })
    }
}

/// Where the sensor looks: a heading with its unit vector, and the cosine of the half field
/// of view. A flight computes it once a step and hands it to the pass, the nearest-cell
/// query and the vehicle's motion, which all need the heading's cosine and sine (a libm
/// call of about 120 instructions each time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Aim {
    pub(crate) heading: f64,
    /// `(cos heading, sin heading)`.
    pub(crate) dir: Vec2,
    pub(crate) cos_fov: f64,
}

impl Aim {
    /// The aim along `heading` with a field of view whose half angle has cosine `cos_fov`.
    pub(crate) fn new(heading: f64, cos_fov: f64) -> Aim {
        let (sin, cos) = heading.sin_cos();
        Aim {
            heading,
            dir: Vec2::new(cos, sin),
            cos_fov,
        }
    }
}

/// The field of view from a pose, for cells within range.
#[derive(Debug, Clone, Copy)]
struct ViewCone {
    dir: Vec2,
    cos_fov: f64,
    /// `cos_fov` times the root of the squared range: a bound on `cos_fov * d`.
    cos_r: f64,
}

impl ViewCone {
    /// The cone of half angle `fov_half` around `heading`, for cells within `sqrt(r2)`.
    fn new(heading: f64, fov_half: f64, r2: f64) -> ViewCone {
        ViewCone::of(&Aim::new(heading, fov_half.cos()), r2)
    }

    /// The cone of `aim`, for cells within `sqrt(r2)`.
    fn of(aim: &Aim, r2: f64) -> ViewCone {
        ViewCone {
            dir: aim.dir,
            cos_fov: aim.cos_fov,
            cos_r: aim.cos_fov * r2.sqrt(),
        }
    }

    /// Is block `(bi, bj)`, of side `bs`, wholly behind a vehicle at `pos` whose view is at
    /// most ±90° wide? Then none of its cells is in view (a cell in view has `v·dir >=
    /// cos_fov * d >= 0`, and a cell centre lies at least half a cell inside its block).
    #[inline]
    fn wholly_behind(&self, pos: Point, bi: usize, bj: usize, bs: f64) -> bool {
        if self.cos_fov < 0.0 {
            return false;
        }
        let (hx, hy) = (self.dir.x, self.dir.y);
        let (x0, y0) = (bi as f64 * bs - pos.x, bj as f64 * bs - pos.y);
        [(x0, y0), (x0 + bs, y0), (x0, y0 + bs), (x0 + bs, y0 + bs)]
            .iter()
            .all(|&(x, y)| x * hx + y * hy < 0.0)
    }

    /// `d == 0 || v·dir >= cos_fov * d` for the offset `v` of a cell, `d2` its squared length
    /// (at most the range's): for a view up to ±90° the sign of `v·dir` or the bound on
    /// `cos_fov * d` decides it for nearly every cell, and the root `d` is taken only for the
    /// rest (the same answers).
    #[inline]
    fn sees(&self, v: Vec2, d2: f64) -> bool {
        let dot = v.dot(&self.dir);
        if d2 == 0.0 {
            true
        } else if self.cos_fov >= 0.0 && dot < 0.0 {
            false
        } else if self.cos_fov >= 0.0 && dot >= self.cos_r {
            true
        } else {
            dot >= self.cos_fov * d2.sqrt()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MemoryConfig, MemoryModel, Scenario};
    use proptest::prelude::*;

    /// The memory's lists agree with its bit grids, each cell once; every redefined cell in
    /// memory lies between sensed ones.
    fn consistent(m: &MemoryMap, w: usize) -> Result<(), String> {
        let mut in_mem = std::collections::HashSet::new();
        let mut in_known = std::collections::HashSet::new();
        for b in &m.blocks {
            for &(c, _) in &b.mem {
                if !in_mem.insert(c) {
                    return Err(format!("cell {c} twice in the memory lists"));
                }
            }
            for &(c, _) in &b.known {
                if !in_known.insert(c) {
                    return Err(format!("cell {c} twice in the known lists"));
                }
            }
        }
        for j in 0..m.h {
            for i in 0..m.w {
                let c = (j * w + i) as u32;
                if m.is_obstacle(i as i64, j as i64) != in_mem.contains(&c) {
                    return Err(format!("cell {c}: memory bit and lists disagree"));
                }
                if m.is_known(i, j) != in_known.contains(&c) {
                    return Err(format!("cell {c}: known bit and lists disagree"));
                }
                if in_known.contains(&c) && !in_mem.contains(&c) {
                    return Err(format!("sensed cell {c} is not in memory"));
                }
            }
        }
        Ok(())
    }

    #[test]
    fn a_memory_that_ends_leaves_its_table_cleared_for_the_next() {
        let s = Scenario::from_json(
            r#"{"world": {"width_m": 400, "height_m": 400},
            "obstacles": [{"vertices": [[130, 150], [300, 150], [300, 250], [130, 250]]}],
            "start": {"x": 100, "y": 200}, "targets": [{"x": 390, "y": 200}]}"#,
        )
        .unwrap();
        let world = World::build(&s);
        let n = world.bw * world.bh;
        let pass = SensePass {
            r_s: 50.0,
            r_f: 25.0,
            fov_half: 1.5,
            learn: true,
            clearance_below: f64::INFINITY,
            visible_below: f64::INFINITY,
        };
        // Tests may share a thread (`--test-threads 1`): start with none of this size kept.
        while spare::kept(n) > 0 {
            drop(spare::take(n));
        }
        let mut m = MemoryMap::new(&world);
        for k in 0..8 {
            let p = Point::new(100.0 + 3.0 * k as f64, 200.0);
            sense(&world, Some(&mut m), p, 0.0, pass, None, &mut Vec::new());
        }
        let used = m.slot.iter().filter(|&&s| s != 0).count();
        assert!(used >= 4, "the memory learnt in {used} blocks");
        drop(m);
        assert_eq!(spare::kept(n), 1, "the ended memory's table is kept");
        let fresh = MemoryMap::new(&world);
        assert_eq!(spare::kept(n), 0, "the next memory took it");
        assert!(fresh.slot.len() == n && fresh.slot.iter().all(|&s| s == 0));
        assert!(
            fresh
                .nearest_in_view(&world, Point::new(120.0, 200.0), 0.0, 50.0, 1.5)
                .is_none()
        );
    }

    proptest! {
        // A fixed seed: the same cases on every run (CI must not fail on a draw nobody saw).
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(64),
            ..ProptestConfig::default()
        })]

        #[test]
        fn log_odds_updates_keep_the_memory_consistent(
            updates in proptest::collection::vec(
                (proptest::collection::vec((60.0f64..140.0, 60.0f64..140.0), 0..12), -3.2f64..3.2),
                1..25,
            ),
            decay in proptest::option::of(0.05f64..1.0),
        ) {
            let s = Scenario::from_json(
                r#"{"world": {"width_m": 200, "height_m": 200}, "obstacles": [],
                    "start": {"x": 100, "y": 100}, "targets": [{"x": 190, "y": 100}]}"#,
            ).unwrap();
            let world = World::build(&s);
            let cfg = MemoryConfig { model: MemoryModel::LogOdds, decay_s: decay, ..MemoryConfig::default() };
            let mut m = MemoryMap::with_model(&world, &cfg);
            let pass = SensePass { r_s: 50.0, r_f: 25.0, fov_half: 1.5, learn: true, clearance_below: f64::INFINITY, visible_below: f64::INFINITY };
            for (k, (pts, heading)) in updates.iter().enumerate() {
                let reports: Vec<Point> = pts.iter().map(|&(x, y)| Point::new(x, y)).collect();
                m.update(&world, k as f64 * 0.1, &reports, Point::new(100.0, 100.0), *heading, pass);
                prop_assert_eq!(consistent(&m, world.w()), Ok(()));
            }
        }
    }
}

//! One sensor pass over the true world (the clearance, the cells in view, what the memory
//! learns), and the bounds that let the passes after it be skipped ([`Quiet`]).

use super::{Aim, MemoryMap, ViewCone};
use crate::grid::{BLOCK, World};
use crate::math::{Point, least, sqrt_gt, sqrt_lt};

/// Options of one sensor pass.
#[derive(Debug, Clone, Copy)]
pub struct SensePass {
    /// Sensing range (m).
    pub r_s: f64,
    /// Redefinition distance (m).
    pub r_f: f64,
    /// Half field of view (radians).
    pub fov_half: f64,
    /// Update the memory map (FLC).
    pub learn: bool,
    /// The clearance is wanted only below this (m): a caller that keeps the least clearance
    /// of a flight passes what it has, so that blocks the vehicle already knows are not
    /// scanned for a clearance that could not lower it. `f64::INFINITY` wants it always.
    pub clearance_below: f64,
    /// The visible list holds only the cells in view nearer than this (m): a planner that
    /// reads none beyond a radius (the APF's `rho0`) spares the pass the blocks past it.
    /// `f64::INFINITY` lists every cell in view.
    pub visible_below: f64,
}

/// Result of one sensor pass over the true world.
#[derive(Debug, Clone, Copy, Default)]
pub struct SenseSummary {
    /// Nearest true obstacle in any direction within `r_s` (None beyond, and None when it
    /// is not nearer than [`SensePass::clearance_below`]).
    pub clearance: Option<f64>,
    /// Lower bound on the distance to any true obstacle (for skipping passes).
    pub lower_bound: f64,
    /// What the pass foresees of the passes after it (see [`Quiet`]); all zero, which
    /// foresees nothing, for a pass that collected the visible cells.
    pub bounds: QuietBounds,
}

/// Bounds one pass finds for the passes after it: a later pass can teach the memory only a
/// cell that was unknown at this pass, and can lower the clearance only with a cell nearer
/// than it.
#[derive(Debug, Clone, Copy, Default)]
pub struct QuietBounds {
    /// The least distance from the pass's position to a boundary cell's centre, or a lower
    /// bound on it (a block's distance, for blocks not scanned) (m).
    pub near: f64,
    /// The least distance of a cell unknown to the memory and beyond `r_s` (or a bound) (m).
    pub far_unknown: f64,
    /// Of the unknown cells in range and outside the field of view: the least angle by
    /// which one lies outside it (a lower bound, radians), and the least distance (m);
    /// infinite when there are none.
    pub behind_margin: f64,
    /// See `behind_margin`.
    pub behind_near: f64,
}

/// The poses from which a sensor pass would find what a pass from `(pos, heading)` found:
/// nothing new to learn and no cell nearer than the flight's least clearance. Such a pass is
/// skipped, with the same results. Moving `s` shifts a cell's bearing by at most
/// `asin(s / d)` and its distance by at most `s`, so an unknown cell beyond the range stays
/// beyond it while `s < d - r_s`, one outside the view stays outside while its margin
/// exceeds `asin(s / d)` plus the turn, and a cell at `d` lowers a clearance `c` only once
/// `s > d - c`. The box (a distance, a turn) holds every one of those.
#[derive(Debug, Clone, Copy)]
pub struct Quiet {
    pos: Point,
    heading: f64,
    /// Move less than this from `pos`...
    shift: f64,
    /// ...and turn less than this from `heading` (radians).
    turn: f64,
}

impl Quiet {
    /// Rounding room: the box is shrunk by this much (m and radians) so that a pass it skips
    /// could not have found a cell within rounding of its edges.
    const ROOM: f64 = 1e-6;

    /// The box of a pass from `(pos, heading)` with bounds `b`, range `r_s` and the flight's
    /// least clearance after it `clear`, moving at most `most` (m); None when it is empty.
    pub fn new(
        pos: Point,
        heading: f64,
        b: &QuietBounds,
        r_s: f64,
        clear: f64,
        most: f64,
    ) -> Option<Quiet> {
        let mut shift = (b.near - clear).min(b.far_unknown - r_s).min(most);
        let mut turn = f64::INFINITY;
        if b.behind_near.is_finite() {
            // Half the margin for the move, the rest for the turn.
            shift = shift.min(b.behind_near * (0.5 * b.behind_margin).sin());
            turn = b.behind_margin - (shift.max(0.0) / b.behind_near).asin();
        }
        let (shift, turn) = (shift - Quiet::ROOM, turn - Quiet::ROOM);
        (shift > 0.0 && turn > 0.0).then_some(Quiet {
            pos,
            heading,
            shift,
            turn,
        })
    }

    /// Would a pass from `(pos, heading)` find nothing that this one did not?
    #[inline]
    pub fn holds(&self, pos: Point, heading: f64) -> bool {
        (pos - self.pos).norm_squared() < self.shift * self.shift
            && crate::math::wrap_angle(heading - self.heading).abs() < self.turn
    }
}

/// One pass: finds the clearance, collects the visible boundary cells into `visible` (when
/// given), and teaches the memory map what is new. Without `visible`, it also gathers the
/// bounds that let later passes be skipped ([`SenseSummary::bounds`]); a planner that reads
/// what is in view is sensed every step and gets empty bounds.
pub fn sense(
    world: &World,
    memory: Option<&mut MemoryMap>,
    pos: Point,
    heading: f64,
    opts: SensePass,
    visible: Option<&mut Vec<Point>>,
    scratch: &mut Vec<u32>,
) -> SenseSummary {
    let aim = Aim::new(heading, opts.fov_half.cos());
    sense_aimed(world, memory, pos, &aim, opts, visible, scratch)
}

/// [`sense`] along `aim` (its `cos_fov` that of `opts.fov_half`).
pub(crate) fn sense_aimed(
    world: &World,
    memory: Option<&mut MemoryMap>,
    pos: Point,
    aim: &Aim,
    opts: SensePass,
    visible: Option<&mut Vec<Point>>,
    scratch: &mut Vec<u32>,
) -> SenseSummary {
    // Two instances, so that the visible list's scan carries none of the bounds' work.
    match visible {
        Some(v) => scan::<false>(world, memory, pos, aim, opts, Some(v), scratch),
        None => scan::<true>(world, memory, pos, aim, opts, None, scratch),
    }
}

/// [`sense`], gathering the bounds for later passes when `FORESEE`.
fn scan<const FORESEE: bool>(
    world: &World,
    memory: Option<&mut MemoryMap>,
    pos: Point,
    aim: &Aim,
    opts: SensePass,
    mut visible: Option<&mut Vec<Point>>,
    scratch: &mut Vec<u32>,
) -> SenseSummary {
    let bs = BLOCK as f64 * world.spec.cell_m;
    let reach = opts.r_s + bs;
    let full = world.blocks_around(pos, reach);
    // The clearance and its square: a cell lowers it only when its squared distance does
    // (no NaN-aware `min` chained through every cell). Both start a little above the bound
    // the caller wants it below, so that rounding never drops a cell nearer than the bound.
    let below = opts.clearance_below * (1.0 + 1e-12);
    let (mut clearance, mut clear2) = (f64::INFINITY, below * below);
    let r2 = opts.r_s * opts.r_s;
    let mut lower2 = f64::INFINITY;
    scratch.clear();
    if let Some(v) = visible.as_deref_mut() {
        v.clear();
    }
    let want_visible = visible.is_some();
    let cone = ViewCone::of(aim, r2);
    // The bounds for the passes after this one, squared while gathered (see `QuietBounds`).
    let (mut near2, mut far2) = (f64::INFINITY, f64::INFINITY);
    let (mut behind_margin, mut behind2) = (f64::INFINITY, f64::INFINITY);
    let inner = if FORESEE || opts.learn {
        None
    } else {
        inner_radius(&opts, below, bs)
    };
    let rect = match inner {
        // Padded against the rounding of the blocks' bounds: an extra block does the work it
        // did before.
        Some(r) => world.blocks_around(pos, r + 1e-6 * (1.0 + r)),
        None => full,
    };
    world.for_each_boundary_block(rect, |bi, bj| {
        let b = bj * world.bw + bi;
        let cells = world.block_boundary(b);
        // Squared block distances: the root is taken once, of the least (the same bits as
        // the least of the roots), and the tests against r_s and the clearance need none.
        let bd2 = world.block_distance2(pos, bi, bj);
        lower2 = least(lower2, bd2);
        // A block whose cells are all known has nothing to teach; scan it only when it
        // could hold a nearer cell or the planner wants what is in view.
        let known = memory.as_deref().and_then(|m| m.known_bits(b));
        let learn = opts.learn && known.is_none_or(|k| k.0 < cells.len());
        // A block's distance bounds its cells': one past `visible_below` lists none, and
        // neither does one wholly behind the vehicle.
        let see = want_visible
            && sqrt_lt(bd2, opts.visible_below)
            && !cone.wholly_behind(pos, bi, bj, bs);
        if sqrt_gt(bd2, opts.r_s) {
            if FORESEE {
                near2 = least(near2, bd2);
                if learn {
                    far2 = least(far2, bd2);
                }
            }
            return;
        }
        if !(learn || see || sqrt_lt(bd2, clearance.min(below))) {
            if FORESEE {
                near2 = least(near2, bd2);
            }
            return;
        }
        let unknown =
            |k: u8| known.is_none_or(|(_, bits)| bits[k as usize / 64] >> (k % 64) & 1 == 0);
        let centers = &world.block_boundary_centers(b)[..cells.len()];
        let local = &world.block_boundary_bits(b)[..cells.len()];
        for (n, &c) in cells.iter().enumerate() {
            let v = centers[n] - pos;
            let d2 = v.norm_squared();
            if FORESEE {
                near2 = least(near2, d2);
            }
            if d2 > r2 {
                if FORESEE && learn && d2 < far2 && unknown(local[n]) {
                    far2 = d2;
                }
                continue;
            }
            if d2 < clear2 {
                clear2 = d2;
                clearance = d2.sqrt();
            }
            if !(learn || see) {
                continue;
            }
            if !cone.sees(v, d2) {
                if FORESEE && learn && unknown(local[n]) {
                    let d = d2.sqrt();
                    behind_margin = behind_margin.min(cone.cos_fov - v.dot(&cone.dir) / d);
                    behind2 = least(behind2, d2);
                }
                continue;
            }
            if let Some(vis) = visible.as_deref_mut()
                && sqrt_lt(d2, opts.visible_below)
            {
                vis.push(centers[n]);
            }
            // Only what is new: learning a known cell does nothing.
            if learn && unknown(local[n]) {
                scratch.push(c);
            }
        }
    });
    // Blocks outside `rect` lie farther than `inner`: when no scanned block is nearer, the
    // least block distance (the next pass's budget) comes from theirs, as a full scan gives.
    if let Some(r) = inner
        && lower2 >= r * r * (1.0 - 1e-9)
    {
        lower2 = lower2.min(least_distance2_outside(world, pos, full, rect));
    }
    if let Some(m) = memory
        && opts.learn
    {
        for &c in scratch.iter() {
            m.learn(world, c, pos, opts.r_s, opts.r_f);
        }
    }
    // Cells outside the blocks scanned lie beyond `reach`.
    let bounds = match FORESEE {
        true => QuietBounds {
            near: reach.min(near2.sqrt()),
            far_unknown: reach.min(far2.sqrt()),
            behind_margin,
            behind_near: behind2.sqrt(),
        },
        false => QuietBounds::default(),
    };
    SenseSummary {
        clearance: clearance.is_finite().then_some(clearance),
        lower_bound: reach.min(lower2.sqrt()),
        bounds,
    }
}

/// The radius within which a pass that neither learns nor foresees reads cells: a block is
/// scanned only when nearer than the visible radius or the clearance wanted `below`, and
/// within range. None when that spares less than two rings of blocks of side `bs` around
/// the range (in open ground the second loop costs what one ring saves: `sense/one_pass`).
fn inner_radius(opts: &SensePass, below: f64, bs: f64) -> Option<f64> {
    Some(opts.visible_below.max(below).min(opts.r_s)).filter(|&r| r + bs <= opts.r_s)
}

/// The least squared distance from `pos` to a boundary block of rectangle `full` outside
/// rectangle `rect` (both as `(bi0, bi1, bj0, bj1)`); infinite when there is none.
fn least_distance2_outside(
    world: &World,
    pos: Point,
    full: (usize, usize, usize, usize),
    (i0, i1, j0, j1): (usize, usize, usize, usize),
) -> f64 {
    let mut lowest = f64::INFINITY;
    world.for_each_boundary_block(full, |bi, bj| {
        if bi < i0 || bi > i1 || bj < j0 || bj > j1 {
            lowest = least(lowest, world.block_distance2(pos, bi, bj));
        }
    });
    lowest
}

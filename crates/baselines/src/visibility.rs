//! The optimal reference: shortest path through the targets over the visibility graph of the
//! true obstacles (paper 5.2).
//!
//! Free space is the map rectangle minus the union of the obstacles (geo's boolean operations
//! merge overlapping and touching polygons and clip them to the border). A shortest path in a
//! polygonal domain bends only at reflex vertices of free space, so those, the start and the
//! targets are the graph's nodes; two nodes are joined when the segment between them stays in
//! the closed free space (it may run along an edge or touch a vertex). Orientation tests use
//! exact predicates (`robust`), so nearly collinear points give no wrong answers.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use fuzzypilot_sim::Scenario;
use geo::{BooleanOps, Coord, LineString, MultiPolygon, Polygon, unary_union};
use robust::{Coord as RCoord, orient2d};
use serde::Serialize;

/// Why no optimal path was found.
#[derive(Debug, thiserror::Error)]
pub enum OptimalError {
    /// A start or target is not in free space, or none is reachable.
    #[error("no path from {from} to {to}: {reason}")]
    NoPath {
        /// Where the leg starts.
        from: String,
        /// Where it should end.
        to: String,
        /// Why.
        reason: String,
    },
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] fuzzypilot_sim::SimError),
}

/// The optimal route: its length and its polyline from the start through every target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimalPath {
    /// Length D_o (m).
    pub length: f64,
    /// Vertices `[x, y]`, first the start, last the last target.
    pub path: Vec<[f64; 2]>,
}

type P = [f64; 2];

fn orient(a: P, b: P, c: P) -> f64 {
    orient2d(
        RCoord { x: a[0], y: a[1] },
        RCoord { x: b[0], y: b[1] },
        RCoord { x: c[0], y: c[1] },
    )
}

fn dist(a: P, b: P) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Free space as rings: `rings[k]` closed implicitly, free space on the left of every edge.
pub struct FreeSpace {
    /// Boundary rings (exteriors counter-clockwise, holes clockwise).
    pub rings: Vec<Vec<P>>,
    /// Which rings are exteriors; a ring's holes follow it.
    pub exterior: Vec<bool>,
    edges: Vec<(P, P, [f64; 4])>,
}

fn ring_points(ls: &LineString<f64>) -> Vec<P> {
    let mut v: Vec<P> = ls.0.iter().map(|c| [c.x, c.y]).collect();
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    // Drop repeated and exactly collinear vertices: they are never bends.
    let mut changed = true;
    while changed && v.len() > 3 {
        changed = false;
        let n = v.len();
        for i in 0..n {
            let (a, b, c) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
            if a == b || orient(a, b, c) == 0.0 {
                v.remove(i);
                changed = true;
                break;
            }
        }
    }
    v
}

fn signed_area(v: &[P]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1])
        .sum::<f64>()
        * 0.5
}

impl FreeSpace {
    /// Builds the free space of a scenario.
    pub fn new(s: &Scenario) -> FreeSpace {
        let polys: Vec<Polygon<f64>> = s
            .obstacles
            .iter()
            .map(|o| {
                let mut v: Vec<Coord<f64>> = o
                    .vertices
                    .iter()
                    .map(|p| Coord { x: p[0], y: p[1] })
                    .collect();
                if fuzzypilot_sim::signed_area(&o.vertices) < 0.0 {
                    v.reverse();
                }
                Polygon::new(LineString::from(v), vec![])
            })
            .collect();
        let (w, h) = (s.world.width_m, s.world.height_m);
        let map = Polygon::new(
            LineString::from(vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]),
            vec![],
        );
        let free: MultiPolygon<f64> = if polys.is_empty() {
            MultiPolygon::new(vec![map])
        } else {
            map.difference(&unary_union(&polys))
        };
        let mut rings = Vec::new();
        let mut exterior = Vec::new();
        for p in &free.0 {
            let mut e = ring_points(p.exterior());
            if e.len() < 3 {
                continue;
            }
            if signed_area(&e) < 0.0 {
                e.reverse();
            }
            rings.push(e);
            exterior.push(true);
            for hole in p.interiors() {
                let mut v = ring_points(hole);
                if v.len() < 3 {
                    continue;
                }
                if signed_area(&v) > 0.0 {
                    v.reverse();
                }
                rings.push(v);
                exterior.push(false);
            }
        }
        let mut edges = Vec::new();
        for r in &rings {
            for i in 0..r.len() {
                let (a, b) = (r[i], r[(i + 1) % r.len()]);
                edges.push((
                    a,
                    b,
                    [
                        a[0].min(b[0]),
                        a[1].min(b[1]),
                        a[0].max(b[0]),
                        a[1].max(b[1]),
                    ],
                ));
            }
        }
        FreeSpace {
            rings,
            exterior,
            edges,
        }
    }

    /// Reflex vertices of free space (where shortest paths may bend), with their neighbours.
    fn reflex(&self) -> Vec<(P, P, P)> {
        let mut out = Vec::new();
        for r in &self.rings {
            let n = r.len();
            for i in 0..n {
                let (a, b, c) = (r[(i + n - 1) % n], r[i], r[(i + 1) % n]);
                if orient(a, b, c) < 0.0 {
                    out.push((a, b, c));
                }
            }
        }
        out
    }

    /// Is `p` in the closed free space?
    pub fn contains(&self, p: P) -> bool {
        // On the boundary counts as inside.
        for (a, b, bb) in &self.edges {
            if p[0] >= bb[0]
                && p[0] <= bb[2]
                && p[1] >= bb[1]
                && p[1] <= bb[3]
                && orient(*a, *b, p) == 0.0
            {
                return true;
            }
        }
        // Winding number over all rings: free space has winding 1.
        let mut wn = 0i32;
        for (a, b, _) in &self.edges {
            if a[1] <= p[1] {
                if b[1] > p[1] && orient(*a, *b, p) > 0.0 {
                    wn += 1;
                }
            } else if b[1] <= p[1] && orient(*a, *b, p) < 0.0 {
                wn -= 1;
            }
        }
        wn != 0
    }

    /// Does the closed segment `pq` stay in the closed free space?
    pub fn visible(&self, p: P, q: P) -> bool {
        let bb = [
            p[0].min(q[0]),
            p[1].min(q[1]),
            p[0].max(q[0]),
            p[1].max(q[1]),
        ];
        let mut ts: Vec<f64> = vec![0.0, 1.0];
        let mut along: Vec<(f64, f64)> = Vec::new();
        let len2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
        let param = |x: P| ((x[0] - p[0]) * (q[0] - p[0]) + (x[1] - p[1]) * (q[1] - p[1])) / len2;
        for (a, b, eb) in &self.edges {
            if eb[0] > bb[2] || eb[2] < bb[0] || eb[1] > bb[3] || eb[3] < bb[1] {
                continue;
            }
            let (d1, d2) = (orient(p, q, *a), orient(p, q, *b));
            let (d3, d4) = (orient(*a, *b, p), orient(*a, *b, q));
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                return false; // proper crossing of a wall
            }
            if d1 == 0.0 && d2 == 0.0 {
                // Collinear with this wall: the overlap runs along the boundary, which is free.
                let (ta, tb) = (param(*a), param(*b));
                let (lo, hi) = (ta.min(tb).max(0.0), ta.max(tb).min(1.0));
                if hi > lo {
                    along.push((lo, hi));
                }
            }
            // Touching points split the segment; each piece is tested below.
            for (d, x) in [(d1, *a), (d2, *b)] {
                if d == 0.0 {
                    let t = param(x);
                    if t > 0.0 && t < 1.0 {
                        ts.push(t);
                    }
                }
            }
        }
        ts.sort_unstable_by(f64::total_cmp);
        ts.dedup();
        ts.windows(2).all(|w| {
            let t = 0.5 * (w[0] + w[1]);
            // A rounded midpoint of a piece along a wall is not exactly on it: decide by the
            // exact collinearity found above instead.
            along.iter().any(|&(lo, hi)| lo <= w[0] && w[1] <= hi)
                || self.contains([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])])
        })
    }
}

#[derive(PartialEq)]
struct Item(f64, usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// A segment leaving reflex vertex `v` (neighbours `a`, `c`) towards `x` can only be part of a
/// shortest path if it does not point into the obstacle's wedge at `v`.
fn tangent_ok(a: P, v: P, c: P, x: P) -> bool {
    // The obstacle wedge at a reflex vertex is the region right of a->v and right of v->c.
    !(orient(a, v, x) < 0.0 && orient(v, c, x) < 0.0)
}

/// The shortest route through the scenario's targets in order.
///
/// ```
/// use fuzzypilot_baselines::optimal_path;
/// use fuzzypilot_sim::Scenario;
/// let s = Scenario::from_json(r#"{"world": {"width_m": 100, "height_m": 100},
///   "obstacles": [{"vertices": [[40, 40], [60, 40], [60, 60], [40, 60]]}],
///   "start": {"x": 50, "y": 10}, "targets": [{"x": 50, "y": 90}]}"#).unwrap();
/// let p = optimal_path(&s).unwrap();
/// let expected = 2.0 * (10f64.powi(2) + 30f64.powi(2)).sqrt() + 20.0;
/// assert!((p.length - expected).abs() < 1e-9);
/// ```
pub fn optimal_path(s: &Scenario) -> Result<OptimalPath, OptimalError> {
    s.validate()?;
    let fs = FreeSpace::new(s);
    let reflex = fs.reflex();
    let nr = reflex.len();
    // Reflex-to-reflex visibility, shared by every leg.
    let mut adj: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nr];
    for i in 0..nr {
        let (ai, vi, ci) = reflex[i];
        for j in i + 1..nr {
            let (aj, vj, cj) = reflex[j];
            if !tangent_ok(ai, vi, ci, vj) || !tangent_ok(aj, vj, cj, vi) {
                continue;
            }
            if fs.visible(vi, vj) {
                let d = dist(vi, vj);
                adj[i].push((j, d));
                adj[j].push((i, d));
            }
        }
    }
    let mut points: Vec<(String, P)> = vec![("the start".into(), [s.start.x, s.start.y])];
    for (i, t) in s.targets.iter().enumerate() {
        points.push((format!("target {i}"), [t.x, t.y]));
    }
    for (name, p) in &points {
        if !fs.contains(*p) {
            return Err(OptimalError::NoPath {
                from: name.clone(),
                to: name.clone(),
                reason: "the point is not in free space".into(),
            });
        }
    }
    let mut path = vec![points[0].1];
    let mut length = 0.0;
    for leg in points.windows(2) {
        let (from, to) = (leg[0].1, leg[1].1);
        if fs.visible(from, to) {
            length += dist(from, to);
            path.push(to);
            continue;
        }
        // Node nr = from, nr + 1 = to.
        let n = nr + 2;
        let mut extra: Vec<Vec<(usize, f64)>> = vec![Vec::new(); 2];
        for (k, &(a, v, c)) in reflex.iter().enumerate() {
            for (e, x) in [(0, from), (1, to)] {
                if tangent_ok(a, v, c, x) && fs.visible(x, v) {
                    extra[e].push((k, dist(x, v)));
                }
            }
        }
        let mut to_target = vec![f64::INFINITY; nr];
        for &(k, d) in &extra[1] {
            to_target[k] = d;
        }
        let mut best = vec![f64::INFINITY; n];
        let mut prev = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        best[nr] = 0.0;
        heap.push(Item(0.0, nr));
        while let Some(Item(d, u)) = heap.pop() {
            if d > best[u] {
                continue;
            }
            if u == nr + 1 {
                break;
            }
            let mut relax = |v: usize, w: f64, heap: &mut BinaryHeap<Item>| {
                if d + w < best[v] {
                    best[v] = d + w;
                    prev[v] = u;
                    heap.push(Item(d + w, v));
                }
            };
            if u == nr {
                for &(k, w) in &extra[0] {
                    relax(k, w, &mut heap);
                }
            } else {
                for &(k, w) in &adj[u] {
                    relax(k, w, &mut heap);
                }
                if to_target[u].is_finite() {
                    relax(nr + 1, to_target[u], &mut heap);
                }
            }
        }
        if !best[nr + 1].is_finite() {
            return Err(OptimalError::NoPath {
                from: leg[0].0.clone(),
                to: leg[1].0.clone(),
                reason: "obstacles separate them".into(),
            });
        }
        length += best[nr + 1];
        let mut seq = Vec::new();
        let mut u = prev[nr + 1];
        while u != nr {
            seq.push(reflex[u].1);
            u = prev[u];
        }
        seq.reverse();
        path.extend(seq);
        path.push(to);
    }
    Ok(OptimalPath { length, path })
}

//! Distance along the surface between two of its points: a shortest path through the vertices
//! and [`STEINER`] points placed evenly along every edge, straight across each triangle between
//! any two of its points (Lanthier, Maheshwari and Sack's approximation of the polyhedral
//! geodesic), then straightened: each crossing slides along its edge to where the path is
//! shortest, so the path becomes the exact geodesic through the edges it crosses. Within 0.2 % of
//! the exact value on a sphere and a cylinder (tested). A* search, guided by the straight distance
//! to the target, explores the corridor between the points rather than the whole surface.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};

use glam::Vec3;
use serde::Serialize;

use crate::MeasureError;
use crate::surface::Surface;

/// Points along each edge besides its ends.
pub const STEINER: u32 = 5;

/// A point on the surface: where it is and the triangle it lies on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfacePoint {
    pub point: Vec3,
    pub triangle: u32,
}

/// The shortest path found, from the first point to the second.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfacePath {
    pub length: f32,
    pub points: Vec<Vec3>,
}

/// The stage the search reports.
pub const STAGE: &str = "Measuring along the surface";

/// The distance along `surface` from `from` to `to`, with its path. `cancel` stops a long search;
/// `progress` gets how much of the straight distance the search front has covered.
pub fn surface_distance(
    surface: &Surface,
    from: SurfacePoint,
    to: SurfacePoint,
    cancel: &vena_mesh::Cancel,
    progress: &vena_mesh::Progress,
) -> Result<SurfacePath, MeasureError> {
    surface.check(from.triangle)?;
    surface.check(to.triangle)?;
    if from.triangle == to.triangle {
        return Ok(SurfacePath { length: (to.point - from.point).length(), points: vec![from.point, to.point] });
    }
    let graph = Graph { s: surface };
    let mut best: HashMap<u32, (f32, u32), Fast> = HashMap::default();
    let mut heap = BinaryHeap::new();
    let guess = |p: Vec3| (to.point - p).length();
    let mut nodes = Vec::with_capacity(3 + 3 * STEINER as usize);
    graph.nodes_of(from.triangle, &mut nodes);
    for &n in &nodes {
        let g = (graph.position(n) - from.point).length();
        if best.get(&n).is_none_or(|&(old, _)| g < old) {
            best.insert(n, (g, SOURCE));
            heap.push(Reverse((key(g + guess(graph.position(n))), n)));
        }
    }
    let mut goal = vec![];
    graph.nodes_of(to.triangle, &mut goal);
    let mut found: Option<(f32, u32)> = None;
    let mut pops = 0u32;
    let whole = guess(from.point).max(f32::MIN_POSITIVE);
    let mut nearest = whole;
    let mut around = Vec::new();
    while let Some(Reverse((f, n))) = heap.pop() {
        if found.is_some_and(|(d, _)| f32::from_bits(f) >= d) {
            break;
        }
        pops += 1;
        let (g, _) = best[&n];
        let p = graph.position(n);
        if pops.is_multiple_of(4096) {
            if cancel.is_cancelled() {
                return Err(MeasureError::Cancelled);
            }
            progress.report(STAGE, 1.0 - nearest / whole);
        }
        nearest = nearest.min(guess(p));
        if key(g + guess(p)) != f {
            continue; // a stale entry
        }
        if goal.contains(&n) {
            let d = g + (to.point - p).length();
            if found.is_none_or(|(old, _)| d < old) {
                found = Some((d, n));
            }
        }
        graph.triangles_at(n, &mut around);
        for &t in &around {
            graph.nodes_of(t, &mut nodes);
            for &m in &nodes {
                if m == n {
                    continue;
                }
                let q = graph.position(m);
                let gm = g + (q - p).length();
                if best.get(&m).is_none_or(|&(old, _)| gm < old) {
                    best.insert(m, (gm, n));
                    heap.push(Reverse((key(gm + guess(q)), m)));
                }
            }
        }
    }
    let (_, last) = found.ok_or(MeasureError::NotConnected)?;
    let mut nodes = vec![];
    let mut n = last;
    while n != SOURCE {
        nodes.push(n);
        n = best[&n].1;
    }
    nodes.reverse();
    Ok(graph.straighten(from.point, &nodes, to.point))
}

const SOURCE: u32 = u32::MAX;

/// Non-negative floats order as their bits do.
fn key(d: f32) -> u32 {
    d.max(0.0).to_bits()
}

/// The vertices and the edges' inner points, numbered: vertices first, then `STEINER` per edge.
struct Graph<'a> {
    s: &'a Surface,
}

impl Graph<'_> {
    fn position(&self, n: u32) -> Vec3 {
        let v = self.s.positions.len() as u32;
        if n < v {
            return self.s.positions[n as usize];
        }
        let (e, j) = ((n - v) / STEINER, (n - v) % STEINER);
        let [a, b] = self.s.edges.ends[e as usize];
        let f = (j + 1) as f32 / (STEINER + 1) as f32;
        self.s.positions[a as usize].lerp(self.s.positions[b as usize], f)
    }

    /// The path through `nodes`, each inner point then slid along its own edge to where it makes
    /// the path shortest, sweep after sweep: the path keeps crossing the same edges, but no longer
    /// only at the placed points, so it comes to the exact geodesic through those edges.
    fn straighten(&self, from: Vec3, nodes: &[u32], to: Vec3) -> SurfacePath {
        let v = self.s.positions.len() as u32;
        let edge = |n: u32| {
            (n >= v).then(|| {
                let [a, b] = self.s.edges.ends[((n - v) / STEINER) as usize];
                (self.s.positions[a as usize], self.s.positions[b as usize])
            })
        };
        let mut points: Vec<Vec3> =
            std::iter::once(from).chain(nodes.iter().map(|&n| self.position(n))).chain([to]).collect();
        let edges: Vec<Option<(Vec3, Vec3)>> =
            std::iter::once(None).chain(nodes.iter().map(|&n| edge(n))).chain([None]).collect();
        let length = |p: &[Vec3]| p.windows(2).map(|w| (w[1] - w[0]).length()).sum::<f32>();
        let mut before = length(&points);
        for _ in 0..500 {
            for k in 1..points.len() - 1 {
                let Some((a, b)) = edges[k] else { continue };
                let (prev, next) = (points[k - 1], points[k + 1]);
                let cost = |s: f32| {
                    let q = a.lerp(b, s);
                    (q - prev).length() + (q - next).length()
                };
                // The cost is convex along the edge: a golden-section search finds its least.
                let (mut lo, mut hi) = (0f32, 1f32);
                for _ in 0..40 {
                    let (m1, m2) = (hi - (hi - lo) * 0.618_034, lo + (hi - lo) * 0.618_034);
                    if cost(m1) < cost(m2) { hi = m2 } else { lo = m1 }
                }
                let s = 0.5 * (lo + hi);
                if cost(s) < (points[k] - prev).length() + (points[k] - next).length() {
                    points[k] = a.lerp(b, s);
                }
            }
            let now = length(&points);
            if before - now <= now * 1e-7 {
                break;
            }
            before = now;
        }
        SurfacePath { length: length(&points), points }
    }

    fn nodes_of(&self, t: u32, out: &mut Vec<u32>) {
        out.clear();
        out.extend_from_slice(&self.s.triangles[t as usize]);
        let v = self.s.positions.len() as u32;
        for h in 3 * t..3 * t + 3 {
            let e = self.s.edges.of_half_edge[h as usize];
            out.extend((0..STEINER).map(|j| v + e * STEINER + j));
        }
    }

    fn triangles_at(&self, n: u32, out: &mut Vec<u32>) {
        out.clear();
        let v = self.s.positions.len() as u32;
        if n < v {
            out.extend_from_slice(self.s.fans.around(n));
        } else {
            out.extend_from_slice(self.s.triangles_of_edge((n - v) / STEINER));
        }
    }
}

/// A quick hash for node numbers (std's default is made to resist attacks, which these are not).
#[derive(Default)]
struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn write_u32(&mut self, n: u32) {
        self.0 = (u64::from(n) ^ 0x9e37_79b9_7f4a_7c15).wrapping_mul(0xbf58_476d_1ce4_e5b9).rotate_right(29);
    }
}

type Fast = BuildHasherDefault<FastHasher>;

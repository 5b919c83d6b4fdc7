//! Edge and adjacency structure, built once per mesh: which triangles meet at each vertex, which
//! triangle lies across each edge, and the connected components. Orientation, statistics and
//! subdivision all read it.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

/// A half-edge `h = 3 t + i` runs from corner `i` of triangle `t` to corner `(i + 1) % 3`.
pub const BOUNDARY: u32 = u32::MAX;
/// Marks a half-edge whose edge is shared by three or more triangles.
pub const NON_MANIFOLD: u32 = u32::MAX - 1;

/// Adjacency of a triangle mesh.
#[derive(Debug, Clone)]
pub struct Topology {
    /// `vertex_triangles[vertex_offsets[v]..vertex_offsets[v + 1]]` are the triangles around `v`,
    /// in increasing order.
    pub vertex_offsets: Vec<u32>,
    pub vertex_triangles: Vec<u32>,
    /// For each half-edge, the neighbour's half-edge along the same edge, or [`BOUNDARY`] / [`NON_MANIFOLD`].
    pub opposite: Vec<u32>,
}

impl Topology {
    /// Builds the adjacency; `triangles` must not repeat a vertex within a triangle.
    pub fn build(vertex_count: usize, triangles: &[[u32; 3]]) -> Topology {
        let (vertex_offsets, vertex_triangles) = vertex_fans(vertex_count, triangles);
        let mut opposite = vec![BOUNDARY; triangles.len() * 3];
        let fans = Fans { offsets: &vertex_offsets, triangles: &vertex_triangles };
        opposite.par_chunks_mut(3 * 4096).enumerate().for_each(|(chunk, out)| {
            let first = chunk * 4096;
            for (k, slot) in out.iter_mut().enumerate() {
                let t = first + k / 3;
                let i = k % 3;
                *slot = find_opposite(triangles, &fans, t as u32, i);
            }
        });
        Topology { vertex_offsets, vertex_triangles, opposite }
    }

    pub fn triangles_around(&self, vertex: u32) -> &[u32] {
        let v = vertex as usize;
        &self.vertex_triangles[self.vertex_offsets[v] as usize..self.vertex_offsets[v + 1] as usize]
    }

    /// Counts boundary edges and non-manifold edges (each edge once, not each half-edge).
    pub fn edge_counts(&self, triangles: &[[u32; 3]]) -> EdgeCounts {
        let opp = &self.opposite;
        let (boundary, non_manifold_half, interior_half) = opp
            .par_chunks(3 * 4096)
            .map(|c| {
                let mut counts = (0u64, 0u64, 0u64);
                for &o in c {
                    match o {
                        BOUNDARY => counts.0 += 1,
                        NON_MANIFOLD => counts.1 += 1,
                        _ => counts.2 += 1,
                    }
                }
                counts
            })
            .reduce(|| (0, 0, 0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2));
        let non_manifold = if non_manifold_half == 0 { 0 } else { count_non_manifold_edges(opp, triangles) };
        EdgeCounts { boundary, non_manifold, interior: interior_half / 2, non_manifold_half_edges: non_manifold_half }
    }
}

/// How the edges of a mesh are shared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EdgeCounts {
    /// Edges used by exactly one triangle.
    pub boundary: u64,
    /// Edges used by three or more triangles.
    pub non_manifold: u64,
    /// Edges used by exactly two triangles.
    pub interior: u64,
    pub non_manifold_half_edges: u64,
}

impl EdgeCounts {
    pub fn total(&self) -> u64 {
        self.boundary + self.non_manifold + self.interior
    }
}

struct Fans<'a> {
    offsets: &'a [u32],
    triangles: &'a [u32],
}

/// The half-edge across from half-edge `i` of triangle `t`, found by scanning the fan of its start vertex.
fn find_opposite(triangles: &[[u32; 3]], fans: &Fans<'_>, t: u32, i: usize) -> u32 {
    let tri = triangles[t as usize];
    let a = tri[i];
    let b = tri[(i + 1) % 3];
    let fan = &fans.triangles[fans.offsets[a as usize] as usize..fans.offsets[a as usize + 1] as usize];
    let mut found = BOUNDARY;
    for &s in fan {
        if s == t {
            continue;
        }
        let o = triangles[s as usize];
        // Position of `a` in `o`, then whether `b` follows or precedes it.
        let j = if o[0] == a {
            0
        } else if o[1] == a {
            1
        } else {
            2
        };
        let k = if o[(j + 2) % 3] == b {
            (j + 2) % 3 // half-edge b -> a: consistent orientation
        } else if o[(j + 1) % 3] == b {
            j // half-edge a -> b: the neighbour is wound the other way
        } else {
            continue;
        };
        if found != BOUNDARY {
            return NON_MANIFOLD;
        }
        found = s * 3 + k as u32;
    }
    found
}

/// The vertex → triangle fans as a CSR table, filled in parallel so that each fan is in triangle order.
fn vertex_fans(vertex_count: usize, triangles: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let parts = rayon::current_num_threads().clamp(1, 8).min(triangles.len() / 65536 + 1);
    let part_len = triangles.len().div_ceil(parts.max(1)).max(1);
    let counts: Vec<Vec<u32>> = triangles
        .par_chunks(part_len)
        .map(|part| {
            let mut c = vec![0u32; vertex_count];
            for t in part {
                for &v in t {
                    c[v as usize] += 1;
                }
            }
            c
        })
        .collect();
    // offsets[v] = fans before v; each part starts where the earlier parts' share of v ends.
    let mut offsets = vec![0u32; vertex_count + 1];
    let mut starts: Vec<Vec<u32>> = counts.iter().map(|_| vec![0u32; vertex_count]).collect();
    let mut running = 0u32;
    for v in 0..vertex_count {
        offsets[v] = running;
        for (p, c) in counts.iter().enumerate() {
            starts[p][v] = running;
            running += c[v];
        }
    }
    offsets[vertex_count] = running;
    drop(counts);
    // Parts write disjoint slots of one array; relaxed atomic stores are plain stores on common
    // hardware and let the parts share it without unsafe code.
    let fans: Vec<AtomicU32> = (0..running).map(|_| AtomicU32::new(0)).collect();
    triangles.par_chunks(part_len).zip(starts.par_iter_mut()).enumerate().for_each(|(p, (part, cursor))| {
        for (k, t) in part.iter().enumerate() {
            let tri = (p * part_len + k) as u32;
            for &v in t {
                let slot = &mut cursor[v as usize];
                fans[*slot as usize].store(tri, Ordering::Relaxed);
                *slot += 1;
            }
        }
    });
    let fans: Vec<u32> = fans.into_iter().map(AtomicU32::into_inner).collect();
    (offsets, fans)
}

fn count_non_manifold_edges(opposite: &[u32], triangles: &[[u32; 3]]) -> u64 {
    let mut edges: Vec<(u32, u32)> = opposite
        .iter()
        .enumerate()
        .filter(|(_, o)| **o == NON_MANIFOLD)
        .map(|(h, _)| {
            let t = triangles[h / 3];
            let (a, b) = (t[h % 3], t[(h + 1) % 3]);
            (a.min(b), a.max(b))
        })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges.len() as u64
}

/// Disjoint sets over `0..n` with path halving; roots are the smallest member, so labels are stable.
#[derive(Debug, Clone)]
pub struct DisjointSets {
    parent: Vec<u32>,
}

impl DisjointSets {
    pub fn new(n: usize) -> Self {
        Self { parent: (0..n as u32).collect() }
    }

    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }

    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }

    /// Dense labels `0..count` in order of each set's smallest member, and the count.
    pub fn labels(&mut self) -> (Vec<u32>, u32) {
        let n = self.parent.len();
        let mut label = vec![u32::MAX; n];
        let mut count = 0u32;
        for x in 0..n as u32 {
            let r = self.find(x);
            if label[r as usize] == u32::MAX {
                label[r as usize] = count;
                count += 1;
            }
            label[x as usize] = label[r as usize];
        }
        (label, count)
    }
}

/// Connected components of a mesh's triangles (triangles sharing a vertex are connected, as in VTK
/// and 3D Slicer): a label per triangle, in order of each component's first triangle.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    pub triangle_labels: Vec<u32>,
    pub count: u32,
}

impl Components {
    pub fn compute(vertex_count: usize, triangles: &[[u32; 3]]) -> Components {
        let mut sets = DisjointSets::new(vertex_count);
        for t in triangles {
            sets.union(t[0], t[1]);
            sets.union(t[0], t[2]);
        }
        // Label by first triangle, not by smallest vertex, so labels follow the file's order.
        let mut root_label = vec![u32::MAX; vertex_count];
        let mut count = 0u32;
        let triangle_labels = triangles
            .iter()
            .map(|t| {
                let r = sets.find(t[0]) as usize;
                if root_label[r] == u32::MAX {
                    root_label[r] = count;
                    count += 1;
                }
                root_label[r]
            })
            .collect();
        Components { triangle_labels, count }
    }

    /// Triangle count per component.
    pub fn sizes(&self) -> Vec<u64> {
        let mut sizes = vec![0u64; self.count as usize];
        for &l in &self.triangle_labels {
            sizes[l as usize] += 1;
        }
        sizes
    }
}

//! Edge and adjacency structure, built once per mesh: which triangles meet at each vertex, which
//! triangle lies across each edge, and the connected components. Orientation, statistics and
//! subdivision all read it. Everything is built in parallel.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

/// A half-edge `h = 3 t + i` runs from corner `i` of triangle `t` to corner `(i + 1) % 3`.
pub const BOUNDARY: u32 = u32::MAX;
/// Marks a half-edge whose edge is shared by three or more triangles.
pub const NON_MANIFOLD: u32 = u32::MAX - 1;

/// Which triangles meet at each vertex, as a compressed table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VertexFans {
    /// `triangles[offsets[v]..offsets[v + 1]]` are the triangles around `v`, in increasing order.
    pub offsets: Vec<u32>,
    pub triangles: Vec<u32>,
}

impl VertexFans {
    pub fn build(vertex_count: usize, triangles: &[[u32; 3]]) -> VertexFans {
        let (offsets, triangles) = vertex_fans(vertex_count, triangles);
        VertexFans { offsets, triangles }
    }

    pub fn around(&self, vertex: u32) -> &[u32] {
        let v = vertex as usize;
        &self.triangles[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }
}

/// Edge adjacency of a triangle mesh: the triangle across each edge.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    /// For each half-edge, the neighbour's half-edge along the same edge, or [`BOUNDARY`] / [`NON_MANIFOLD`].
    pub opposite: Vec<u32>,
    /// Edges shared by two triangles that run it the same way (faces wound against each other).
    pub inconsistent_edges: u64,
}

impl Topology {
    /// Builds the adjacency; `triangles` must not repeat a vertex within a triangle. The vertex
    /// fans it needs are dropped afterwards (build them with [`VertexFans`] where they are wanted).
    pub fn build(vertex_count: usize, triangles: &[[u32; 3]]) -> Topology {
        let (opposite, inconsistent_half_edges, _) = opposites_by_edge(vertex_count, triangles, false);
        Topology { opposite, inconsistent_edges: inconsistent_half_edges / 2 }
    }

    /// The adjacency and the undirected edges (numbered, with their ends), in one pass.
    pub fn build_with_edges(vertex_count: usize, triangles: &[[u32; 3]]) -> (Topology, Edges) {
        let (opposite, inconsistent_half_edges, edges) = opposites_by_edge(vertex_count, triangles, true);
        let edges = edges.unwrap_or(Edges { of_half_edge: Vec::new(), ends: Vec::new(), first_half: Vec::new() });
        (Topology { opposite, inconsistent_edges: inconsistent_half_edges / 2 }, edges)
    }

    /// Updates the structure after the triangles marked in `flipped` had corners 1 and 2 swapped
    /// (the fans stay; half-edge `i` of a flipped triangle becomes `2 - i`).
    pub fn apply_flips(&mut self, triangles: &[[u32; 3]], flipped: &[bool]) {
        let map = |h: u32| if h >= NON_MANIFOLD || !flipped[(h / 3) as usize] { h } else { h - h % 3 + (2 - h % 3) };
        let old = &self.opposite;
        let new: Vec<u32> = (0..old.len())
            .into_par_iter()
            .with_min_len(1 << 14)
            .map(|h| {
                let t = h / 3;
                let i = h % 3;
                let before = if flipped[t] { 3 * t + (2 - i) } else { h };
                map(old[before])
            })
            .collect();
        self.opposite = new;
        self.inconsistent_edges = count_inconsistent(triangles, &self.opposite) / 2;
    }

    /// Every edge shared by exactly two triangles that run it in opposite directions: a closed,
    /// consistently oriented surface (after orientation: outward, so its back faces are never seen).
    pub fn is_closed_and_consistent(&self) -> bool {
        self.inconsistent_edges == 0 && !self.opposite.par_iter().with_min_len(1 << 14).any(|&o| o >= NON_MANIFOLD)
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

/// The undirected edges of a mesh, numbered in the order of their smallest half-edge: every
/// half-edge's edge number, each edge's two ends (the smaller vertex first) and its smallest
/// half-edge. Half-edges along a non-manifold edge share its number too.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edges {
    pub of_half_edge: Vec<u32>,
    pub ends: Vec<[u32; 2]>,
    pub first_half: Vec<u32>,
}

impl Edges {
    pub fn count(&self) -> usize {
        self.ends.len()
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

/// Whether half-edge `h` and its manifold neighbour `o` run their edge the same way.
#[inline]
fn same_direction(triangles: &[[u32; 3]], h: usize, o: u32) -> bool {
    let o = o as usize;
    triangles[h / 3][h % 3] == triangles[o / 3][o % 3]
}

fn count_inconsistent(triangles: &[[u32; 3]], opposite: &[u32]) -> u64 {
    opposite
        .par_iter()
        .enumerate()
        .with_min_len(1 << 14)
        .filter(|&(h, &o)| o < NON_MANIFOLD && same_direction(triangles, h, o))
        .count() as u64
}

/// Memory the adjacency keeps per triangle: the opposite of each of its three half-edges.
pub const BYTES_PER_TRIANGLE: usize = 12;

/// Memory building the adjacency needs per triangle at its peak, beyond the mesh itself: the
/// result, the buckets (4 bytes per half-edge), their offsets and each counting part's counters
/// (4 bytes per vertex each; a closed surface has about half as many vertices as triangles).
pub const BUILD_BYTES_PER_TRIANGLE: usize = BYTES_PER_TRIANGLE + 12 + 2 + 2 * MAX_PARTS;

/// The opposite of every half-edge, by bucketing each half-edge under the smaller vertex of its
/// edge (a CSR table filled in parallel, as for the fans) and matching within each small bucket.
/// One pass over the triangles to count, one to fill, one over the buckets: time and memory
/// linear in the triangles ([`BUILD_BYTES_PER_TRIANGLE`]). (Bounding memory instead by cutting the
/// vertices into ranges, each reading every triangle, made the time grow with the square of the size.)
fn opposites_by_edge(vertex_count: usize, triangles: &[[u32; 3]], want_edges: bool) -> (Vec<u32>, u64, Option<Edges>) {
    // Zeroed memory comes from the system untouched; every half-edge is written exactly once below.
    let mut opposite = vec![0u32; triangles.len() * 3];
    let (inconsistent, later_non_manifold) = match_half_edges(vertex_count, triangles, atomic_u32(&mut opposite));
    let edges = want_edges.then(|| number_edges(triangles, &opposite, later_non_manifold));
    (opposite, inconsistent, edges)
}

/// Buckets of consecutive smaller vertices matched by one task.
const BUCKETS_PER_TASK: usize = 8192;

/// Fills `opposite` for every half-edge. Returns the inconsistent half-edges, and each half-edge
/// of a non-manifold edge that is not the edge's smallest, with that smallest one.
fn match_half_edges(vertex_count: usize, triangles: &[[u32; 3]], opposite: &[AtomicU32]) -> (u64, Vec<(u32, u32)>) {
    let smaller = |t: &[u32; 3], i: usize| t[i].min(t[(i + 1) % 3]) as usize;
    let (part_len, offsets, mut starts, total) = counted_slots(triangles, vertex_count, |t, c| {
        for i in 0..3 {
            c[smaller(t, i)] += 1;
        }
    });
    // Each bucket lists its half-edges (4 bytes each, in triangle order); matching reads their ends
    // from the triangles, which lie near each other (they share the bucket's vertex). Carrying
    // the ends in 8-byte entries instead was no faster and took 12 more bytes per triangle.
    let mut entries = vec![0u32; total as usize];
    let shared = atomic_u32(&mut entries);
    triangles.par_chunks(part_len).zip(starts.par_iter_mut()).enumerate().for_each(|(p, (part, cursor))| {
        for (k, t) in part.iter().enumerate() {
            let tri = p * part_len + k;
            for i in 0..3 {
                let slot = &mut cursor[smaller(t, i)];
                shared[*slot as usize].store((3 * tri + i) as u32, Ordering::Relaxed);
                *slot += 1;
            }
        }
    });
    drop(starts);
    let entries = &entries;
    (0..vertex_count.div_ceil(BUCKETS_PER_TASK))
        .into_par_iter()
        .map(|task| {
            let vertices = task * BUCKETS_PER_TASK..((task + 1) * BUCKETS_PER_TASK).min(vertex_count);
            let mut inconsistent = 0u64;
            let mut later = Vec::new();
            let mut run = Vec::new();
            for v in vertices {
                let bucket = &entries[offsets[v] as usize..offsets[v + 1] as usize];
                // Entry: half-edge (low 32 bits), the edge's larger vertex (bits 32..62), and whether
                // the half-edge runs from the smaller vertex to the larger (bit 63).
                run.clear();
                run.extend(bucket.iter().map(|&h| {
                    let t = &triangles[h as usize / 3];
                    let (a, b) = (t[h as usize % 3], t[(h as usize + 1) % 3]);
                    let (hi, up) = if a < b { (b, 1u64) } else { (a, 0u64) };
                    u64::from(h) | (u64::from(hi) << 32) | (up << 63)
                }));
                inconsistent += match_bucket(&mut run, opposite, &mut later);
            }
            (inconsistent, later)
        })
        .reduce(
            || (0, Vec::new()),
            |(a, mut x), (b, y)| {
                x.extend(y);
                (a + b, x)
            },
        )
}

/// Matches the half-edges of one bucket (all with the same smaller vertex): sorted by larger vertex,
/// then half-edge, each edge's half-edges form one run. Returns the inconsistent half-edges.
#[inline]
fn match_bucket(run: &mut [u64], opposite: &[AtomicU32], later: &mut Vec<(u32, u32)>) -> u64 {
    run.sort_unstable_by_key(|e| e & !(1 << 63));
    let other = |e: u64| (e >> 32) & 0x7FFF_FFFF;
    let h = |e: u64| e as u32 as usize;
    let mut inconsistent = 0;
    let mut i = 0;
    while i < run.len() {
        let mut j = i + 1;
        while j < run.len() && other(run[j]) == other(run[i]) {
            j += 1;
        }
        match j - i {
            1 => opposite[h(run[i])].store(BOUNDARY, Ordering::Relaxed),
            2 => {
                let (e, f) = (run[i], run[i + 1]);
                opposite[h(e)].store(f as u32, Ordering::Relaxed);
                opposite[h(f)].store(e as u32, Ordering::Relaxed);
                if (e >> 63) == (f >> 63) {
                    inconsistent += 2;
                }
            }
            _ => {
                for &e in &run[i..j] {
                    opposite[h(e)].store(NON_MANIFOLD, Ordering::Relaxed);
                }
                later.extend(run[i + 1..j].iter().map(|&e| (e as u32, run[i] as u32)));
            }
        }
        i = j;
    }
    inconsistent
}

/// Numbers the undirected edges in the order of their smallest half-edge, so that edges come in
/// triangle order (what reads them next walks the triangles too). `later_non_manifold` maps each
/// half-edge of a non-manifold edge, other than the edge's smallest, to that smallest.
fn number_edges(triangles: &[[u32; 3]], opposite: &[u32], mut later_non_manifold: Vec<(u32, u32)>) -> Edges {
    later_non_manifold.sort_unstable();
    let owner_of = |h: usize| -> Option<u32> {
        match opposite[h] {
            BOUNDARY => None,
            NON_MANIFOLD => {
                later_non_manifold.binary_search_by_key(&(h as u32), |&(x, _)| x).ok().map(|i| later_non_manifold[i].1)
            }
            o => (o < h as u32).then_some(o),
        }
    };
    const CHUNK: usize = 3 * 8192;
    let halves = opposite.len();
    let counts: Vec<usize> = (0..halves.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(halves)).filter(|&h| owner_of(h).is_none()).count())
        .collect();
    let total: usize = counts.iter().sum();
    let mut ends = vec![[0u32; 2]; total];
    let mut first_half = vec![0u32; total];
    let mut of_half_edge = vec![0u32; halves];
    // Each chunk's edges are one contiguous run of numbers: hand each chunk its runs.
    let mut runs = Vec::with_capacity(counts.len());
    let (mut rest_ends, mut rest_first, mut next) = (&mut ends[..], &mut first_half[..], 0u32);
    for &c in &counts {
        let (e, re) = rest_ends.split_at_mut(c);
        let (f, rf) = rest_first.split_at_mut(c);
        runs.push((next, e, f));
        (rest_ends, rest_first, next) = (re, rf, next + c as u32);
    }
    let edge_of = atomic_u32(&mut of_half_edge);
    runs.into_par_iter().enumerate().for_each(|(c, (first_id, ends, first_half))| {
        let mut k = 0;
        for h in c * CHUNK..((c + 1) * CHUNK).min(halves) {
            if owner_of(h).is_some() {
                continue;
            }
            let t = triangles[h / 3];
            let (a, b) = (t[h % 3], t[(h + 1) % 3]);
            ends[k] = [a.min(b), a.max(b)];
            first_half[k] = h as u32;
            edge_of[h].store(first_id + k as u32, Ordering::Relaxed);
            k += 1;
        }
    });
    // The other half-edges take their owner's number (owners were all numbered above).
    (0..halves.div_ceil(CHUNK)).into_par_iter().for_each(|c| {
        for h in c * CHUNK..((c + 1) * CHUNK).min(halves) {
            if let Some(o) = owner_of(h) {
                edge_of[h].store(edge_of[o as usize].load(Ordering::Relaxed), Ordering::Relaxed);
            }
        }
    });
    Edges { of_half_edge, ends, first_half }
}

/// Lets parallel workers write disjoint, interleaved elements of one array without locks.
fn atomic_u32(v: &mut [u32]) -> &[AtomicU32] {
    // SAFETY: AtomicU32 has the size and alignment of u32 (documented by std), the exclusive
    // borrow guarantees no other access for the returned lifetime, and all access through the
    // returned slice is atomic.
    #[allow(unsafe_code)]
    unsafe {
        std::slice::from_raw_parts(v.as_mut_ptr().cast::<AtomicU32>(), v.len())
    }
}

/// At most this many parts count and fill a CSR table: each part keeps a counter per bucket.
const MAX_PARTS: usize = 4;

/// The counting pass of a parallel CSR fill: triangles are cut into parts, each part counts the
/// entries `count` adds to each of `len` buckets (a generic closure, inlined: a hot loop), and each
/// part gets its own running slot in every bucket, after the earlier parts' (so entries keep
/// triangle order). Returns the part length, the buckets' offsets (`len + 1`), each part's first
/// slot per bucket (the counts, turned into slots in place), and the total.
fn counted_slots(
    triangles: &[[u32; 3]],
    len: usize,
    count: impl Fn(&[u32; 3], &mut [u32]) + Sync,
) -> (usize, Vec<u32>, Vec<Vec<u32>>, u32) {
    let parts = rayon::current_num_threads().clamp(1, MAX_PARTS).min(triangles.len() / 65536 + 1);
    let part_len = triangles.len().div_ceil(parts.max(1)).max(1);
    let mut slots: Vec<Vec<u32>> = triangles
        .par_chunks(part_len)
        .map(|part| {
            let mut c = vec![0u32; len];
            for t in part {
                count(t, &mut c);
            }
            c
        })
        .collect();
    let mut offsets = vec![0u32; len + 1];
    let mut running = 0u32;
    for v in 0..len {
        offsets[v] = running;
        for c in &mut slots {
            let n = c[v];
            c[v] = running;
            running += n;
        }
    }
    offsets[len] = running;
    (part_len, offsets, slots, running)
}

/// The vertex → triangle fans as a CSR table, filled in parallel so that each fan is in triangle order.
fn vertex_fans(vertex_count: usize, triangles: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let (part_len, offsets, mut starts, running) = counted_slots(triangles, vertex_count, |t, c| {
        for &v in t {
            c[v as usize] += 1;
        }
    });
    // Parts write disjoint, interleaved slots of one array: relaxed atomic stores, which are plain
    // stores on common hardware.
    let mut fans = vec![0u32; running as usize];
    let shared = atomic_u32(&mut fans);
    triangles.par_chunks(part_len).zip(starts.par_iter_mut()).enumerate().for_each(|(p, (part, cursor))| {
        for (k, t) in part.iter().enumerate() {
            let tri = (p * part_len + k) as u32;
            for &v in t {
                let slot = &mut cursor[v as usize];
                shared[*slot as usize].store(tri, Ordering::Relaxed);
                *slot += 1;
            }
        }
    });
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

/// Disjoint sets over `0..n` that many threads may join at once (lock-free: every link points a
/// root at a smaller root with a compare-and-swap), so the sets, and the smallest member that
/// represents each, do not depend on thread timing.
#[derive(Debug)]
pub struct DisjointSets {
    parent: Vec<AtomicU32>,
}

impl DisjointSets {
    pub fn new(n: usize) -> Self {
        Self { parent: (0..n as u32).into_par_iter().with_min_len(1 << 16).map(AtomicU32::new).collect() }
    }

    pub fn find(&self, mut x: u32) -> u32 {
        loop {
            let p = self.parent[x as usize].load(Ordering::Relaxed);
            if p == x {
                return x;
            }
            let g = self.parent[p as usize].load(Ordering::Relaxed);
            if g != p {
                // Path halving; losing the race only skips a shortcut.
                let _ = self.parent[x as usize].compare_exchange_weak(p, g, Ordering::Relaxed, Ordering::Relaxed);
            }
            x = g;
        }
    }

    pub fn union(&self, a: u32, b: u32) {
        let (mut a, mut b) = (a, b);
        loop {
            a = self.find(a);
            b = self.find(b);
            if a == b {
                return;
            }
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            if self.parent[hi as usize].compare_exchange(hi, lo, Ordering::AcqRel, Ordering::Relaxed).is_ok() {
                return;
            }
        }
    }

    /// How many sets there are.
    pub fn count(&self) -> usize {
        self.parent
            .par_iter()
            .enumerate()
            .with_min_len(1 << 16)
            .filter(|(x, p)| p.load(Ordering::Relaxed) == *x as u32)
            .count()
    }

    /// The smallest member of each element's set.
    pub fn roots(&self) -> Vec<u32> {
        (0..self.parent.len() as u32).into_par_iter().with_min_len(1 << 14).map(|x| self.find(x)).collect()
    }

    /// Dense labels `0..count` in order of each set's smallest member, and the count.
    pub fn labels(&self) -> (Vec<u32>, u32) {
        let roots = self.roots();
        let mut label = vec![u32::MAX; roots.len()];
        let mut count = 0u32;
        for (x, &r) in roots.iter().enumerate() {
            if r as usize == x {
                label[x] = count;
                count += 1;
            }
        }
        let labels = roots.par_iter().map(|&r| label[r as usize]).collect();
        (labels, count)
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
        let sets = DisjointSets::new(vertex_count);
        triangles.par_iter().with_min_len(1 << 12).for_each(|t| {
            sets.union(t[0], t[1]);
            sets.union(t[0], t[2]);
        });
        let roots: Vec<u32> = triangles.par_iter().with_min_len(1 << 14).map(|t| sets.find(t[0])).collect();
        // Label by first triangle, not by smallest vertex, so labels follow the file's order.
        let mut root_label = vec![u32::MAX; vertex_count];
        let mut count = 0u32;
        for &r in &roots {
            if root_label[r as usize] == u32::MAX {
                root_label[r as usize] = count;
                count += 1;
            }
        }
        let triangle_labels = roots.par_iter().map(|&r| root_label[r as usize]).collect();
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

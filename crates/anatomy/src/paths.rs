//! Minimal paths through the inside of the vessel: Dijkstra on the 26-connected voxel grid with a
//! step cost of 1/R² (R the distance to the wall), which keeps the paths in the middle of the lumen
//! as VMTK's 1/R fast marching does, but more firmly. All paths come from one search from the
//! source, so they form a tree by construction: where two paths part is a bifurcation.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet};

use glam::Vec3;

use crate::grid::Grid;
use crate::{AnatomyError, Cancel};

pub(crate) const NONE: u32 = u32::MAX;

/// Distances and the shortest-path tree from one voxel.
pub(crate) struct Search {
    pub cost: Vec<f32>,
    pub parent: Vec<u32>,
}

#[derive(PartialEq)]
struct Item(f32, u32);

impl Eq for Item {}

impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Searches from `source` until every voxel in `targets` is settled (or all, when empty).
pub(crate) fn search(grid: &Grid, source: usize, targets: &[usize], cancel: &Cancel) -> Result<Search, AnatomyError> {
    let [nx, ny, _] = grid.dims;
    let mut steps: Vec<(isize, f32)> = Vec::with_capacity(26);
    for dz in -1isize..=1 {
        for dy in -1isize..=1 {
            for dx in -1isize..=1 {
                if (dx, dy, dz) != (0, 0, 0) {
                    let len = ((dx * dx + dy * dy + dz * dz) as f32).sqrt();
                    steps.push((dx + nx as isize * (dy + ny as isize * dz), len));
                }
            }
        }
    }
    let n = grid.inside.len();
    let mut cost = vec![f32::INFINITY; n];
    let mut parent = vec![NONE; n];
    let mut done = vec![false; n];
    let weight = |i: usize| {
        let r = grid.radius[i] / grid.voxel;
        1.0 / (r * r)
    };
    let mut remaining: HashSet<usize> = targets.iter().copied().collect();
    let mut heap = BinaryHeap::new();
    cost[source] = 0.0;
    heap.push(Item(0.0, source as u32));
    let mut settled = 0usize;
    while let Some(Item(c, v)) = heap.pop() {
        let v = v as usize;
        if done[v] {
            continue;
        }
        done[v] = true;
        settled += 1;
        if settled.is_multiple_of(65536) {
            cancel.check()?;
        }
        if !targets.is_empty() {
            remaining.remove(&v);
            if remaining.is_empty() {
                break;
            }
        }
        let wv = weight(v);
        for &(offset, len) in &steps {
            let u = (v as isize + offset) as usize;
            if !grid.inside[u] || done[u] {
                continue;
            }
            let next = c + len * 0.5 * (wv + weight(u));
            if next < cost[u] {
                cost[u] = next;
                parent[u] = v as u32;
                heap.push(Item(next, u as u32));
            }
        }
    }
    Ok(Search { cost, parent })
}

impl Search {
    /// The voxels from `target` back to the source, or `None` when it was not reached.
    pub fn path_to(&self, target: usize) -> Option<Vec<usize>> {
        if !self.cost[target].is_finite() {
            return None;
        }
        let mut path = vec![target];
        let mut v = target;
        while self.parent[v] != NONE {
            v = self.parent[v] as usize;
            path.push(v);
        }
        path.reverse();
        Some(path)
    }
}

/// The tips of the vessel tree seen from `seed`: voxels farthest along their own vessel, each
/// kept only if its path runs more than twice the radius of the vessel it joins before it
/// reaches the lumen around the paths already kept (a shorter one is a bump of the wall, not a vessel).
pub(crate) fn tips(grid: &Grid, from_seed: &Search) -> Vec<usize> {
    let [nx, ny, _] = grid.dims;
    let mut candidates: Vec<usize> = (0..grid.inside.len())
        .filter(|&i| grid.inside[i] && from_seed.cost[i].is_finite())
        .filter(|&i| {
            let [x, y, z] = grid.coords(i);
            let c = from_seed.cost[i];
            for dz in -1isize..=1 {
                for dy in -1isize..=1 {
                    for dx in -1isize..=1 {
                        let u = ((x as isize + dx)
                            + nx as isize * ((y as isize + dy) + ny as isize * (z as isize + dz)))
                            as usize;
                        if u != i && grid.inside[u] && from_seed.cost[u] > c {
                            return false;
                        }
                    }
                }
            }
            true
        })
        .collect();
    candidates.sort_by(|a, b| from_seed.cost[*b].total_cmp(&from_seed.cost[*a]));
    // The lumen around the paths kept so far: a path that reaches it has joined them. (Paths
    // along a wide ridge run side by side for long before they share a voxel.)
    let mut covered = vec![false; grid.inside.len()];
    let mut kept = Vec::new();
    for c in candidates {
        if covered[c] {
            continue;
        }
        let mut length = 0.0;
        let mut v = c;
        let mut path = vec![c];
        while !covered[v] && from_seed.parent[v] != NONE {
            let next = from_seed.parent[v] as usize;
            length += (grid.centre(next) - grid.centre(v)).length();
            v = next;
            path.push(v);
        }
        // The width of the vessel it joins, not of the spot where it joins (often near a wall).
        let joined = tip_radius(grid, from_seed, v).0;
        if !kept.is_empty() && length <= 2.0 * joined {
            continue;
        }
        for &p in &path {
            cover(grid, p, grid.radius[p], &mut covered);
        }
        kept.push(c);
    }
    kept
}

/// Marks the inside voxels within `radius` of voxel `v`.
fn cover(grid: &Grid, v: usize, radius: f32, covered: &mut [bool]) {
    let [x, y, z] = grid.coords(v);
    let r = (radius / grid.voxel).floor() as isize;
    let r2 = (radius / grid.voxel).powi(2);
    for dz in -r..=r {
        for dy in -r..=r {
            for dx in -r..=r {
                if (dx * dx + dy * dy + dz * dz) as f32 > r2 {
                    continue;
                }
                let q = [x as isize + dx, y as isize + dy, z as isize + dz];
                if q.iter().zip(grid.dims).any(|(&c, d)| c < 0 || c >= d as isize) {
                    continue;
                }
                let i = grid.index(q.map(|c| c as usize));
                if grid.inside[i] {
                    covered[i] = true;
                }
            }
        }
    }
}

/// The radius of the vessel a tip ends: the largest wall distance within a few radii of it.
pub(crate) fn tip_radius(grid: &Grid, search: &Search, tip: usize) -> (f32, Vec3) {
    let mut best: f32 = grid.radius[tip];
    let mut v = tip;
    let mut length = 0.0;
    let start = grid.centre(tip);
    let mut back = start;
    while search.parent[v] != NONE && length < 3.0 * best {
        let next = search.parent[v] as usize;
        length += (grid.centre(next) - grid.centre(v)).length();
        v = next;
        best = best.max(grid.radius[v]);
        back = grid.centre(v);
    }
    (best, (start - back).normalize_or_zero())
}

/// Where a branch of the voxel tree starts or stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Joint {
    /// The end with this index.
    End(usize),
    /// A voxel where paths part.
    Fork(usize),
}

/// A run of voxels between two joints.
pub(crate) struct VoxelBranch {
    pub voxels: Vec<usize>,
    pub start: Joint,
    pub stop: Joint,
    pub parent: Option<usize>,
}

/// Splits the union of the paths (each from the source, `source_end`, to an end) into branches.
pub(crate) fn voxel_tree(paths: &[(usize, Vec<usize>)], source_end: usize) -> Vec<VoxelBranch> {
    let mut children: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut end_at: HashMap<usize, usize> = HashMap::new();
    let Some(root) = paths.first().and_then(|(_, p)| p.first().copied()) else {
        return Vec::new();
    };
    for (end, path) in paths {
        if let Some(&last) = path.last() {
            end_at.entry(last).or_insert(*end);
        }
        for w in path.windows(2) {
            let kids = children.entry(w[0]).or_default();
            if !kids.contains(&w[1]) {
                kids.push(w[1]);
            }
        }
    }
    let joint_at = |v: usize, end_at: &HashMap<usize, usize>| match end_at.get(&v) {
        Some(&e) => Joint::End(e),
        None => Joint::Fork(v),
    };
    let mut branches: Vec<VoxelBranch> = Vec::new();
    // (first voxel, first step, parent branch)
    let mut stack: Vec<(usize, usize, Option<usize>)> = Vec::new();
    let start = Joint::End(source_end);
    for &k in children.get(&root).map(Vec::as_slice).unwrap_or(&[]) {
        stack.push((root, k, None));
    }
    let mut starts: HashMap<usize, Joint> = HashMap::new();
    starts.insert(root, start);
    while let Some((from, first, parent)) = stack.pop() {
        let mut voxels = vec![from, first];
        let mut v = first;
        loop {
            let kids = children.get(&v).map(Vec::as_slice).unwrap_or(&[]);
            if kids.len() != 1 || end_at.contains_key(&v) {
                break;
            }
            v = kids[0];
            voxels.push(v);
        }
        let id = branches.len();
        let stop = joint_at(v, &end_at);
        branches.push(VoxelBranch { voxels, start: starts[&from], stop, parent });
        let kids = children.get(&v).map(Vec::as_slice).unwrap_or(&[]);
        if !kids.is_empty() {
            // An end that other paths pass through is a joint too; branches go on from it.
            starts.insert(v, stop);
            for &k in kids {
                stack.push((v, k, Some(id)));
            }
        }
    }
    branches
}

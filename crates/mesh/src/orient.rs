//! Making faces consistently outward facing (SPEC §1.1a).
//!
//! Two steps. First, each surface patch (triangles connected across edges shared by exactly two
//! triangles) is made consistent: neighbours must traverse their shared edge in opposite
//! directions. Second, each patch is flipped if its signed volume is negative. Open patches — vessel
//! tubes cut at the inlets and outlets — get each boundary loop closed by a cone to the loop's
//! centroid before the volume is taken, so the sign is right even for bent tubes.
//!
//! Matching every edge costs about half as much as reading the file, so the default load does
//! less first: [`turn_by_volume`] turns the whole surface by its volume as wound, its open ends
//! found by the normals' pass without matching edges. That is the final answer for any file whose
//! patches are each wound consistently and all face one way (nearly every file); the edge check
//! ([`orient_loaded_with`]) runs afterwards, in a worker where a model is shown meanwhile, and
//! fixes the rest.

use glam::DVec3;

use rayon::prelude::*;

use crate::mesh::Mesh;
use crate::normals::{Winding, WoundVolume, compute_normals};
use crate::topology::{BOUNDARY, DisjointSets, NON_MANIFOLD, Topology};
use crate::warning::{Location, Warning};

/// Whether to fix the file's face order or keep it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Orientation {
    /// Turn the surface outward at once by its volume as wound ([`turn_by_volume`]), which is right
    /// whenever the file winds its patches consistently and all one way, and leave the
    /// edge-by-edge check that makes every patch consistent and outward to afterwards:
    /// [`crate::Loaded::confirm`], or [`orient_loaded_with`] in a worker while the model is
    /// shown (the default).
    #[default]
    Outward,
    /// Every patch consistent and outward, checked edge by edge before the load returns.
    Checked,
    /// Keep the winding exactly as the file lists it.
    KeepFile,
}

/// A surface turned outward by [`turn_by_volume`] and not yet checked edge by edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unchecked {
    /// The volume of its triangles as they are now (turned, when `turned`).
    pub wound: WoundVolume,
    /// Whether every triangle was turned from the file's winding.
    pub turned: bool,
}

/// What orientation changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OrientReport {
    pub patches: u32,
    /// Triangles flipped to agree with their patch.
    pub made_consistent: u64,
    /// Patches flipped because they faced inward.
    pub flipped_patches: u32,
    pub flipped_triangles: u64,
    /// Patches that cannot be oriented (Möbius-like): left as consistent as a spanning tree allows.
    pub non_orientable: u32,
}

/// The exact orientation, edge by edge: makes every patch consistent (each manifold edge joins
/// two triangles that cross it in opposite directions) and outward (its volume, open ends capped,
/// positive), flipping triangles in place. Contract: `topology` describes `triangles` on entry
/// and afterwards (it is updated where anything flips). Right for any winding the file has;
/// costs a pass over the edges. [`Orientation::Checked`] loads with it. Compare
/// [`turn_by_volume`], the quick turn of the whole surface that [`Orientation::Outward`] makes.
pub fn orient_edge_by_edge(
    positions: &[[f32; 3]],
    triangles: &mut [[u32; 3]],
    topology: &mut Topology,
) -> OrientReport {
    orient_edge_by_edge_with(positions, triangles, topology, None)
}

/// [`orient_edge_by_edge`], given the volume of the triangles as wound (from the normals' pass), which
/// saves a pass over them when the surface is one consistent patch.
pub fn orient_edge_by_edge_with(
    positions: &[[f32; 3]],
    triangles: &mut [[u32; 3]],
    topology: &mut Topology,
    wound: Option<&WoundVolume>,
) -> OrientReport {
    let (report, flip) = plan(positions, triangles, topology, wound, false);
    if let Some(flip) = flip {
        apply(triangles, &flip);
        topology.apply_flips(triangles, &flip);
    }
    report
}

/// Orients a mesh that was loaded with its file's winding ([`Orientation::KeepFile`]) as loading
/// it with [`Orientation::Checked`] would have: the same triangles, normals computed again and the
/// same warnings. `None` when nothing had to flip (the usual case), so a viewer can show the file at
/// once and check it afterwards without copying it. `topology` must describe `mesh` and describes
/// the result afterwards.
pub fn orient_loaded(mesh: &Mesh, topology: &mut Topology) -> (OrientReport, Option<Mesh>) {
    orient_loaded_with(mesh, topology, None)
}

/// [`orient_loaded`] of a mesh loaded with [`Orientation::Outward`], given what the load's turn
/// left to check ([`crate::Loaded::unchecked`]; `None`: the file's winding, unmeasured). The
/// report is of the whole orientation, from the file's winding.
pub fn orient_loaded_with(
    mesh: &Mesh,
    topology: &mut Topology,
    unchecked: Option<&Unchecked>,
) -> (OrientReport, Option<Mesh>) {
    let (report, flip) = plan_loaded(mesh, topology, unchecked);
    let Some(flip) = flip else { return (report, None) };
    let mut triangles = mesh.triangles.clone();
    apply(&mut triangles, &flip);
    topology.apply_flips(&triangles, &flip);
    let oriented = Mesh {
        normals: Some(compute_normals(&mesh.positions, &triangles)),
        positions: mesh.positions.clone(),
        triangles,
        colours: mesh.colours.clone(),
        groups: mesh.groups.clone(),
        point_data: mesh.point_data.clone(),
        cell_data: mesh.cell_data.clone(),
        warnings: warnings_after(&mesh.warnings, &report),
    };
    (report, Some(oriented))
}

/// [`orient_loaded_with`] in place, for a caller that owns the mesh.
pub fn orient_loaded_in_place(mesh: &mut Mesh, topology: &mut Topology, unchecked: Option<&Unchecked>) -> OrientReport {
    let (report, flip) = plan_loaded(mesh, topology, unchecked);
    if let Some(flip) = flip {
        apply(&mut mesh.triangles, &flip);
        topology.apply_flips(&mesh.triangles, &flip);
        mesh.normals = Some(compute_normals(&mesh.positions, &mesh.triangles));
    }
    mesh.warnings = warnings_after(&mesh.warnings, &report);
    report
}

/// [`plan`] for a loaded mesh, from what its load left to check.
fn plan_loaded(mesh: &Mesh, topology: &Topology, unchecked: Option<&Unchecked>) -> (OrientReport, Option<Vec<bool>>) {
    let turned = unchecked.is_some_and(|u| u.turned);
    plan(&mesh.positions, &mesh.triangles, topology, unchecked.map(|u| &u.wound), turned)
}

/// A load's warnings with those of orientation replaced by `report`'s.
fn warnings_after(warnings: &[Warning], report: &OrientReport) -> Vec<Warning> {
    let mut out: Vec<Warning> = warnings.iter().filter(|w| !ORIENT_KINDS.contains(&w.kind)).cloned().collect();
    for (kind, count, message) in warnings_of(report) {
        out.push(Warning { kind, location: Location::None, message, count });
    }
    out
}

/// The kinds of warning that orientation gives.
const ORIENT_KINDS: [&str; 3] = ["made-consistent", "flipped-inward", "non-orientable"];

/// The quick orientation, by volume: turns every triangle (and negates `normals`, which stay
/// exact) when the surface's volume as wound, with each open end capped, is clearly negative:
/// what [`Orientation::Outward`] does at once. Contract: right whenever the file winds its patches
/// consistently and all one way; otherwise what it leaves ([`Unchecked`]) must be finished by
/// [`orient_edge_by_edge`]'s check ([`orient_loaded_with`]) before the surface is called closed
/// and outward. The open ends come from the normals' pass ([`Winding`]); only the edges between their
/// vertices are matched. Its report claims one inward patch until [`orient_loaded_with`] checks.
pub fn turn_by_volume(
    positions: &[[f32; 3]],
    triangles: &mut [[u32; 3]],
    normals: Option<&mut [[f32; 3]]>,
    winding: &Winding,
) -> (OrientReport, Unchecked) {
    let wound = winding.volume;
    let open = open_half_edges(positions.len(), triangles, &winding.open_vertices);
    let volume = (wound.six_times + boundary_caps(positions, wound.origin, &open, 1)[0]) / 6.0;
    let turn = volume < 0.0 && volume < -1e-4 * crate::mesh::area_of(positions, triangles).powf(1.5);
    if !turn {
        return (OrientReport::default(), Unchecked { wound, turned: false });
    }
    triangles.par_iter_mut().for_each(|t| t.swap(1, 2));
    if let Some(normals) = normals {
        // 0 − x keeps a zero normal +0.
        normals.par_iter_mut().for_each(|n| *n = n.map(|c| 0.0 - c));
    }
    let report = OrientReport {
        patches: 1,
        flipped_patches: 1,
        flipped_triangles: triangles.len() as u64,
        ..OrientReport::default()
    };
    (report, Unchecked { wound: WoundVolume { six_times: -wound.six_times, ..wound }, turned: true })
}

/// The half-edges along which the winding does not close up, as (0, from, to): edges run once,
/// or by three or more triangles (as the topology counts them). Only edges between `open`
/// vertices can be such, so only those are matched.
fn open_half_edges(vertex_count: usize, triangles: &[[u32; 3]], open: &[u32]) -> Vec<(u32, u32, u32)> {
    if open.is_empty() {
        return Vec::new();
    }
    let mut is_open = vec![false; vertex_count];
    for &v in open {
        is_open[v as usize] = true;
    }
    let mut halves: Vec<(u64, u32, u32)> = triangles
        .par_chunks(1 << 14)
        .flat_map_iter(|part| {
            let mut out = Vec::new();
            for t in part {
                for i in 0..3 {
                    let (a, b) = (t[i], t[(i + 1) % 3]);
                    if is_open[a as usize] && is_open[b as usize] {
                        out.push(((u64::from(a.min(b)) << 32) | u64::from(a.max(b)), a, b));
                    }
                }
            }
            out
        })
        .collect();
    halves.par_sort_unstable();
    let mut boundary = Vec::new();
    for run in halves.chunk_by(|x, y| x.0 == y.0) {
        // Two half-edges either way round close up; one the same way round is left for the check.
        if run.len() != 2 {
            boundary.extend(run.iter().map(|&(_, a, b)| (0, a, b)));
        }
    }
    boundary
}

/// Whether an oriented surface is closed and outward, so its back faces can be culled: only when
/// every patch could be oriented and no edge is open or shared by more than two triangles.
pub fn closed_outward(report: &OrientReport, topology: &Topology) -> bool {
    report.non_orientable == 0 && topology.is_closed_and_consistent()
}

/// What orientation changed, as load warnings: (kind, count, message).
pub(crate) fn warnings_of(report: &OrientReport) -> Vec<(&'static str, u64, String)> {
    let mut out = Vec::new();
    if report.made_consistent > 0 {
        let message = "triangle wound against its neighbours was flipped to match them".to_owned();
        out.push(("made-consistent", report.made_consistent, message));
    }
    if report.flipped_patches > 0 {
        let (p, t) = (report.flipped_patches, report.flipped_triangles);
        // The same words whatever the count when all of it turned, as the load's quick turn
        // says it before the check counts the patches.
        let message = if p == report.patches {
            format!("the surface faced inward and was turned outward ({t} triangles)")
        } else {
            format!("{p} of {} surface patches faced inward and were turned outward ({t} triangles)", report.patches)
        };
        out.push(("flipped-inward", 1, message));
    }
    if report.non_orientable > 0 {
        let n = report.non_orientable;
        let message = format!("{n} surface patches cannot be oriented consistently (a Möbius-like surface)");
        out.push(("non-orientable", 1, message));
    }
    out
}

/// Which triangles must flip to make every patch consistent and outward (`None`: none).
fn plan(
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
    topology: &Topology,
    wound: Option<&WoundVolume>,
    turned: bool,
) -> (OrientReport, Option<Vec<bool>>) {
    let n = triangles.len();
    let mut report = OrientReport::default();
    if n == 0 {
        return (report, None);
    }
    let (patch, mut flip) = if topology.inconsistent_edges == 0 {
        // Already consistent (the usual case): patches are just triangles joined across manifold edges.
        let sets = DisjointSets::new(n);
        topology.opposite.par_iter().enumerate().with_min_len(1 << 14).for_each(|(h, &o)| {
            if o < NON_MANIFOLD && (h as u32) < o {
                sets.union((h / 3) as u32, o / 3);
            }
        });
        // One patch (the usual case) needs no labelling pass: zeroed memory is free until written.
        let (labels, count) = if sets.count() == 1 { (vec![0; n], 1) } else { sets.labels() };
        report.patches = count;
        (labels, vec![false; n])
    } else {
        let (labels, flip, count, conflicted) = make_consistent(triangles, topology);
        report.patches = count;
        report.non_orientable = conflicted;
        report.made_consistent = flip.iter().filter(|f| **f).count() as u64;
        (labels, flip)
    };

    // One patch, none of it flipped to be consistent: its volume is the triangles' as wound.
    let whole = wound.filter(|_| report.patches == 1 && report.made_consistent == 0);
    let volumes = patch_volumes(positions, triangles, topology, &patch, &flip, report.patches as usize, whole);
    // A (nearly) flat patch has no inside: keep its file order. The threshold is far below any
    // tube's volume-to-area ratio (a tube 10⁴ radii long still has V ≈ 0.002 A^1.5). Only a
    // patch that faced inward in the file needs its area. `turned`: the triangles are the file's
    // turned, so the file's volumes are the negatives of these.
    let file_volume = |v: f64| if turned { -v } else { v };
    let areas = if volumes.iter().any(|v| file_volume(*v) < 0.0) {
        patch_areas(positions, triangles, &patch, report.patches as usize)
    } else {
        vec![0.0; volumes.len()]
    };
    let inward: Vec<bool> = volumes.iter().zip(&areas).map(|(v, a)| file_volume(*v) < -1e-4 * a.powf(1.5)).collect();
    report.flipped_patches = inward.iter().filter(|f| **f).count() as u32;
    if report.flipped_patches > 0 {
        report.flipped_triangles = patch.par_iter().filter(|&&p| inward[p as usize]).count() as u64;
    }
    // Relative to the triangles as they are: a turned patch that faced inward stays.
    let flip_patch: Vec<bool> = inward.iter().map(|&f| f != turned).collect();
    if !flip_patch.contains(&true) && report.made_consistent == 0 {
        return (report, None);
    }
    flip.par_iter_mut().zip(patch.par_iter()).for_each(|(f, &p)| *f ^= flip_patch[p as usize]);
    (report, Some(flip))
}

fn apply(triangles: &mut [[u32; 3]], flip: &[bool]) {
    triangles.par_iter_mut().zip(flip.par_iter()).for_each(|(t, &f)| {
        if f {
            t.swap(1, 2);
        }
    });
}

/// Breadth-first search over manifold edges: patch labels, the flips that make each patch
/// consistent (keeping the majority of its triangles as they are), the patch count, and how many
/// patches cannot be made consistent (Möbius-like).
fn make_consistent(triangles: &[[u32; 3]], topology: &Topology) -> (Vec<u32>, Vec<bool>, u32, u32) {
    let n = triangles.len();
    let mut patch = vec![u32::MAX; n];
    let mut flip = vec![false; n];
    let mut queue = Vec::new();
    let mut patches = 0u32;
    let mut conflicted = 0u32;
    for seed in 0..n {
        if patch[seed] != u32::MAX {
            continue;
        }
        let id = patches;
        patches += 1;
        patch[seed] = id;
        queue.push(seed as u32);
        let mut conflict = false;
        while let Some(t) = queue.pop() {
            let t = t as usize;
            for i in 0..3 {
                let o = topology.opposite[3 * t + i];
                if o == BOUNDARY || o == NON_MANIFOLD {
                    continue;
                }
                let s = (o / 3) as usize;
                // Same direction across the shared edge means one of the two must flip.
                let same_dir = triangles[s][(o % 3) as usize] == triangles[t][i];
                let want = flip[t] ^ same_dir;
                if patch[s] == u32::MAX {
                    patch[s] = id;
                    flip[s] = want;
                    queue.push(s as u32);
                } else if flip[s] != want {
                    conflict = true;
                }
            }
        }
        conflicted += u32::from(conflict);
    }
    // Flips are relative to each seed; keep the majority as the file has it.
    let mut flips_per_patch = vec![0u64; patches as usize];
    let mut size_per_patch = vec![0u64; patches as usize];
    for t in 0..n {
        size_per_patch[patch[t] as usize] += 1;
        flips_per_patch[patch[t] as usize] += u64::from(flip[t]);
    }
    for t in 0..n {
        let p = patch[t] as usize;
        flip[t] ^= 2 * flips_per_patch[p] > size_per_patch[p];
    }
    (patch, flip, patches, conflicted)
}

/// Per-patch sums over the triangles, in parallel: a vector per task when there are few
/// patches, else one pass on this thread.
fn per_patch<T: Send + Sync>(
    n: usize,
    patches: usize,
    patch: &[u32],
    one: impl Fn(usize) -> T + Sync,
    zero: impl Fn() -> T + Sync + Send,
    add: impl Fn(&mut T, T) + Sync + Send,
) -> Vec<T> {
    let fresh = || (0..patches).map(|_| zero()).collect::<Vec<T>>();
    if patches > 4096 {
        let mut sums = fresh();
        for t in 0..n {
            add(&mut sums[patch[t] as usize], one(t));
        }
        return sums;
    }
    (0..n)
        .into_par_iter()
        .with_min_len(1 << 14)
        .fold(fresh, |mut acc, t| {
            add(&mut acc[patch[t] as usize], one(t));
            acc
        })
        .reduce(fresh, |mut x, y| {
            x.iter_mut().zip(y).for_each(|(a, b)| add(a, b));
            x
        })
}

/// A point inside the model's box, to measure volumes from: it keeps the sums well conditioned.
pub(crate) fn inner_point(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> DVec3 {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for t in triangles.iter().step_by((triangles.len() / 4096).max(1)) {
        let p = DVec3::from(positions[t[0] as usize].map(f64::from));
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo + hi) * 0.5
}

/// The area of each patch.
fn patch_areas(positions: &[[f32; 3]], triangles: &[[u32; 3]], patch: &[u32], patches: usize) -> Vec<f64> {
    let p = |v: u32| DVec3::from(positions[v as usize].map(f64::from));
    let area = |t: usize| {
        let [a, b, c] = triangles[t].map(p);
        (b - a).cross(c - a).length() * 0.5
    };
    per_patch(triangles.len(), patches, patch, area, || 0.0, |s, a| *s += a)
}

/// Signed volume of each patch as oriented by `flip`, with every boundary loop capped by a cone to
/// its centroid (edges shared by three or more triangles count as boundary of each patch). The
/// boundary half-edges are gathered in the same pass as the volumes: a closed surface has none.
/// `whole`: the volume of the one patch as wound, measured already; then only the boundary is read.
fn patch_volumes(
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
    topology: &Topology,
    patch: &[u32],
    flip: &[bool],
    patches: usize,
    whole: Option<&WoundVolume>,
) -> Vec<f64> {
    let p = |v: u32| DVec3::from(positions[v as usize].map(f64::from));
    if let Some(w) = whole {
        let boundary: Vec<(u32, u32, u32)> = topology
            .opposite
            .par_iter()
            .enumerate()
            .with_min_len(1 << 14)
            .filter(|(_, o)| **o >= NON_MANIFOLD)
            .map(|(h, _)| {
                let t = triangles[h / 3];
                (0, t[h % 3], t[(h + 1) % 3])
            })
            .collect();
        return vec![(w.six_times + boundary_caps(positions, w.origin, &boundary, 1)[0]) / 6.0];
    }
    let origin = inner_point(positions, triangles);
    // Per triangle: its patch's share of volume (a cone from the origin), and its oriented
    // boundary half-edges (patch, from, to).
    let one = |t: usize| {
        let tri = triangles[t];
        let oriented = if flip[t] { [tri[0], tri[2], tri[1]] } else { tri };
        let (a, b, c) = (p(oriented[0]) - origin, p(oriented[1]) - origin, p(oriented[2]) - origin);
        let mut open = Vec::new();
        for i in 0..3 {
            // Oriented half-edge i of a flipped triangle is the original's half-edge 2 - i.
            let original = if flip[t] { 2 - i } else { i };
            let o = topology.opposite[3 * t + original];
            if o == BOUNDARY || o == NON_MANIFOLD {
                open.push((patch[t], oriented[i], oriented[(i + 1) % 3]));
            }
        }
        (a.dot(b.cross(c)), open)
    };
    let add = |s: &mut (f64, Vec<(u32, u32, u32)>), (v, open): (f64, Vec<(u32, u32, u32)>)| {
        s.0 += v;
        s.1.extend(open);
    };
    let sums = per_patch(triangles.len(), patches, patch, one, || (0.0, Vec::new()), add);
    let mut volume: Vec<f64> = sums.iter().map(|s| s.0).collect();
    let boundary: Vec<(u32, u32, u32)> = sums.into_iter().flat_map(|s| s.1).collect();
    for (v, cap) in volume.iter_mut().zip(boundary_caps(positions, origin, &boundary, patches)) {
        *v = (*v + cap) / 6.0;
    }
    volume
}

/// Six times the volume of the cones that cap each patch's boundary loops (to each loop's
/// centroid), per patch: the oriented boundary half-edges are (patch, from, to).
fn boundary_caps(positions: &[[f32; 3]], origin: DVec3, boundary: &[(u32, u32, u32)], patches: usize) -> Vec<f64> {
    let p = |v: u32| DVec3::from(positions[v as usize].map(f64::from));
    let mut volume = vec![0.0; patches];
    if !boundary.is_empty() {
        // Boundary loops: (patch, vertex) nodes joined by boundary edges.
        let mut nodes: Vec<(u32, u32)> = boundary.iter().flat_map(|&(q, a, b)| [(q, a), (q, b)]).collect();
        nodes.sort_unstable();
        nodes.dedup();
        let id = |q: u32, v: u32| nodes.binary_search(&(q, v)).unwrap_or(0) as u32;
        let loops = DisjointSets::new(nodes.len());
        for &(q, a, b) in boundary {
            loops.union(id(q, a), id(q, b));
        }
        let (label, count) = loops.labels();
        let mut centroid = vec![(DVec3::ZERO, 0u32); count as usize];
        for (k, &(_, v)) in nodes.iter().enumerate() {
            let c = &mut centroid[label[k] as usize];
            c.0 += p(v) - origin;
            c.1 += 1;
        }
        for &(q, a, b) in boundary {
            let (sum, k) = centroid[label[id(q, a) as usize] as usize];
            let c = sum / f64::from(k);
            // The cap triangle runs the edge backwards: (b, a, centroid).
            volume[q as usize] += (p(b) - origin).dot((p(a) - origin).cross(c));
        }
    }
    volume
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Soups of few vertices: open, shared, wound-against and non-manifold edges all occur.
    fn soup(seed: u64, vertices: u32, triangles: usize) -> Vec<[u32; 3]> {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((x >> 33) % u64::from(vertices)) as u32
        };
        (0..triangles)
            .map(|_| [next(), next(), next()])
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
            .collect()
    }

    #[test]
    fn the_open_half_edges_are_the_topologys_boundary() {
        for seed in 0..200 {
            let triangles = soup(seed, 4 + (seed % 20) as u32, 1 + (seed % 50) as usize);
            let n = triangles.iter().flatten().max().map_or(0, |m| *m as usize + 1);
            let positions = vec![[0.0f32; 3]; n];
            let winding = crate::normals::winding(&positions, &triangles);
            let mut found: Vec<(u32, u32)> =
                open_half_edges(n, &triangles, &winding.open_vertices).iter().map(|&(_, a, b)| (a, b)).collect();
            found.sort();
            let topology = Topology::build(n, &triangles);
            let half = |h: usize| (triangles[h / 3][h % 3], triangles[h / 3][(h + 1) % 3]);
            let open = |kind: u32| {
                let mut v: Vec<(u32, u32)> =
                    (0..3 * triangles.len()).filter(|&h| topology.opposite[h] == kind).map(half).collect();
                v.sort();
                v
            };
            let (boundary, non_manifold) = (open(BOUNDARY), open(NON_MANIFOLD));
            for h in &boundary {
                assert!(found.binary_search(h).is_ok(), "seed {seed}: boundary half-edge {h:?} not found");
            }
            for h in &found {
                let known = boundary.binary_search(h).is_ok() || non_manifold.binary_search(h).is_ok();
                assert!(known, "seed {seed}: {h:?} is not open");
            }
        }
    }
}

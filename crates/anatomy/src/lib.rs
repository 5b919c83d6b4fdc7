//! `vena-anatomy` owns what Vena understands of the vessel tree: its ends, its centrelines with
//! both radii users ask for (the maximal inscribed sphere, as VMTK gives, and the circle-equivalent
//! radius of the cross-section), its branches and bifurcations with their metrics, and which branch
//! each surface triangle belongs to. It depends on `vena-mesh` only.
//!
//! **Method, and why.** VMTK's Voronoi diagram of the surface points is exact at its best but
//! fragile (poor triangles, meshes in metres, noise all make spurious Voronoi sheets) and slow on
//! fine meshes (its cost grows with the number of surface points; SlicerVMTK decimates to 5,000
//! first). Here the surface, its open ends capped, is voxelised by ray parity on a grid sized from
//! the model's own ends and bounds (never an absolute tolerance, so millimetres and metres give the
//! same answer), an exact distance transform gives each inside voxel its distance R to the wall,
//! and one Dijkstra search from the source with step cost 1/R² gives a minimal path to every other
//! end; being one search, the paths form a tree, and where they part is a bifurcation. The cost
//! grows with the grid (set by the vessel's size, not the triangle count), so a finer mesh of the
//! same vessel costs little more. Each path is then smoothed and moved, in the plane across it, up
//! the surface's exact distance (parry3d's bounding volume hierarchy) to the centre of the largest
//! inscribed circle, and resampled at a fifth of the local radius. The radii are measured on the
//! surface itself: the exact distance to it, and the area of the plane section.

mod ends;
mod error;
pub mod field;
mod frame;
mod grid;
mod output;
mod parts;
mod paths;
mod refine;
mod statistics;
mod surface;
mod tree;

use std::collections::HashMap;
use std::sync::atomic::Ordering;

use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;
use vena_mesh::Mesh;

pub use ends::{End, EndKind};
pub use error::AnatomyError;
pub use output::{NO_BRANCH, branch_groups, branch_labels, centreline_polydata, surface_polydata};
pub use parts::Part;
pub use tree::{Bifurcation, Branch, DaughterAngle, Node, Over, ParentAngle, Range};

use grid::Grid;
use paths::Joint;
use surface::Surface;

/// What to compute centrelines from.
#[derive(Clone, Default)]
pub struct Options {
    /// The ends to join, instead of those found: each snaps to the open end it lies in, or else to
    /// the nearest surface point.
    pub ends: Option<Vec<[f32; 3]>>,
    /// A point at or near the inlet; the source is the end nearest it. Default: the largest end.
    pub source: Option<[f32; 3]>,
    /// The most voxels the grid may have (memory: about 14 bytes each). 0: the default.
    pub max_voxels: usize,
    pub progress: vena_mesh::Progress,
    pub cancel: Cancel,
}

/// The default limit of the grid: 12 M voxels, about 170 MB.
pub const MAX_VOXELS: usize = 12_000_000;

pub(crate) use vena_mesh::Cancel;

/// The vessel tree of a surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Centrelines {
    pub ends: Vec<End>,
    /// The index of the inlet in `ends`.
    pub source: usize,
    pub branches: Vec<Branch>,
    pub bifurcations: Vec<Bifurcation>,
    /// The grid's voxel size (model units): what the paths were found on before refinement.
    pub voxel: f32,
    /// Ends that could not be joined, small holes that were capped, and the like.
    pub warnings: Vec<String>,
    /// The model's connected parts, largest first: each gets a tree of its own (a vessel does
    /// not get the numbers of another it does not touch), or a reason it has none.
    pub parts: Vec<Part>,
}

/// Below this fraction of the largest opening's radius a boundary loop is a hole in the wall (it is
/// capped for the inside test) rather than a vessel end.
const HOLE_FRACTION: f32 = 0.1;

/// Computes the centrelines of `mesh` (an outward-facing surface; open ends are found and capped):
/// one tree for each connected part, each worked on in its own frame ([`frame`]).
pub fn centrelines(mesh: &Mesh, options: &Options) -> Result<Centrelines, AnatomyError> {
    parts::centrelines(mesh, options)
}

/// Positions of a part worked on in its frame are float32 differences from its centre; the
/// model's own float32 coordinates are `quantum` apart at their farthest from the origin.
pub(crate) fn in_frame(
    mesh: &Mesh,
    options: &Options,
    frame: &frame::Frame,
    quantum: f32,
) -> Result<Centrelines, AnatomyError> {
    let cancel = &options.cancel;
    let model_size = {
        let b = mesh.bounds();
        (b.max - b.min).length()
    };
    // Points in messages are in the model's coordinates, not the frame's (what the frame's
    // rounding leaves of a zero is shown as zero).
    let at = |p: [f32; 3]| {
        let [x, y, z] = frame.to_world(p).map(|c| if c.abs() < 1e-5 * model_size { 0.0 } else { c });
        format!("({}, {}, {})", error::g(x), error::g(y), error::g(z))
    };
    let progress = |stage: &str, f: f32| options.progress.report(stage, f);
    progress("finding ends", 0.0);
    let mut triangles: Vec<[u32; 3]> =
        mesh.triangles.iter().copied().filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).collect();
    if triangles.is_empty() {
        return Err(AnatomyError::Empty);
    }
    let positions: Vec<Vec3> = mesh.positions.iter().map(|p| Vec3::from(*p)).collect();
    let mut warnings = Vec::new();
    // A triangle listed twice (either winding) adds no wall, but on an open end's rim it pairs
    // the rim's edge with itself, so the end's boundary loop never closes and the end is lost.
    let listed = triangles.len();
    let mut seen = std::collections::HashSet::with_capacity(listed);
    triangles.retain(|t| {
        let mut key = *t;
        key.sort_unstable();
        seen.insert(key)
    });
    if triangles.len() < listed {
        warnings.push(format!("{} triangle(s) listed twice were left out", listed - triangles.len()));
    }

    // Open ends, and caps over every boundary loop for the inside test.
    let topology = vena_mesh::Topology::build(positions.len(), &triangles);
    let loops = ends::boundary_loops(&topology, &triangles);
    let loop_ends: Vec<End> = loops.iter().map(|l| ends::end_of_loop(&positions, &triangles, l)).collect();
    let largest = loop_ends.iter().map(|e| e.radius).fold(0.0f32, f32::max);
    let mut capped_positions = positions.clone();
    let mut capped = triangles.clone();
    let mut found: Vec<End> = Vec::new();
    let mut holes = 0;
    for (l, e) in loops.iter().map(|l| &l.vertices).zip(&loop_ends) {
        let centre = capped_positions.len() as u32;
        capped_positions.push(Vec3::from(e.position));
        for k in 0..l.len() {
            // Wound against the wall's boundary half-edge, so the capped surface is consistent.
            capped.push([l[(k + 1) % l.len()], l[k], centre]);
        }
        if e.radius >= HOLE_FRACTION * largest && e.radius > 0.0 {
            found.push(e.clone());
        } else {
            holes += 1;
        }
    }
    if holes > 0 {
        warnings.push(format!("{holes} small hole(s) in the wall were closed for the inside test; they are not ends"));
    }
    if found.is_empty() {
        found = ends::planar_groups(mesh);
    }
    // Caps are looked for beside open ends too: a tube cut open at one end and capped at the
    // other has both.
    let open = found.len();
    for cap in ends::flat_caps(&positions, &triangles, &topology) {
        let c = Vec3::from(cap.position);
        let known = found.iter().any(|e| (Vec3::from(e.position) - c).length() <= 1.5 * e.radius.max(cap.radius));
        if !known {
            found.push(cap);
        }
    }
    if open > 0 && found.len() > open {
        warnings
            .push(format!("{} flat cap(s) were taken as vessel ends beside {open} open end(s)", found.len() - open));
    }
    let closed_without_ends = found.is_empty() && loops.is_empty() && options.ends.is_none();
    cancel.check()?;
    progress("capping", 0.05);
    let surface = Surface::new(&mesh.positions, &triangles, topology)?;

    // Given ends: snapped to the open end they lie in, or else to the surface; a snap further
    // than a hundredth of the model's size is said, and two that land on one end are refused.
    let mut all_ends = match &options.ends {
        Some(given) => {
            let mut ends: Vec<End> = Vec::with_capacity(given.len());
            let mut snapped_to: Vec<Option<usize>> = Vec::with_capacity(given.len());
            for (k, &g) in given.iter().enumerate() {
                let g = Vec3::from(g);
                let near = found
                    .iter()
                    .enumerate()
                    .filter(|(_, e)| (Vec3::from(e.position) - g).length() <= 1.5 * e.radius)
                    .min_by(|(_, a), (_, b)| {
                        (Vec3::from(a.position) - g).length().total_cmp(&(Vec3::from(b.position) - g).length())
                    });
                let (end, moved, which) = match near {
                    Some((i, e)) => (e.clone(), (Vec3::from(e.position) - g).length(), Some(i)),
                    None => {
                        let (_, q) = surface.closest(g);
                        let end =
                            End { position: q.to_array(), normal: [0.0; 3], radius: f32::NAN, kind: EndKind::Given };
                        (end, (q - g).length(), None)
                    }
                };
                if let Some(i) = which
                    && let Some(first) = snapped_to.iter().position(|s| *s == Some(i))
                {
                    return Err(AnatomyError::SameEnd { first: first + 1, second: k + 1, at: at(end.position) });
                }
                if moved > 0.01 * model_size {
                    let onto = if which.is_some() { "the open end it lies in" } else { "the nearest surface point" };
                    warnings.push(format!(
                        "given end {} at {} was moved {} onto {onto}, {}",
                        k + 1,
                        at(g.to_array()),
                        error::g(moved),
                        at(end.position)
                    ));
                }
                snapped_to.push(which);
                ends.push(end);
            }
            ends
        }
        None => found,
    };

    // The grid: fine enough for the smallest end, coarse enough for memory.
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for t in &capped {
        for &v in t {
            lo = lo.min(capped_positions[v as usize]);
            hi = hi.max(capped_positions[v as usize]);
        }
    }
    let size = (hi - lo).max(Vec3::splat((hi - lo).max_element() * 1e-3));
    let volume = size.x * size.y * size.z;
    let max_voxels = if options.max_voxels == 0 { MAX_VOXELS } else { options.max_voxels };
    let smallest =
        all_ends.iter().map(|e| e.radius).filter(|r| r.is_finite() && *r > 0.0).fold(f32::INFINITY, f32::min);
    // Without ends, the mean vessel radius 2V/A (exact for a tube) stands in for the smallest.
    let enclosed = capped
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| capped_positions[v as usize].as_dvec3());
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        .abs()
        / 6.0;
    let typical = (2.0 * enclosed / mesh.area().max(f64::MIN_POSITIVE)) as f32;
    let reference = if smallest.is_finite() { smallest } else { typical };
    // NaN (no finite radius) counts as too coarse.
    let limit = QUANTUM_FRACTION * reference;
    if !matches!(quantum.partial_cmp(&limit), Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)) {
        return Err(AnatomyError::Imprecise { quantum, radius: reference });
    }
    // A closed surface with a handle (a torus, a ring) and no ends has no tree to find: its
    // skeleton is a loop, and tips on it are arbitrary.
    let genus = genus(capped_positions.len(), &capped);
    if closed_without_ends && genus > 0 {
        return Err(AnatomyError::NoTree { genus });
    }
    if genus > 0 {
        warnings.push(format!(
            "the surface has {genus} loop(s) (a vessel that joins itself, or walls that touch): \
             the tree cuts each loop at one place"
        ));
    }
    let target = reference / 5.0;
    let mut voxel = target.min((volume / 1.0e5).cbrt()).max((volume / max_voxels as f32).cbrt());
    let mut dims = Grid::dims_for(lo, hi, voxel);
    while dims.iter().product::<usize>() > max_voxels {
        voxel *= 1.05;
        dims = Grid::dims_for(lo, hi, voxel);
    }
    // Coarser than half the smallest radius, a path can cross from one wall to the next.
    if voxel > 0.5 * reference {
        return Err(AnatomyError::TooCoarse { voxel, radius: reference, limit: max_voxels });
    }
    if voxel > reference / 3.0 {
        warnings.push(format!(
            "the grid's voxel ({voxel:.4}) is more than a third of the smallest vessel radius ({reference:.4}), \
             because the grid is limited to {max_voxels} voxels: the line may cut corners where walls are close; \
             raise the limit (--max-voxels) for a finer grid"
        ));
    }
    progress("voxelising", 0.1);
    let grid = Grid::build(&capped_positions, &capped, lo, voxel, dims, cancel)?;
    if grid.inside_count() == 0 {
        return Err(AnatomyError::NoInterior { voxel });
    }
    if grid.twice > 0 {
        warnings.push(format!(
            "the surface passes through itself ({} voxels of {voxel:.4} are inside it twice and were left out): \
             the lines may go around where it does, or shortcut there; mend the surface for lines you can trust",
            grid.twice
        ));
    }
    progress("finding paths", 0.3);

    // Tips of the skeleton when the surface has no ends of its own.
    let mut end_voxels: Vec<Option<usize>> = Vec::new();
    if all_ends.is_empty() {
        let seed = (0..grid.radius.len()).max_by(|&a, &b| grid.radius[a].total_cmp(&grid.radius[b])).unwrap_or(0);
        let from_seed = paths::search(&grid, seed, &[], cancel)?;
        let mut tips = paths::tips(&grid, &from_seed);
        // Seen from a seed at one end of a vessel (its widest place), that end is no farthest
        // point: the point farthest from the farthest tip is, unless a tip is there already.
        if let Some(&far) = tips.first() {
            let from_far = paths::search(&grid, far, &[], cancel)?;
            let other = (0..from_far.cost.len())
                .filter(|&v| from_far.cost[v].is_finite())
                .max_by(|&a, &b| from_far.cost[a].total_cmp(&from_far.cost[b]));
            // More than twice the widest radius from every tip (a sphere has no second one).
            if let Some(other) = other {
                let widest = grid.radius[seed];
                let known = tips.iter().any(|&t| (grid.centre(t) - grid.centre(other)).length() <= 2.0 * widest);
                if !known {
                    tips.push(other);
                }
            }
        }
        for tip in tips {
            let (radius, normal) = paths::tip_radius(&grid, &from_seed, tip);
            all_ends.push(End {
                position: grid.centre(tip).to_array(),
                normal: normal.to_array(),
                radius,
                kind: EndKind::Tip,
            });
            end_voxels.push(Some(tip));
        }
    } else {
        for e in &all_ends {
            let reach = if e.radius.is_finite() { (2.0 * e.radius).max(4.0 * voxel) } else { 6.0 * voxel };
            let inward = Vec3::from(e.position) - Vec3::from(e.normal) * voxel;
            end_voxels.push(grid.nearest_inside(inward, reach));
        }
    }
    for (e, v) in all_ends.iter_mut().zip(&end_voxels) {
        if let (Some(v), false) = (v, e.radius.is_finite()) {
            e.radius = grid.radius[*v];
        }
    }
    if all_ends.len() < 2 {
        return Err(AnatomyError::TooFewEnds { found: all_ends.len() });
    }
    let source = match options.source {
        Some(s) => {
            let s = Vec3::from(s);
            let nearest = (0..all_ends.len())
                .min_by(|&a, &b| {
                    (Vec3::from(all_ends[a].position) - s)
                        .length()
                        .total_cmp(&(Vec3::from(all_ends[b].position) - s).length())
                })
                .unwrap_or(0);
            let e = &all_ends[nearest];
            let off = (Vec3::from(e.position) - s).length();
            let within = if e.radius.is_finite() { 2.0 * e.radius } else { 0.01 * model_size };
            if off > within {
                warnings.push(format!(
                    "the source point {} is on no end: the nearest end, end {nearest} at {}, {} away, is the source",
                    at(s.to_array()),
                    at(e.position),
                    error::g(off)
                ));
            }
            nearest
        }
        None => (0..all_ends.len())
            .filter(|&i| end_voxels[i].is_some())
            .max_by(|&a, &b| all_ends[a].radius.total_cmp(&all_ends[b].radius))
            .unwrap_or(0),
    };
    let Some(source_voxel) = end_voxels[source] else {
        return Err(AnatomyError::Unreachable);
    };
    let targets: Vec<usize> =
        end_voxels.iter().enumerate().filter(|(i, _)| *i != source).filter_map(|(_, v)| *v).collect();
    let search = paths::search(&grid, source_voxel, &targets, cancel)?;
    let mut voxel_paths = Vec::new();
    for (i, v) in end_voxels.iter().enumerate() {
        if i == source {
            continue;
        }
        match v.and_then(|v| search.path_to(v)) {
            Some(path) if path.len() >= 2 => voxel_paths.push((i, path)),
            _ => warnings.push(format!(
                "end {i} at {} cannot be reached from the source inside the surface",
                at(all_ends[i].position)
            )),
        }
    }
    if voxel_paths.is_empty() {
        return Err(AnatomyError::Unreachable);
    }
    let voxel_branches = paths::voxel_tree(&voxel_paths, source);
    cancel.check()?;
    progress("centring", 0.5);

    // Joints: ends where they are, forks at the centre of the largest sphere there.
    let forks: Vec<usize> = {
        let mut f: Vec<usize> = voxel_branches
            .iter()
            .flat_map(|b| [b.start, b.stop])
            .filter_map(|j| match j {
                Joint::Fork(v) => Some(v),
                Joint::End(_) => None,
            })
            .collect();
        f.sort_unstable();
        f.dedup();
        f
    };
    let fork_index: HashMap<usize, usize> = forks.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    let fork_positions: Vec<Vec3> =
        forks.par_iter().map(|&v| refine::centre(&surface, grid.centre(v), Vec3::ZERO, grid.radius[v])).collect();
    let joint_position = |j: Joint| match j {
        Joint::Fork(v) => fork_positions[fork_index[&v]],
        Joint::End(e) => match all_ends[e].kind {
            EndKind::Open | EndKind::Cap => Vec3::from(all_ends[e].position),
            EndKind::Tip | EndKind::Given => end_voxels[e].map_or(Vec3::from(all_ends[e].position), |v| grid.centre(v)),
        },
    };
    let node = |j: Joint| match j {
        Joint::Fork(v) => Node::Bifurcation(fork_index[&v]),
        Joint::End(e) => Node::End(e),
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = voxel_branches.len().max(1);
    let mut branches: Vec<Branch> = voxel_branches
        .par_iter()
        .map(|vb| {
            let mut points: Vec<Vec3> = vb.voxels.iter().map(|&v| grid.centre(v)).collect();
            let n = points.len();
            points[0] = joint_position(vb.start);
            points[n - 1] = joint_position(vb.stop);
            let mut points = refine::resample(&points, |_| voxel);
            refine::smooth(&mut points, 12, 0.5);
            let t = refine::tangents(&points);
            let m = points.len();
            let centred: Vec<Vec3> = (0..m)
                .into_par_iter()
                .map(|i| {
                    if i == 0 || i == m - 1 {
                        return points[i];
                    }
                    let d = surface.distance(points[i]);
                    refine::centre(&surface, points[i], t[i], (0.5 * d).max(2.0 * voxel))
                })
                .collect();
            let mut points = centred;
            refine::smooth(&mut points, 2, 0.5);
            // A tip of a closed model is a voxel near its dome, often off the axis: the line
            // goes on along the vessel's axis to the wall instead.
            let is_tip = |j: Joint| matches!(j, Joint::End(e) if all_ends[e].kind == EndKind::Tip);
            if is_tip(vb.stop) {
                points = refine::reach_wall(&surface, &points);
            }
            if is_tip(vb.start) {
                points.reverse();
                points = refine::reach_wall(&surface, &points);
                points.reverse();
            }
            let points = refine::resample(&points, |p| (0.2 * surface.distance(p)).max(0.25 * voxel));
            let t = refine::tangents(&points);
            let inscribed: Vec<f32> = points.par_iter().map(|&p| surface.distance(p)).collect();
            let equivalent: Vec<f32> = (0..points.len())
                .into_par_iter()
                .map(|i| refine::section_radius(&surface, points[i], t[i]).unwrap_or(f32::NAN))
                .collect();
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress("centring", 0.5 + 0.45 * k as f32 / total as f32);
            let mut b = Branch {
                start: node(vb.start),
                stop: node(vb.stop),
                parent: vb.parent,
                points: points.iter().map(|p| p.to_array()).collect(),
                inscribed,
                equivalent,
                from_source: Vec::new(),
                length: 0.0,
                tortuosity: f32::NAN,
                over: None,
                inscribed_radius: None,
                equivalent_radius: None,
            };
            tree::measure(&mut b);
            b
        })
        .collect();
    cancel.check()?;
    // Tips moved to where their lines reach the wall.
    for b in &branches {
        for (node, point) in [(b.start, b.points.first()), (b.stop, b.points.last())] {
            if let (Node::End(e), Some(p)) = (node, point)
                && all_ends[e].kind == EndKind::Tip
            {
                all_ends[e].position = *p;
            }
        }
    }
    // Distance from the source: parents come before their children.
    for i in 0..branches.len() {
        let offset = branches[i].parent.map_or(0.0, |p| branches[p].from_source.last().copied().unwrap_or(0.0));
        let mut s = offset;
        let pts = &branches[i].points;
        let mut along = Vec::with_capacity(pts.len());
        for k in 0..pts.len() {
            if k > 0 {
                s += (Vec3::from(pts[k]) - Vec3::from(pts[k - 1])).length();
            }
            along.push(s);
        }
        branches[i].from_source = along;
    }

    let bifurcations: Vec<Bifurcation> = forks
        .iter()
        .enumerate()
        .map(|(f, _)| {
            let position = fork_positions[f];
            let radius = surface.distance(position);
            let parent = branches.iter().position(|b| b.stop == Node::Bifurcation(f));
            let daughters: Vec<usize> =
                (0..branches.len()).filter(|&b| branches[b].start == Node::Bifurcation(f)).collect();
            let out: Vec<Vec3> =
                daughters.iter().map(|&d| tree::direction(&branches[d].points, radius, 3.0 * radius, false)).collect();
            let mut between_daughters = Vec::new();
            for i in 0..daughters.len() {
                for j in i + 1..daughters.len() {
                    between_daughters.push(DaughterAngle {
                        a: daughters[i],
                        b: daughters[j],
                        degrees: tree::degrees(out[i], out[j]),
                    });
                }
            }
            let from_parent = match parent {
                Some(p) => {
                    let incoming = -tree::direction(&branches[p].points, radius, 3.0 * radius, true);
                    daughters
                        .iter()
                        .zip(&out)
                        .map(|(&d, &o)| ParentAngle { branch: d, degrees: tree::degrees(incoming, o) })
                        .collect()
                }
                None => Vec::new(),
            };
            Bifurcation { position: position.to_array(), radius, parent, daughters, between_daughters, from_parent }
        })
        .collect();
    statistics::statistics(&mut branches, &bifurcations, &all_ends, &surface);
    progress("done", 1.0);
    Ok(Centrelines { ends: all_ends, source, branches, bifurcations, voxel, warnings, parts: Vec::new() })
}

/// How far apart float32 coordinates may be, as a fraction of the smallest vessel radius,
/// before the shape is lost in rounding.
const QUANTUM_FRACTION: f32 = 0.02;

/// The genus of a closed surface, from its Euler characteristic V − E + F = 2 − 2g (0 where the
/// mesh is not a closed 2-manifold, which this count cannot tell).
fn genus(vertices: usize, triangles: &[[u32; 3]]) -> u32 {
    let mut used = vec![false; vertices];
    let mut edges = std::collections::HashSet::with_capacity(triangles.len() * 3 / 2);
    for t in triangles {
        for k in 0..3 {
            used[t[k] as usize] = true;
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let v = used.iter().filter(|&&u| u).count() as i64;
    let chi = v - edges.len() as i64 + triangles.len() as i64;
    // Every edge of a closed 2-manifold has two triangles: 3F = 2E.
    if 3 * triangles.len() != 2 * edges.len() || chi > 2 || chi % 2 != 0 { 0 } else { ((2 - chi) / 2) as u32 }
}

impl Centrelines {
    /// The point of branch `branch` at `at` along it from its start, and the inscribed radius
    /// there (`None` when there is no such branch).
    pub fn place(&self, branch: usize, at: f32) -> Option<(Vec3, f32)> {
        let b = self.branches.get(branch)?;
        let along = statistics::along(&b.points);
        let k = along.iter().position(|&s| s >= at).unwrap_or(along.len().checked_sub(1)?);
        if k == 0 {
            return Some((Vec3::from(b.points[0]), b.inscribed[0]));
        }
        let (s0, s1) = (along[k - 1], along[k]);
        let t = if s1 > s0 { ((at - s0) / (s1 - s0)).clamp(0.0, 1.0) } else { 1.0 };
        let p = Vec3::from(b.points[k - 1]).lerp(Vec3::from(b.points[k]), t);
        Some((p, b.inscribed[k - 1] + (b.inscribed[k] - b.inscribed[k - 1]) * t))
    }

    /// The centreline's unit direction at the point of it nearest `p`, and how far that is.
    pub fn tangent_near(&self, p: Vec3) -> Option<(Vec3, f32)> {
        let mut best: Option<(Vec3, f32)> = None;
        for branch in &self.branches {
            for w in branch.points.windows(2) {
                let (a, b) = (Vec3::from(w[0]), Vec3::from(w[1]));
                let Some(dir) = (b - a).try_normalize() else { continue };
                let t = (p - a).dot(b - a) / (b - a).length_squared();
                let d = (a + (b - a) * t.clamp(0.0, 1.0) - p).length();
                if best.is_none_or(|(_, e)| d < e) {
                    best = Some((dir, d));
                }
            }
        }
        best
    }

    /// The given branches as one polyline shape (parry3d, with its hierarchy) and the branch of
    /// each segment.
    fn polyline(&self, branches: std::ops::Range<usize>) -> Option<(parry3d::shape::Polyline, Vec<u32>)> {
        let mut vertices = Vec::new();
        let mut segments = Vec::new();
        let mut owner = Vec::new();
        for b in branches {
            let branch = &self.branches[b];
            let first = vertices.len() as u32;
            vertices.extend(branch.points.iter().map(|p| surface::to_parry(Vec3::from(*p))));
            for k in 1..branch.points.len() as u32 {
                segments.push([first + k - 1, first + k]);
                owner.push(b as u32);
            }
        }
        (!segments.is_empty()).then(|| (parry3d::shape::Polyline::new(vertices, Some(segments)), owner))
    }

    /// For each point of `mesh` (a vertex, or a triangle's centroid with `per_triangle`): the
    /// distance to the nearest centreline of its own part, and that centreline's branch (NaN and
    /// [`NO_BRANCH`] on a part without a tree). When `mesh` is not the one the centrelines were
    /// made of (its parts differ), the nearest of all.
    fn nearest(&self, mesh: &Mesh, per_triangle: bool) -> Vec<(f32, u32)> {
        use parry3d::query::PointQueryWithLocation;
        let point_of = |i: usize| -> Vec3 {
            if per_triangle {
                mesh.triangles[i].iter().map(|&v| Vec3::from(mesh.positions[v as usize])).sum::<Vec3>() / 3.0
            } else {
                Vec3::from(mesh.positions[i])
            }
        };
        let count = if per_triangle { mesh.triangles.len() } else { mesh.positions.len() };
        // Which part each point is on, when the parts are those the centrelines were made of.
        let components = vena_mesh::topology::Components::compute(mesh.positions.len(), &mesh.triangles);
        let sizes = components.sizes();
        let same = self.parts.len() == components.count as usize
            && self.parts.iter().all(|p| sizes.get(p.component as usize) == Some(&(p.triangles as u64)));
        let mut lines: Vec<Option<(parry3d::shape::Polyline, Vec<u32>)>> = Vec::new();
        let mut line_of_component = vec![0usize; components.count as usize];
        if same {
            for p in &self.parts {
                line_of_component[p.component as usize] = lines.len();
                lines.push(self.polyline(p.first_branch..p.first_branch + p.branch_count));
            }
        } else {
            lines.push(self.polyline(0..self.branches.len()));
        }
        let part_of: Vec<u32> = if same && per_triangle {
            components.triangle_labels.clone()
        } else if same {
            let mut of = vec![0u32; mesh.positions.len()];
            for (t, tri) in mesh.triangles.iter().enumerate() {
                for &v in tri {
                    of[v as usize] = components.triangle_labels[t];
                }
            }
            of
        } else {
            Vec::new()
        };
        (0..count)
            .into_par_iter()
            .map(|i| {
                let line = if same { &lines[line_of_component[part_of[i] as usize]] } else { &lines[0] };
                let Some((line, owner)) = line else { return (f32::NAN, NO_BRANCH) };
                let p = point_of(i);
                let (projection, (segment, _)) = line.project_local_point_and_get_location(surface::to_parry(p), false);
                let d = (surface::from_parry(projection.point) - p).length();
                (d, owner.get(segment as usize).copied().unwrap_or(NO_BRANCH))
            })
            .collect()
    }

    /// The branch nearest each triangle of `mesh` (by its centroid): the surface split by branch.
    /// [`NO_BRANCH`] on a part without a tree.
    pub fn triangle_branches(&self, mesh: &Mesh) -> Vec<u32> {
        self.nearest(mesh, true).into_iter().map(|(_, b)| b).collect()
    }

    /// Per vertex of `mesh`: the distance to the nearest centreline (the local radius of the
    /// vessel the vertex is on) and that centreline's branch; NaN and [`NO_BRANCH`] on a part
    /// without a tree.
    pub fn vertex_fields(&self, mesh: &Mesh) -> (Vec<f32>, Vec<u32>) {
        self.nearest(mesh, false).into_iter().unzip()
    }
}

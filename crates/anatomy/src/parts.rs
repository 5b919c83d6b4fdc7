//! A model of several separate parts (two vessels segmented apart, a vessel and a loose piece)
//! gets one tree per part: each part is cut out, worked on in its own frame, and the trees are
//! joined into one [`Centrelines`] with their indices moved. A part too small for a tree, or
//! whose tree fails, is named in the warnings and its surface gets no radius and no branch,
//! never the numbers of a vessel it does not touch.

use glam::Vec3;
use serde::Serialize;
use vena_mesh::topology::Components;
use vena_mesh::{Group, Mesh};

use crate::frame::Frame;
use crate::{AnatomyError, Centrelines, Node, Options, in_frame};

/// One connected part of the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Part {
    /// Its label among the model's connected parts (triangles sharing a vertex are connected),
    /// counted in the order of each part's first triangle in the file.
    pub component: u32,
    pub triangles: usize,
    /// Its branches in [`Centrelines::branches`]: `first..first + count`.
    pub first_branch: usize,
    pub branch_count: usize,
    /// Its inlet in [`Centrelines::ends`], when it has a tree.
    pub source: Option<usize>,
    /// The voxel of its grid (0 when it has no tree).
    pub voxel: f32,
    /// Why it has no tree.
    pub none: Option<String>,
}

/// Parts with fewer triangles than this (or than a thousandth of the model) are loose pieces.
const MIN_PART_TRIANGLES: usize = 64;

pub(crate) fn centrelines(mesh: &Mesh, options: &Options) -> Result<Centrelines, AnatomyError> {
    if mesh.triangles.is_empty() {
        return Err(AnatomyError::Empty);
    }
    let components = Components::compute(mesh.positions.len(), &mesh.triangles);
    if components.count <= 1 {
        let mut c = in_own_frame(mesh, options)?;
        c.parts = vec![Part {
            component: 0,
            triangles: mesh.triangles.len(),
            first_branch: 0,
            branch_count: c.branches.len(),
            source: Some(c.source),
            voxel: c.voxel,
            none: None,
        }];
        return Ok(c);
    }
    let sizes = components.sizes();
    let total = mesh.triangles.len();
    let mut order: Vec<u32> = (0..components.count).collect();
    order.sort_by_key(|&c| std::cmp::Reverse(sizes[c as usize]));
    let small = MIN_PART_TRIANGLES.max(total / 1000);
    let mut out: Option<Centrelines> = None;
    let mut parts = Vec::new();
    let mut warnings = Vec::new();
    let mut loose = (0usize, 0u64);
    let mut done = 0u64;
    let mut first_error = None;
    for &c in &order {
        let size = sizes[c as usize];
        let mut part = Part {
            component: c,
            triangles: size as usize,
            first_branch: 0,
            branch_count: 0,
            source: None,
            voxel: 0.0,
            none: None,
        };
        if (size as usize) < small {
            loose = (loose.0 + 1, loose.1 + size);
            part.none = Some(format!("a loose piece of {size} triangles"));
            parts.push(part);
            continue;
        }
        let sub = cut(mesh, &components.triangle_labels, c);
        let weight = size as f32 / total as f32;
        let base = done as f32 / total as f32;
        let part_options = Options {
            ends: options.ends.as_ref().map(|ends| ends_of_part(ends, mesh, &components.triangle_labels, c)),
            source: options.source,
            max_voxels: options.max_voxels,
            progress: options.progress.part(base, weight),
            cancel: options.cancel.clone(),
        };
        done += size;
        let result = match &part_options.ends {
            Some(e) if e.len() < 2 => Err(AnatomyError::TooFewEnds { found: e.len() }),
            _ => in_own_frame(&sub, &part_options),
        };
        match result {
            Ok(tree) => {
                let merged = out.get_or_insert_with(|| Centrelines {
                    ends: Vec::new(),
                    source: tree.source,
                    branches: Vec::new(),
                    bifurcations: Vec::new(),
                    voxel: tree.voxel,
                    warnings: Vec::new(),
                    parts: Vec::new(),
                });
                part.first_branch = merged.branches.len();
                part.branch_count = tree.branches.len();
                part.source = Some(merged.ends.len() + tree.source);
                part.voxel = tree.voxel;
                let n = parts.iter().filter(|p: &&Part| p.none.is_none()).count() + 1;
                warnings.extend(tree.warnings.iter().map(|w| format!("part {n}: {w}")));
                append(merged, tree);
            }
            Err(AnatomyError::Cancelled) => return Err(AnatomyError::Cancelled),
            Err(e) => {
                part.none = Some(e.to_string());
                first_error.get_or_insert(e);
            }
        }
        parts.push(part);
    }
    let Some(mut merged) = out else {
        return Err(first_error.unwrap_or(AnatomyError::TooFewEnds { found: 0 }));
    };
    let with_tree = parts.iter().filter(|p| p.none.is_none()).count();
    warnings.insert(0, format!("the model has {} separate parts; {with_tree} got a tree of its own", components.count));
    for p in parts.iter().filter(|p| p.none.is_some() && !p.none.as_deref().unwrap_or("").starts_with("a loose")) {
        warnings.push(format!(
            "a part of {} triangles has no centrelines: {}",
            p.triangles,
            p.none.as_deref().unwrap_or("")
        ));
    }
    if loose.0 > 0 {
        warnings.push(format!(
            "{} loose piece(s) of fewer than {small} triangles ({} in all) got no centrelines",
            loose.0, loose.1
        ));
    }
    merged.warnings = warnings;
    merged.parts = parts;
    Ok(merged)
}

/// One part's centrelines, worked on relative to its centre and (where that fits it better) in
/// its principal axes, then put back in model coordinates.
fn in_own_frame(mesh: &Mesh, options: &Options) -> Result<Centrelines, AnatomyError> {
    let frame = Frame::of(&mesh.positions);
    let far = mesh.positions.iter().flat_map(|p| p.iter()).fold(0.0f32, |m, v| m.max(v.abs()));
    let quantum = far * f32::EPSILON;
    // Only what the centrelines read: the file's arrays and normals are not copied.
    let local = Mesh {
        positions: mesh.positions.iter().map(|&p| frame.to_local(p)).collect(),
        triangles: mesh.triangles.clone(),
        groups: mesh.groups.clone(),
        ..Default::default()
    };
    let local_options = Options {
        ends: options.ends.as_ref().map(|e| e.iter().map(|&p| frame.to_local(p)).collect()),
        source: options.source.map(|p| frame.to_local(p)),
        ..options.clone()
    };
    let mut c = in_frame(&local, &local_options, &frame, quantum)?;
    for e in &mut c.ends {
        e.position = frame.to_world(e.position);
        e.normal = frame.direction_to_world(e.normal);
    }
    for b in &mut c.branches {
        for p in &mut b.points {
            *p = frame.to_world(*p);
        }
    }
    for f in &mut c.bifurcations {
        f.position = frame.to_world(f.position);
    }
    Ok(c)
}

/// Part `label` of `mesh` as a mesh of its own: its vertices, its triangles in file order, and
/// the file's groups it has triangles of.
fn cut(mesh: &Mesh, labels: &[u32], label: u32) -> Mesh {
    let whole = [Group::new("", 0..mesh.triangles.len() as u32)];
    let file_groups = if mesh.groups.is_empty() { &whole[..] } else { &mesh.groups[..] };
    let mut index = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut groups = Vec::new();
    for g in file_groups {
        let start = triangles.len() as u32;
        for t in g.triangles.clone().filter(|&t| labels[t as usize] == label) {
            triangles.push(mesh.triangles[t as usize].map(|v| {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = positions.len() as u32;
                    positions.push(mesh.positions[v as usize]);
                }
                index[v as usize]
            }));
        }
        if triangles.len() as u32 > start && !mesh.groups.is_empty() {
            groups.push(Group::new(g.name.clone(), start..triangles.len() as u32));
        }
    }
    Mesh { positions, triangles, groups, ..Default::default() }
}

/// The given ends nearest part `label` of all the parts' surfaces.
fn ends_of_part(ends: &[[f32; 3]], mesh: &Mesh, labels: &[u32], label: u32) -> Vec<[f32; 3]> {
    ends.iter()
        .copied()
        .filter(|&e| {
            let e = Vec3::from(e);
            let nearest =
                mesh.triangles.iter().enumerate().flat_map(|(t, tri)| tri.iter().map(move |&v| (t, v))).min_by(
                    |a, b| {
                        let da = (Vec3::from(mesh.positions[a.1 as usize]) - e).length_squared();
                        let db = (Vec3::from(mesh.positions[b.1 as usize]) - e).length_squared();
                        da.total_cmp(&db)
                    },
                );
            nearest.is_some_and(|(t, _)| labels[t] == label)
        })
        .collect()
}

/// Appends one part's tree to the others', moving its indices past theirs.
fn append(to: &mut Centrelines, tree: Centrelines) {
    let (ends, branches, forks) = (to.ends.len(), to.branches.len(), to.bifurcations.len());
    let node = |n: Node| match n {
        Node::End(e) => Node::End(e + ends),
        Node::Bifurcation(f) => Node::Bifurcation(f + forks),
    };
    to.ends.extend(tree.ends);
    to.branches.extend(tree.branches.into_iter().map(|mut b| {
        b.start = node(b.start);
        b.stop = node(b.stop);
        b.parent = b.parent.map(|p| p + branches);
        b
    }));
    to.bifurcations.extend(tree.bifurcations.into_iter().map(|mut f| {
        f.parent = f.parent.map(|p| p + branches);
        for d in &mut f.daughters {
            *d += branches;
        }
        for a in &mut f.between_daughters {
            a.a += branches;
            a.b += branches;
        }
        for a in &mut f.from_parent {
            a.branch += branches;
        }
        f
    }));
}

//! What every reader shares after parsing: dropping unusable faces and vertices, forming groups,
//! orienting faces and computing normals.

use std::collections::HashMap;

use rayon::prelude::*;

use super::{Ctx, Locate, NormalsSource, Stage};
use crate::error::{ErrorKind, ParseError};
use crate::mesh::{Group, Mesh};
use crate::normals::{compute_normals, compute_normals_and_winding, winding};
use crate::orient::{OrientReport, Orientation, Unchecked, orient_edge_by_edge_with, turn_by_volume};
use crate::topology::Topology;
use crate::warning::Warnings;

/// A reader's output before the shared clean-up.
#[derive(Debug, Default)]
pub(crate) struct RawMesh {
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub colours: Option<Vec<[f32; 3]>>,
    /// The file's per-vertex normals, when asked for and present.
    pub normals: Option<Vec<[f32; 3]>>,
    /// The file's other values per vertex.
    pub point_data: Vec<crate::mesh::PointArray>,
    /// The file's values per cell, one tuple per triangle of `triangles`.
    pub cell_data: Vec<crate::mesh::PointArray>,
    /// Group runs in triangle order; a run lasts until the next one starts.
    pub runs: Vec<Run>,
    pub warnings: Warnings,
}

/// The start of a run of triangles that belong to one group.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Run {
    pub start: u32,
    pub name: String,
    pub material: Option<String>,
    pub colour: Option<[f32; 3]>,
}

/// Turns a reader's output into a [`Mesh`] that keeps every invariant documented there.
/// The mesh, what orientation changed, the topology of the final triangles when it was built, and
/// what [`Orientation::Outward`] left to check.
pub(crate) type Finished = (Mesh, OrientReport, Option<Topology>, Option<Unchecked>);

/// Refuses a mesh past [`Mesh::MAX_TRIANGLES`], which the topology and the GPU cannot number.
pub(crate) fn check_triangle_count(triangles: usize) -> Result<(), ErrorKind> {
    if triangles > Mesh::MAX_TRIANGLES {
        return Err(ErrorKind::TooLarge(format!(
            "{triangles} triangles is more than Vena can index (at most {} triangles)",
            Mesh::MAX_TRIANGLES
        )));
    }
    Ok(())
}

pub(crate) fn finish(mut raw: RawMesh, ctx: &Ctx<'_>, locate: &Locate<'_>) -> Result<Finished, ParseError> {
    ctx.mark("parse");
    ctx.check()?;
    check_triangle_count(raw.triangles.len())?;
    if let Some(colours) = raw.colours.as_mut() {
        sanitise_colours(colours, &mut raw.warnings);
    }
    let declared = raw.triangles.len();
    drop_unusable(&mut raw);
    if raw.triangles.is_empty() {
        let reason = if declared == 0 {
            format!("the file has {} vertices and no faces (a point cloud or an empty model)", raw.positions.len())
        } else {
            format!("all {declared} faces were unusable (see the warnings: repeated or non-finite vertices)")
        };
        return Err(ErrorKind::NoTriangles(reason).into());
    }
    let groups = form_groups(&mut raw.triangles, std::mem::take(&mut raw.runs), &mut raw.cell_data);
    ctx.mark("clean");

    // Normals first when they are computed: their pass also measures the winding, which
    // orientation then needs (the volume of a surface that is one consistent patch, the usual
    // case, and where it is open), and they stay right unless a triangle flips.
    let orientation = ctx.options().orientation;
    let measure = orientation != Orientation::KeepFile;
    let file_normals = raw.normals.take().filter(|_| ctx.options().normals == NormalsSource::File);
    let computed = file_normals.is_none();
    let (mut normals, winding) = if file_normals.is_none() {
        ctx.stage(Stage::Normals, 0.88);
        ctx.check()?;
        let (n, w) = if measure {
            let (n, w) = compute_normals_and_winding(&raw.positions, &raw.triangles);
            (n, Some(w))
        } else {
            (compute_normals(&raw.positions, &raw.triangles), None)
        };
        ctx.mark("normals");
        (n, w)
    } else {
        let w = measure.then(|| winding(&raw.positions, &raw.triangles));
        (file_normals.unwrap_or_default(), w)
    };

    ctx.stage(Stage::Orienting, 0.9);
    ctx.check()?;
    let mut report = OrientReport::default();
    let mut kept_topology = None;
    let mut unchecked = None;
    match (orientation, winding) {
        (Orientation::Checked, Some(winding)) => {
            let mut topology = Topology::build(raw.positions.len(), &raw.triangles);
            ctx.mark("topology");
            report = orient_edge_by_edge_with(&raw.positions, &mut raw.triangles, &mut topology, Some(&winding.volume));
            ctx.mark("orient");
            kept_topology = Some(topology);
        }
        (Orientation::Outward, Some(winding)) => {
            let exact = computed.then_some(normals.as_mut_slice());
            let (turned, left) = turn_by_volume(&raw.positions, &mut raw.triangles, exact, &winding);
            report = turned;
            unchecked = Some(left);
            ctx.mark("turn outward");
        }
        _ => {}
    }
    for (kind, count, message) in crate::orient::warnings_of(&report) {
        raw.warnings.add_many(kind, None, count, || message);
    }

    let flipped = report.made_consistent > 0 || report.flipped_patches > 0;
    // Turned normals were negated with their triangles; the file's, or any after a check that
    // flipped some, are computed again.
    let stale = flipped && (kept_topology.is_some() || !computed);
    if stale {
        if !computed {
            raw.warnings.add("normals-recomputed", None, || {
                "the file's normals belong to faces that were re-oriented, so normals were computed".to_owned()
            });
        }
        ctx.stage(Stage::Normals, 0.95);
        normals = compute_normals(&raw.positions, &raw.triangles);
        ctx.mark("normals again");
    }
    let mesh = Mesh {
        positions: raw.positions,
        triangles: raw.triangles,
        normals: Some(normals),
        colours: raw.colours,
        groups,
        point_data: raw.point_data,
        cell_data: raw.cell_data,
        warnings: raw.warnings.finish(|o| locate.locate(o)),
    };
    debug_assert_eq!(mesh.validate(), Ok(()));
    Ok((mesh, report, kept_topology, unchecked))
}

/// Colour components that are not numbers become white, with a warning; the rest are clamped
/// to 0–1 (every reader's colours pass here, so none reaches the GPU undefined).
pub(crate) fn sanitise_colours(colours: &mut [[f32; 3]], warnings: &mut Warnings) {
    let nonfinite: u64 = colours
        .par_iter_mut()
        .map(|c| {
            let mut n = 0;
            for x in c.iter_mut() {
                if !x.is_finite() {
                    *x = 1.0;
                    n += 1;
                }
                *x = x.clamp(0.0, 1.0);
            }
            n
        })
        .sum();
    warnings.add_many("non-finite-color", None, nonfinite, || {
        "vertex colour component is not a number; white is used instead".to_owned()
    });
}

/// Removes vertices with non-finite coordinates, and triangles that use them or repeat a vertex.
fn drop_unusable(raw: &mut RawMesh) {
    let bad_vertex: Option<Vec<bool>> = raw
        .positions
        .par_iter()
        .any(|p| !p.iter().all(|c| c.is_finite()))
        .then(|| raw.positions.par_iter().map(|p| !p.iter().all(|c| c.is_finite())).collect());
    let is_bad = |t: &[u32; 3]| {
        t[0] == t[1]
            || t[1] == t[2]
            || t[0] == t[2]
            || bad_vertex.as_ref().is_some_and(|b| t.iter().any(|&v| b[v as usize]))
    };
    let bad_count = raw.triangles.par_iter().filter(|t| is_bad(t)).count();
    if bad_count > 0 {
        let repeated = raw.triangles.par_iter().filter(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2]).count();
        let example = raw.triangles.iter().position(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2]);
        if let Some(first) = example {
            let t = raw.triangles[first];
            raw.warnings.add_many("repeated-vertex", None, repeated as u64, || {
                format!(
                    "degenerate face dropped: triangle {} uses vertex {} twice ({} {} {})",
                    first + 1,
                    if t[0] == t[1] || t[0] == t[2] { t[0] + 1 } else { t[1] + 1 },
                    t[0] + 1,
                    t[1] + 1,
                    t[2] + 1
                )
            });
        }
        let nonfinite = (bad_count - repeated) as u64;
        raw.warnings.add_many("dropped-nonfinite-faces", None, nonfinite, || {
            "face dropped because a vertex has a non-finite coordinate".to_owned()
        });
        let mut kept = Vec::with_capacity(raw.triangles.len() - bad_count);
        let mut runs = raw.runs.iter_mut().peekable();
        let mut cells: Vec<Vec<f32>> = raw.cell_data.iter().map(|_| Vec::new()).collect();
        for (i, t) in raw.triangles.iter().enumerate() {
            while let Some(run) = runs.next_if(|r| r.start as usize <= i) {
                run.start = kept.len() as u32;
            }
            if !is_bad(t) {
                kept.push(*t);
                for (out, a) in cells.iter_mut().zip(&raw.cell_data) {
                    out.extend_from_slice(&a.values[i * a.components..(i + 1) * a.components]);
                }
            }
        }
        for (a, values) in raw.cell_data.iter_mut().zip(cells) {
            a.values = values;
        }
        for run in runs {
            run.start = kept.len() as u32;
        }
        raw.triangles = kept;
    }
    if let Some(bad) = bad_vertex {
        // Compact the vertex arrays so no NaN reaches bounds, normals or the GPU.
        let mut remap = vec![u32::MAX; bad.len()];
        let mut next = 0u32;
        for (i, b) in bad.iter().enumerate() {
            if !b {
                remap[i] = next;
                next += 1;
            }
        }
        let keep = |v: &mut Vec<[f32; 3]>| {
            let mut i = 0;
            v.retain(|_| {
                i += 1;
                !bad[i - 1]
            });
        };
        keep(&mut raw.positions);
        if let Some(c) = raw.colours.as_mut() {
            keep(c);
        }
        if let Some(n) = raw.normals.as_mut() {
            keep(n);
        }
        for a in raw.point_data.iter_mut() {
            let c = a.components;
            let mut i = 0;
            a.values.retain(|_| {
                i += 1;
                !bad[(i - 1) / c]
            });
        }
        for t in raw.triangles.iter_mut() {
            for v in t.iter_mut() {
                *v = remap[*v as usize];
            }
        }
    }
}

/// Builds contiguous groups from runs, moving triangles so that each group is one range when the file
/// comes back to a group it left (e.g. `g left`, `g right`, `g left`). Empty groups are dropped.
/// `cell_data` (a tuple per triangle) moves with the triangles.
fn form_groups(triangles: &mut Vec<[u32; 3]>, runs: Vec<Run>, cell_data: &mut [crate::mesh::PointArray]) -> Vec<Group> {
    let n = triangles.len() as u32;
    let mut runs: Vec<Run> = runs;
    if runs.first().is_none_or(|r| r.start > 0) {
        runs.insert(0, Run { start: 0, name: "default".to_owned(), material: None, colour: None });
    }
    // (group key index, start, end) of each non-empty run.
    let mut keys: Vec<(String, Option<String>, Option<[f32; 3]>)> = Vec::new();
    let mut index: HashMap<(String, Option<String>), usize> = HashMap::new();
    let mut spans: Vec<(usize, u32, u32)> = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        let end = runs.get(i + 1).map_or(n, |r| r.start).min(n);
        if end <= run.start {
            continue;
        }
        let key = (run.name.clone(), run.material.clone());
        let k = *index.entry(key).or_insert_with(|| {
            keys.push((run.name.clone(), run.material.clone(), run.colour));
            keys.len() - 1
        });
        match spans.last_mut() {
            Some(last) if last.0 == k && last.2 == run.start => last.2 = end,
            _ => spans.push((k, run.start, end)),
        }
    }
    let mut seen = vec![false; keys.len()];
    let contiguous = spans.iter().all(|s| !std::mem::replace(&mut seen[s.0], true));
    if !contiguous {
        let mut order: Vec<&(usize, u32, u32)> = spans.iter().collect();
        order.sort_by_key(|s| s.0); // stable: a group's runs keep their file order
        let mut moved = Vec::with_capacity(triangles.len());
        for s in &order {
            moved.extend_from_slice(&triangles[s.1 as usize..s.2 as usize]);
        }
        *triangles = moved;
        for a in cell_data.iter_mut() {
            let c = a.components;
            let mut values = Vec::with_capacity(a.values.len());
            for s in &order {
                values.extend_from_slice(&a.values[s.1 as usize * c..s.2 as usize * c]);
            }
            a.values = values;
        }
    }
    let mut sizes = vec![0u32; keys.len()];
    for s in &spans {
        sizes[s.0] += s.2 - s.1;
    }
    let mut name_uses: HashMap<&str, usize> = HashMap::new();
    for k in &keys {
        *name_uses.entry(k.0.as_str()).or_default() += 1;
    }
    let mut groups = Vec::with_capacity(keys.len());
    let mut start = 0u32;
    // Group order is the order of first appearance, which is also the triangle order now.
    let mut key_order: Vec<usize> = (0..keys.len()).collect();
    if contiguous {
        key_order = spans.iter().map(|s| s.0).collect();
    }
    for k in key_order {
        let (name, material, colour) = &keys[k];
        let name = match material {
            Some(m) if name_uses[name.as_str()] > 1 => format!("{name} ({m})"),
            _ => name.clone(),
        };
        groups.push(Group { name, material: material.clone(), colour: *colour, triangles: start..start + sizes[k] });
        start += sizes[k];
    }
    groups
}

/// A cell array (a tuple per cell of a VTK dataset, whose cells are numbered verts, lines,
/// polygons, strips) as a tuple per triangle, each triangle taking its cell's. `source` is each
/// triangle's section (0 verts, 1 lines, 2 polygons, 3 strips) and cell there; `per_section` the
/// cells of each section. `None` when the array has another length than the cells'.
pub(crate) fn cell_array_per_triangle(
    a: &crate::mesh::PointArray,
    source: &[(u8, u32)],
    per_section: [usize; 4],
) -> Option<crate::mesh::PointArray> {
    let c = a.components;
    if c == 0 || a.values.len() != per_section.iter().sum::<usize>() * c {
        return None;
    }
    let first = |section: u8| per_section[..section as usize].iter().sum::<usize>();
    let values = source
        .iter()
        .flat_map(|&(section, cell)| {
            let i = first(section) + cell as usize;
            a.values[i * c..(i + 1) * c].iter().copied()
        })
        .collect();
    Some(crate::mesh::PointArray { name: a.name.clone(), components: c, values })
}

/// Faces as a reader meets them: triangles at once, larger polygons kept until all vertices are
/// known (a file may list faces before vertices), then triangulated in place.
#[derive(Debug, Default)]
pub(crate) struct Faces {
    pub triangles: Vec<[u32; 3]>,
    /// (first triangle slot, first corner, corner count) per polygon.
    polygons: Vec<(u32, u32, u32)>,
    corners: Vec<u32>,
}

impl Faces {
    /// Adds a triangle strip's triangles, every other one turned so that the strip keeps one
    /// winding (VTK's convention).
    pub fn push_strip(&mut self, strip: &[u32]) {
        for k in 0..strip.len().saturating_sub(2) {
            let t = if k % 2 == 0 {
                [strip[k], strip[k + 1], strip[k + 2]]
            } else {
                [strip[k + 1], strip[k], strip[k + 2]]
            };
            self.triangles.push(t);
        }
    }

    /// Adds a face; `Err(corners)` when it has fewer than 3 corners.
    pub fn push(&mut self, face: &[u32]) -> Result<(), ErrorKind> {
        match face.len() {
            0..=2 => {
                return Err(ErrorKind::FaceTooSmall { corners: face.len() });
            }
            3 => self.triangles.push([face[0], face[1], face[2]]),
            n => {
                check_triangle_count(self.triangles.len() + n)?;
                if self.corners.len() + n > u32::MAX as usize {
                    return Err(ErrorKind::TooLarge("more than 4 billion polygon corners".to_owned()));
                }
                self.polygons.push((self.triangles.len() as u32, self.corners.len() as u32, n as u32));
                self.corners.extend_from_slice(face);
                self.triangles.resize(self.triangles.len() + n - 2, [0; 3]);
            }
        }
        Ok(())
    }

    /// Every face as triangles; indices must already be checked against `positions`.
    pub fn into_triangles(mut self, positions: &[[f32; 3]]) -> Vec<[u32; 3]> {
        for &(slot, first, len) in &self.polygons {
            let corners = &self.corners[first as usize..(first + len) as usize];
            let out = &mut self.triangles[slot as usize..(slot + len - 2) as usize];
            crate::triangulate::triangulate_polygon(positions, corners, out);
        }
        self.triangles
    }
}

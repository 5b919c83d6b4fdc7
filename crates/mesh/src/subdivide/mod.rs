//! Subdivision surfaces (SPEC §2.2): the original 6× scheme (a Catmull–Clark variant on
//! triangles) and Loop subdivision (4×), any number of levels, in parallel.
//!
//! Both run on the edge structure built once per level ([`Topology::build_with_edges`]). Edges used
//! by one triangle (boundaries), by three or more (non-manifold) and, optionally, edges between two
//! groups are creases: their new point is the midpoint, and a vertex on exactly two crease edges
//! follows the curve rule ¾·P + ⅛·(its two crease neighbours); a vertex on one or more than two
//! stays where it is (a corner). Children are emitted in their parent's order, so groups and
//! components carry through and every triangle keeps its winding.

mod catmull_clark;
mod loop_subdivision;

use glam::Vec3;
use rayon::prelude::*;

use crate::mesh::{Group, Mesh};
use crate::normals::compute_normals;
use crate::topology::{BOUNDARY, Edges, NON_MANIFOLD, Topology};

/// Which subdivision scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// The original's Catmull–Clark variant on triangles: face, edge and vertex points, six
    /// triangles per triangle (SPEC §2.2a). The default.
    #[default]
    Original,
    /// Loop subdivision with Loop's (1987) weights: four triangles per triangle.
    Loop,
}

impl Scheme {
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Original => "original",
            Scheme::Loop => "loop",
        }
    }

    pub fn parse(s: &str) -> Option<Scheme> {
        match s.to_ascii_lowercase().as_str() {
            "original" | "catmull-clark" | "cc" => Some(Scheme::Original),
            "loop" => Some(Scheme::Loop),
            _ => None,
        }
    }

    /// Children per triangle.
    pub fn factor(self) -> u64 {
        match self {
            Scheme::Original => 6,
            Scheme::Loop => 4,
        }
    }
}

/// The vertex rule of the original scheme: what `E_avg` averages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VertexRule {
    /// The original's rule: the mean of the new edge points around the vertex.
    #[default]
    Original,
    /// The textbook Catmull–Clark rule: the mean of the edge midpoints around the vertex.
    Textbook,
}

#[derive(Clone, Default)]
pub struct SubdivideOptions {
    pub scheme: Scheme,
    pub rule: VertexRule,
    pub levels: u32,
    /// Keep edges between two groups sharp (creases), so that groups keep their outlines.
    pub crease_groups: bool,
    /// The fraction done of all levels, as the stage "Subdividing".
    pub progress: crate::Progress,
    pub cancel: crate::Cancel,
}

impl std::fmt::Debug for SubdivideOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SubdivideOptions")
            .field("scheme", &self.scheme)
            .field("rule", &self.rule)
            .field("levels", &self.levels)
            .field("crease_groups", &self.crease_groups)
            .finish_non_exhaustive()
    }
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SubdivideError {
    #[error(
        "{levels} levels of {scheme} subdivision would make {triangles} triangles and need about {need_mb} MB, \
         but only {available_mb} MB of memory is available; choose fewer levels"
    )]
    TooLarge { levels: u32, scheme: &'static str, triangles: u64, need_mb: u64, available_mb: u64 },
    #[error(
        "{levels} levels of {scheme} subdivision would make {triangles} triangles, more than Vena can index \
         (at most {} triangles)",
        Mesh::MAX_TRIANGLES
    )]
    TooManyTriangles { levels: u32, scheme: &'static str, triangles: u64 },
    #[error("subdivision was cancelled")]
    Cancelled,
}

/// What subdivision will make, estimated before any work starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Estimate {
    pub vertices: u64,
    pub triangles: u64,
    /// Peak memory while making the last level, in bytes (output, input and working arrays).
    pub peak_bytes: u64,
}

/// The size of `levels` levels of `scheme` on `mesh`: exact triangle count, and a vertex count
/// from Euler's formula (exact for closed manifold meshes, close otherwise).
pub fn estimate(mesh: &Mesh, scheme: Scheme, levels: u32) -> Estimate {
    // In 128 bits, stopping once past 64: absurd level counts must be refused, not overflow or spin.
    let mut v = mesh.positions.len() as u128;
    let mut f = mesh.triangles.len() as u128;
    let mut peak = 0u128;
    for _ in 0..levels {
        if f > u128::from(u64::MAX) {
            break;
        }
        let e = f * 3 / 2 + 1;
        let (nv, nf) = match scheme {
            Scheme::Original => (v + e + f, f * 6),
            Scheme::Loop => (v + e, f * 4),
        };
        // Output positions, normals and triangles; the input; edge structure and accumulators.
        let output = nv * 24 + nf * 12;
        let input = v * 24 + f * 12;
        let working = f * 3 * 12 + e * 8 + v * 64 + nv * 24;
        peak = peak.max(output + input + working);
        (v, f) = (nv, nf);
    }
    let clamp = |x: u128| u64::try_from(x).unwrap_or(u64::MAX);
    Estimate { vertices: clamp(v), triangles: clamp(f), peak_bytes: clamp(peak) }
}

/// Memory the system says is available, where it says so (Linux: MemAvailable).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Subdivides `options.levels` times. Refuses, before starting, a level that would not fit in
/// memory or in 32-bit indices.
pub fn subdivide(mesh: &Mesh, options: &SubdivideOptions) -> Result<Mesh, SubdivideError> {
    let est = estimate(mesh, options.scheme, options.levels);
    let scheme = options.scheme.name();
    if est.triangles > Mesh::MAX_TRIANGLES as u64 || est.vertices > Mesh::MAX_VERTICES as u64 {
        return Err(SubdivideError::TooManyTriangles { levels: options.levels, scheme, triangles: est.triangles });
    }
    if let Some(available) = available_memory()
        && est.peak_bytes > available
    {
        return Err(SubdivideError::TooLarge {
            levels: options.levels,
            scheme,
            triangles: est.triangles,
            need_mb: est.peak_bytes >> 20,
            available_mb: available >> 20,
        });
    }
    let mut current = std::borrow::Cow::Borrowed(mesh);
    for level in 0..options.levels {
        if options.cancel.is_cancelled() {
            return Err(SubdivideError::Cancelled);
        }
        let report =
            |within: f32| options.progress.report("Subdividing", (level as f32 + within) / options.levels as f32);
        let next = level_once(&current, options, &report);
        current = std::borrow::Cow::Owned(next);
    }
    options.progress.report("Subdividing", 1.0);
    Ok(current.into_owned())
}

fn level_once(mesh: &Mesh, options: &SubdivideOptions, report: &dyn Fn(f32)) -> Mesh {
    let (topology, edges) = Topology::build_with_edges(mesh.positions.len(), &mesh.triangles);
    report(0.3);
    let creases = Creases::new(mesh, &topology, &edges, options.crease_groups);
    report(0.4);
    let (positions, triangles) = match options.scheme {
        Scheme::Original => catmull_clark::level(mesh, &topology, &edges, &creases, options.rule),
        Scheme::Loop => loop_subdivision::level(mesh, &topology, &edges, &creases),
    };
    drop((topology, creases));
    report(0.85);
    let factor = options.scheme.factor() as u32;
    let groups = mesh
        .groups
        .iter()
        .map(|g| Group { triangles: g.triangles.start * factor..g.triangles.end * factor, ..g.clone() })
        .collect();
    let colours = mesh.colours.as_ref().map(|c| child_colours(c, mesh, &edges, options.scheme));
    let point_data = mesh.point_data.iter().map(|a| child_point_data(a, mesh, &edges, options.scheme)).collect();
    // Children are in their parent's order: each inherits its parent's values.
    let cell_data = mesh
        .cell_data
        .iter()
        .map(|a| {
            let c = a.components.max(1);
            let values = a
                .values
                .chunks_exact(c)
                .flat_map(|t| std::iter::repeat_n(t, factor as usize))
                .flatten()
                .copied()
                .collect();
            crate::mesh::PointArray { name: a.name.clone(), components: c, values }
        })
        .collect();
    let normals = compute_normals(&positions, &triangles);
    Mesh {
        positions,
        triangles,
        normals: Some(normals),
        colours,
        groups,
        point_data,
        cell_data,
        warnings: mesh.warnings.clone(),
    }
}

/// The file's values at the new vertices, in the order the schemes make them (old vertices, edge
/// points, then face points): kept at old vertices, and at edge and face points the mean of their
/// edge's or triangle's values (linear interpolation: data is not smoothed like the surface).
/// Whole-number arrays (labels, ids) take their first vertex's value instead, so a label never
/// becomes a value between two labels.
fn child_point_data(
    array: &crate::mesh::PointArray,
    mesh: &Mesh,
    edges: &Edges,
    scheme: Scheme,
) -> crate::mesh::PointArray {
    let c = array.components.max(1);
    let labels = array.values.iter().all(|v| !v.is_finite() || v.fract() == 0.0);
    let mut values = array.values.clone();
    let mut push = |ids: &[u32]| {
        for k in 0..c {
            let of = |i: u32| array.values[i as usize * c + k];
            values.push(if labels { of(ids[0]) } else { ids.iter().map(|&i| of(i)).sum::<f32>() / ids.len() as f32 });
        }
    };
    for e in &edges.ends {
        push(e);
    }
    if scheme == Scheme::Original {
        for t in &mesh.triangles {
            push(t);
        }
    }
    crate::mesh::PointArray { name: array.name.clone(), components: c, values }
}

/// Colours of the new vertices: kept at old vertices, averaged at edge and face points.
fn child_colours(colours: &[[f32; 3]], mesh: &Mesh, edges: &Edges, scheme: Scheme) -> Vec<[f32; 3]> {
    let mean = |ids: &[u32]| {
        (ids.iter().map(|&i| Vec3::from(colours[i as usize])).sum::<Vec3>() / ids.len() as f32).to_array()
    };
    let mut out = colours.to_vec();
    out.extend(edges.ends.iter().map(|e| mean(e)));
    if scheme == Scheme::Original {
        out.extend(mesh.triangles.iter().map(|t| mean(t)));
    }
    out
}

/// Which edges are creases.
pub(crate) struct Creases {
    pub crease: Vec<bool>,
}

impl Creases {
    fn new(mesh: &Mesh, topology: &Topology, edges: &Edges, crease_groups: bool) -> Creases {
        let group_of: Option<Vec<u32>> = (crease_groups && mesh.groups.len() > 1).then(|| {
            let mut g = vec![0u32; mesh.triangles.len()];
            for (i, group) in mesh.groups.iter().enumerate() {
                g[group.triangles.start as usize..group.triangles.end as usize].fill(i as u32);
            }
            g
        });
        let crease = edges
            .first_half
            .par_iter()
            .map(|&h| {
                let o = topology.opposite[h as usize];
                o == BOUNDARY
                    || o == NON_MANIFOLD
                    || group_of.as_ref().is_some_and(|g| g[h as usize / 3] != g[o as usize / 3])
            })
            .collect();
        Creases { crease }
    }
}

/// Per-vertex sums gathered from the half-edges leaving each vertex, and from crease edges.
#[derive(Clone, Copy, Default)]
pub(crate) struct Ring {
    /// Sum over the half-edges leaving the vertex of whatever the scheme adds.
    pub sum: Vec3,
    /// A second sum (the original scheme's face points).
    pub sum2: Vec3,
    pub valence: u32,
    pub crease_sum: Vec3,
    pub creases: u32,
}

/// Gathers a [`Ring`] for every vertex; `leaving(h)` gives what half-edge `h` adds to its start
/// vertex's two sums. In parallel, each worker into its own array, then added up.
pub(crate) fn gather_rings(
    mesh: &Mesh,
    edges: &Edges,
    creases: &Creases,
    leaving: impl Fn(usize) -> (Vec3, Vec3) + Sync,
) -> Vec<Ring> {
    let n = mesh.positions.len();
    let halves = mesh.triangles.len() * 3;
    let parts = rayon::current_num_threads().clamp(1, 8).min(halves / 300_000 + 1);
    let part_len = halves.div_ceil(parts).max(1);
    let p = |v: u32| Vec3::from(mesh.positions[v as usize]);
    let mut rings: Vec<Vec<Ring>> = (0..parts)
        .into_par_iter()
        .map(|part| {
            let mut acc = vec![Ring::default(); n];
            for h in part * part_len..((part + 1) * part_len).min(halves) {
                let t = mesh.triangles[h / 3];
                let (a, b) = (t[h % 3], t[(h + 1) % 3]);
                let (s1, s2) = leaving(h);
                let r = &mut acc[a as usize];
                r.sum += s1;
                r.sum2 += s2;
                r.valence += 1;
                let e = edges.of_half_edge[h] as usize;
                if creases.crease[e] && edges.first_half[e] == h as u32 {
                    let ra = &mut acc[a as usize];
                    ra.crease_sum += p(b);
                    ra.creases += 1;
                    let rb = &mut acc[b as usize];
                    rb.crease_sum += p(a);
                    rb.creases += 1;
                }
            }
            acc
        })
        .collect();
    let mut total = rings.pop().unwrap_or_else(|| vec![Ring::default(); n]);
    let others = &rings;
    total.par_iter_mut().enumerate().with_min_len(1 << 14).for_each(|(v, r)| {
        for o in others {
            let x = &o[v];
            r.sum += x.sum;
            r.sum2 += x.sum2;
            r.valence += x.valence;
            r.crease_sum += x.crease_sum;
            r.creases += x.creases;
        }
    });
    total
}

/// The crease and corner rules every scheme shares; `None` for a smooth vertex.
pub(crate) fn crease_rule(p: Vec3, ring: &Ring) -> Option<Vec3> {
    match ring.creases {
        0 => None,
        2 => Some(p * 0.75 + ring.crease_sum * 0.125),
        _ => Some(p),
    }
}

/// The third corner of half-edge `h`'s triangle (the one not on the edge).
#[inline]
pub(crate) fn across(mesh: &Mesh, h: usize) -> u32 {
    mesh.triangles[h / 3][(h + 2) % 3]
}

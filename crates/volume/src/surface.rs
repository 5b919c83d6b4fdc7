//! A volume's surfaces: for a label map, one closed surface per label; for a grey-level image,
//! the iso-surface at a level. The surface runs along the voxel faces between different labels
//! (each face once, its corners shared), so labels that touch share their interface exactly and
//! every surface is closed and outward by construction; for a grey-level image each corner then
//! moves to where the values cross the level (interpolated, as surface nets do). It is then
//! smoothed (Taubin's λ|μ filter, which keeps the volume and does not shrink thin vessels; lines
//! where three or more faces meet, such as the rim of an interface, are smoothed only along
//! themselves, as VTK's windowed-sinc filter treats them), split into one group per label (each
//! with its own vertices, so normals do not cancel across an interface), optionally decimated
//! with meshoptimizer (interface vertices kept), and placed in the volume's LPS coordinates.

use glam::DVec3;
use rayon::prelude::*;
use vena_mesh::{Group, Mesh, PointArray};

use crate::error::ErrorKind;
use crate::{Reading, Samples, Volume};

#[derive(Clone)]
pub struct SurfaceOptions {
    /// Only this label (others count as background).
    pub label: Option<u32>,
    /// Labels, a grey-level image, or as the file says.
    pub reading: Reading,
    /// The most voxel faces to build surfaces of (default: what half this machine's memory holds,
    /// [`BYTES_PER_FACE`] each, at most 16 GiB).
    pub max_faces: Option<u64>,
    /// Threshold a grey-level image here (default: halfway between its least and greatest value);
    /// given for a label map, the label map is thresholded too.
    pub level: Option<f32>,
    /// Which side of the level a grey-level image's object is (default: the side that does not
    /// touch the image's border, [`Inside::Auto`]).
    pub inside: Inside,
    /// Smoothing passes (each a λ and a μ step); 0 leaves the voxel faces.
    pub smooth: u32,
    /// Keep about this fraction of each label's triangles (meshoptimizer), 0–1.
    pub decimate: Option<f32>,
    pub progress: vena_mesh::Progress,
    pub cancel: vena_mesh::Cancel,
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        SurfaceOptions {
            label: None,
            reading: Reading::Auto,
            max_faces: None,
            level: None,
            inside: Inside::Auto,
            smooth: DEFAULT_SMOOTHING,
            decimate: None,
            progress: vena_mesh::Progress::none(),
            cancel: vena_mesh::Cancel::never(),
        }
    }
}

/// Which side of a grey-level image's level is the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Inside {
    /// The side the image's border is not on: below for a level set (negative inside, as VMTK
    /// and ITK write them), above for a CT's contrast or a mask.
    #[default]
    Auto,
    /// The voxels at or above the level.
    Above,
    /// The voxels below it.
    Below,
}

/// Whether more than half of the image's border voxels are at or above `level`.
fn border_mostly_above(volume: &Volume, level: f32) -> bool {
    let [nx, ny, nz] = volume.dims;
    let (mut above, mut all) = (0u64, 0u64);
    let mut count = |i: usize, j: usize, k: usize| {
        let v = volume.values.get(i + nx * (j + ny * k));
        all += 1;
        above += u64::from(v.is_finite() && v >= level);
    };
    for k in 0..nz {
        for j in 0..ny {
            if k == 0 || k + 1 == nz || j == 0 || j + 1 == ny {
                (0..nx).for_each(|i| count(i, j, k));
            } else {
                count(0, j, k);
                count(nx.saturating_sub(1), j, k);
            }
        }
    }
    2 * above > all
}

/// Smoothing passes by default: enough to take the steps of the voxels off a vessel.
pub const DEFAULT_SMOOTHING: u32 = 50;
const LAMBDA: f64 = 0.5;
const MU: f64 = -0.51;

/// What the surface is of: each group's label value (0 for a threshold) and voxel count.
#[derive(Debug, Clone, PartialEq)]
pub struct Made {
    pub mesh: Mesh,
    pub labels: Vec<(u32, u64)>,
    /// The threshold used, for a grey-level image.
    pub level: Option<f32>,
    /// Whether its object was below the level (a level set), and why that side.
    pub below: Option<(bool, &'static str)>,
    /// Voxels given to a label where two of its voxels touched along an edge only.
    pub mended: usize,
    /// Why the values were read as labels or as an image ([`Volume::kind`]).
    pub why: String,
}

/// One voxel face: corners counter-clockwise seen from the `pos` side (the normal points from the
/// voxel labelled `neg` to the voxel labelled `pos`), labels as indices into the label list.
#[derive(Clone, Copy)]
struct Face {
    corners: [u32; 4],
    neg: u16,
    pos: u16,
}

pub fn surface(volume: &Volume, options: &SurfaceOptions) -> Result<Made, ErrorKind> {
    let report = |stage: &str, f: f32| options.progress.report(stage, f);
    report("Finding the labels", 0.0);
    let reading = match (options.level, options.reading) {
        (Some(_), Reading::Labels) => {
            return Err(ErrorKind::Unsupported(
                "--level reads the volume as a grey-level image and --labels as a label map: give one".into(),
            ));
        }
        (Some(_), _) => Reading::Grey,
        (None, r) => r,
    };
    let kind = volume.kind(reading)?;
    if let Some(only) = options.label
        && !kind.labels
    {
        return Err(ErrorKind::Unsupported(format!(
            "--label {only} picks one label of a label map, but this volume is read as {}{}",
            kind.why,
            if options.level.is_some() { " (--level was given)" } else { "" }
        )));
    }
    // The grids hold only the box of the voxels that can be on a surface (non-zero labels, or
    // values at or above the level), found from the samples before anything is widened: a
    // vessel in a 1024³ volume costs its box, not 2 GB of labels.
    let [lo, hi] = if kind.labels { [0.0; 2] } else { volume.range() };
    if !kind.labels && lo > hi {
        return Err(ErrorKind::NoSurface("no voxel has a finite value".into()));
    }
    let level = (!kind.labels).then(|| options.level.unwrap_or((lo + hi) / 2.0));
    let below = level.map(|l| match options.inside {
        Inside::Above => (false, "as asked"),
        Inside::Below => (true, "as asked"),
        Inside::Auto if border_mostly_above(volume, l) => (true, "the side that does not touch the image's border"),
        Inside::Auto => (false, "the side that does not touch the image's border"),
    });
    let is_below = below.is_some_and(|(b, _)| b);
    let wanted = |v: f32| match level {
        Some(l) => v.is_finite() && (v >= l) != is_below,
        None => v != 0.0,
    };
    let nothing = || {
        ErrorKind::NoSurface(match level {
            Some(l) if is_below => format!("no voxel is below the level {l}"),
            Some(l) => format!("no voxel is at or above the level {l}"),
            None => "the label map has no labelled voxel".to_owned(),
        })
    };
    let Some(bounds) = box_of(&volume.values, volume.dims, wanted) else { return Err(nothing()) };
    let fused = if kind.labels { label_grid(&volume.values, volume.dims, bounds, options.label) } else { None };
    // The grid holds each voxel's label (its value in a fused pass, else its place in `labels`
    // from 1), and `marks` says which grid value each entry of `labels` has.
    let (grid, labels, marks) = match (fused, level) {
        (Some((grid, found)), _) => {
            let labels = chosen(found, options.label)?;
            let marks = labels.iter().map(|&(v, _)| v as u16).collect();
            (grid, labels, marks)
        }
        (None, None) => {
            // Labels past 65535: each voxel's place in the label list.
            let found = volume.labels();
            if found.len() > crate::MAX_LABELS {
                return Err(ErrorKind::Unsupported(format!(
                    "more than {} labels: Vena makes at most that many surfaces",
                    crate::MAX_LABELS
                )));
            }
            let labels = chosen(found, options.label)?;
            let place: std::collections::HashMap<u32, u16> =
                labels.iter().enumerate().map(|(k, &(v, _))| (v, k as u16 + 1)).collect();
            let (grid, _) = box_grid(
                &volume.values,
                volume.dims,
                bounds,
                || (),
                |_, values, out| {
                    for (o, &v) in out.iter_mut().zip(values) {
                        *o = if v > 0.0 { place.get(&(v as u32)).copied().unwrap_or(0) } else { 0 };
                    }
                    true
                },
            )
            .expect("every row is taken");
            let marks = (1..=labels.len() as u16).collect();
            (grid, labels, marks)
        }
        (None, Some(level)) => {
            let (grid, counts) = box_grid(
                &volume.values,
                volume.dims,
                bounds,
                || 0u64,
                |count, values, out| {
                    for (o, &v) in out.iter_mut().zip(values) {
                        let inside = v.is_finite() && (v >= level) != is_below;
                        *o = u16::from(inside);
                        *count += u64::from(inside);
                    }
                    true
                },
            )
            .expect("every row is taken");
            (grid, vec![(0u32, counts.iter().sum())], vec![1])
        }
    };
    if labels.iter().all(|&(_, n)| n == 0) {
        return Err(nothing());
    }
    report("Finding the surface", 0.1);
    // Outside the box (of the chosen label, once more) is background, as outside the grid is.
    let (mut grid, dims, inner) = crop(grid, bounds.size);
    let offset = inner + DVec3::from_array(bounds.first.map(|v| v as f64));
    let mended = mend_edge_contacts(&mut grid, dims);
    // What the surfaces will take is known from the voxel faces before any is made: refuse what
    // would not fit (a speckle of isolated voxels makes six faces each) instead of aborting.
    let faces = count_faces(&grid, dims);
    let budget = options.max_faces.unwrap_or_else(face_budget);
    if faces > budget {
        return Err(ErrorKind::TooLarge(format!(
            "its surfaces would have {} voxel faces (about {:.1} GB to build, {BYTES_PER_FACE} bytes a face); \
             Vena builds at most {} here: pick one label \
             with --label, or crop the volume or clear its speckle first",
            vena_mesh::stats::thousands(faces),
            faces as f64 * BYTES_PER_FACE as f64 / 1e9,
            vena_mesh::stats::thousands(budget)
        )));
    }
    let (mut corners, faces) = voxel_faces(&grid, dims);
    if let Some(level) = level {
        let [nx, ny, nz] = volume.dims.map(|n| n as i64);
        let o = [offset.x as i64, offset.y as i64, offset.z as i64];
        let value = |v: [i64; 3]| {
            let [i, j, k] = [v[0] + o[0], v[1] + o[1], v[2] + o[2]];
            let inside = (0..nx).contains(&i) && (0..ny).contains(&j) && (0..nz).contains(&k);
            inside.then(|| volume.values.get((i + nx * (j + ny * k)) as usize))
        };
        toward_level(&mut corners, &faces, value, level);
    }
    drop(grid);
    if options.cancel.is_cancelled() {
        return Err(ErrorKind::Cancelled);
    }
    let shift = offset - DVec3::splat(0.5);
    let mut positions: Vec<DVec3> = corners.par_iter().map(|&c| volume.position(c + shift)).collect();
    drop(corners);
    if options.smooth > 0 {
        report("Smoothing", 0.3);
        smooth(&mut positions, &faces, options.smooth, &options.progress.part(0.3, 0.5), &options.cancel)?;
    }
    report("Making the surfaces", 0.8);
    // A volume whose axes are left-handed in LPS turns the faces' winding inside out.
    let flip = volume.ijk_to_lps.determinant() < 0.0;
    let (mut mesh, on_interface) = split(&positions, &faces, &marks, flip);
    let kept: Vec<usize> = (0..labels.len()).filter(|&k| !mesh.groups[k].is_empty()).collect();
    mesh.groups = kept
        .iter()
        .map(|&k| {
            let value = labels[k].0;
            let name = match level {
                Some(l) => format!("level {l}"),
                None => volume.label_name(value),
            };
            let mut g = Group::new(name, mesh.groups[k].triangles.clone());
            g.colour = volume.segments.iter().find(|s| s.value == value).and_then(|s| s.colour);
            g
        })
        .collect();
    if let Some(r) = options.decimate.filter(|r| *r < 1.0) {
        report("Decimating", 0.85);
        decimate(&mut mesh, &on_interface, r.max(0.001));
    }
    let label_of: Vec<f32> = mesh
        .groups
        .iter()
        .zip(&kept)
        .flat_map(|(g, &k)| std::iter::repeat_n(if level.is_some() { 1.0 } else { labels[k].0 as f32 }, g.len()))
        .collect();
    mesh.cell_data.push(PointArray { name: "Label".into(), components: 1, values: label_of });
    mesh.normals = Some(vena_mesh::compute_normals(&mesh.positions, &mesh.triangles));
    report("Making the surfaces", 1.0);
    Ok(Made { mesh, labels, level, below, mended, why: kind.why })
}

/// Each voxel's label, and each label's value and voxel count.
type LabelGrid = (Vec<u16>, Vec<(u32, u64)>);

/// One pass over a label map's box: the grid of labels (each voxel's value, 0 for background and
/// for labels other than `only`) and every label's voxel count; `None` when a value is not a
/// whole number from 0 to 65535.
fn label_grid(values: &Samples, dims: [usize; 3], bounds: Bounds, only: Option<u32>) -> Option<LabelGrid> {
    const LABELS: usize = 1 << 16;
    let (grid, counts) = box_grid(
        values,
        dims,
        bounds,
        || vec![0u64; LABELS],
        |counts, values, out| {
            for (o, &v) in out.iter_mut().zip(values) {
                if v == 0.0 {
                    *o = 0;
                    continue;
                }
                if !(v > 0.0 && v < LABELS as f32 && v.fract() == 0.0) {
                    return false;
                }
                counts[v as usize] += 1;
                *o = if only.is_none_or(|l| l == v as u32) { v as u16 } else { 0 };
            }
            true
        },
    )?;
    let mut total = vec![0u64; LABELS];
    for c in counts {
        total.iter_mut().zip(&c).for_each(|(a, b)| *a += b);
    }
    let found = total.iter().enumerate().filter(|(_, n)| **n > 0).map(|(v, &n)| (v as u32, n)).collect();
    Some((grid, found))
}

/// A box of voxels: its first corner and its size, in voxels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Bounds {
    first: [usize; 3],
    size: [usize; 3],
}

/// The box of the voxels for which `wanted` holds, in one pass over the values (slab by slab).
fn box_of(values: &Samples, dims: [usize; 3], wanted: impl Fn(f32) -> bool + Sync + Send) -> Option<Bounds> {
    let [nx, ny, _] = dims;
    let slabs: Vec<_> = values.par_chunks(nx * ny, |_, slab| slab_box(slab, nx, |v| wanted(*v))).collect();
    joined(&slabs)
}

/// The rows (along i) and columns of a slab that hold a wanted voxel: `[i0, i1, j0, j1]`.
fn slab_box<T>(slab: &[T], nx: usize, wanted: impl Fn(&T) -> bool) -> Option<[usize; 4]> {
    let mut b: Option<[usize; 4]> = None;
    for (j, row) in slab.chunks(nx).enumerate() {
        let Some(first) = row.iter().position(&wanted) else { continue };
        let last = row.iter().rposition(&wanted).unwrap_or(first);
        b = Some(match b {
            None => [first, last, j, j],
            Some([a, z, j0, _]) => [a.min(first), z.max(last), j0, j],
        });
    }
    b
}

/// The box of the slabs' boxes (one per k).
fn joined(slabs: &[Option<[usize; 4]>]) -> Option<Bounds> {
    let k0 = slabs.iter().position(Option::is_some)?;
    let k1 = slabs.iter().rposition(Option::is_some)?;
    let [mut i0, mut i1, mut j0, mut j1] = [usize::MAX, 0, usize::MAX, 0];
    for b in slabs.iter().flatten() {
        (i0, i1, j0, j1) = (i0.min(b[0]), i1.max(b[1]), j0.min(b[2]), j1.max(b[3]));
    }
    Some(Bounds { first: [i0, j0, k0], size: [i1 - i0 + 1, j1 - j0 + 1, k1 - k0 + 1] })
}

/// The grid of a box of the volume, row by row: `row(acc, values, out)` fills one row of the grid
/// from the row's values, with one accumulator for each group of slabs (made in parallel).
/// `None` as soon as a row says to stop.
fn box_grid<A: Send>(
    values: &Samples,
    dims: [usize; 3],
    bounds: Bounds,
    init: impl Fn() -> A + Sync + Send,
    row: impl Fn(&mut A, &[f32], &mut [u16]) -> bool + Sync + Send,
) -> Option<(Vec<u16>, Vec<A>)> {
    let [nx, ny, _] = dims;
    let [sx, sy, sz] = bounds.size;
    let [i0, j0, k0] = bounds.first;
    let mut grid = vec![0u16; sx * sy * sz];
    let slabs = sz.div_ceil(4 * rayon::current_num_threads()).max(1);
    let accs = grid
        .par_chunks_mut(sx * sy * slabs)
        .enumerate()
        .map(|(c, group)| {
            let mut acc = init();
            let mut buf = Vec::new();
            for (r, out) in group.chunks_mut(sx).enumerate() {
                let (j, k) = (r % sy, c * slabs + r / sy);
                let from = i0 + nx * (j0 + j + ny * (k0 + k));
                if !row(&mut acc, values.slice_into(from..from + sx, &mut buf), out) {
                    return None;
                }
            }
            Some(acc)
        })
        .collect::<Option<Vec<A>>>()?;
    Some((grid, accs))
}

/// The labels a surface is made of: all, or `only` (which must have voxels).
fn chosen(mut labels: Vec<(u32, u64)>, only: Option<u32>) -> Result<Vec<(u32, u64)>, ErrorKind> {
    if let Some(only) = only {
        if !labels.iter().any(|&(v, _)| v == only) {
            let known: Vec<String> = labels.iter().map(|(v, _)| v.to_string()).collect();
            return Err(ErrorKind::NoSurface(format!(
                "no voxel has label {only}: the labels are {}",
                if known.is_empty() { "none".to_owned() } else { known.join(", ") }
            )));
        }
        labels.retain(|&(v, _)| v == only);
    }
    Ok(labels)
}

/// The smallest box of the grid holding every labelled voxel: its voxels, size and first index.
fn crop(grid: Vec<u16>, dims: [usize; 3]) -> (Vec<u16>, [usize; 3], DVec3) {
    let [nx, ny, _] = dims;
    let slab = nx * ny;
    let boxes: Vec<Option<[usize; 4]>> = grid.par_chunks(slab).map(|s| slab_box(s, nx, |&v| v != 0)).collect();
    let Some(Bounds { first: [i0, j0, k0], size }) = joined(&boxes) else {
        return (grid, dims, DVec3::ZERO);
    };
    if size == dims {
        return (grid, dims, DVec3::ZERO);
    }
    let mut out = vec![0u16; size[0] * size[1] * size[2]];
    out.par_chunks_mut(size[0] * size[1]).enumerate().for_each(|(k, s)| {
        for (j, row) in s.chunks_mut(size[0]).enumerate() {
            let from = i0 + nx * (j0 + j + ny * (k0 + k));
            row.copy_from_slice(&grid[from..from + size[0]]);
        }
    });
    (out, size, DVec3::new(i0 as f64, j0 as f64, k0 as f64))
}

/// Whether each row of voxels (along i; index j + ny k) holds a labelled voxel: most rows of a
/// vessel's box are background, and what looks for surfaces skips them.
fn labelled_rows(grid: &[u16], dims: [usize; 3]) -> Vec<bool> {
    grid.par_chunks(dims[0].max(1)).with_min_len(256).map(|row| row.iter().any(|&v| v != 0)).collect()
}

/// Where two voxels of a label touch along an edge only (the other two voxels around the edge are
/// not of it), its surface would meet itself along that edge. One of the other two voxels, a
/// background one where there is one, joins the label instead, until no such edge is left.
/// Returns how many voxels changed.
fn mend_edge_contacts(grid: &mut [u16], dims: [usize; 3]) -> usize {
    let [nx, ny, nz] = dims;
    let mut rows = labelled_rows(grid, dims);
    let row = |j: usize, k: usize| j + ny * k;
    let index = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    // The two in-plane steps of each orientation of a 2 × 2 block.
    let steps = [(1, nx), (1, nx * ny), (nx, nx * ny)];
    let limits = |o: usize| match o {
        0 => (nx.saturating_sub(1), ny.saturating_sub(1), nz),
        1 => (nx.saturating_sub(1), ny, nz.saturating_sub(1)),
        _ => (nx, ny.saturating_sub(1), nz.saturating_sub(1)),
    };
    let mut changed = 0;
    for _ in 0..8 {
        let mut this_pass = 0;
        for (o, &(s, t)) in steps.iter().enumerate() {
            let (li, lj, lk) = limits(o);
            for k in 0..lk {
                for j in 0..lj {
                    // The block's two diagonals each join two of these rows: both must hold labels.
                    let (r0, r1, r2, r3) = match o {
                        0 => (row(j, k), row(j + 1, k), row(j + 1, k), row(j, k)),
                        1 => (row(j, k), row(j, k + 1), row(j, k), row(j, k + 1)),
                        _ => (row(j, k), row(j + 1, k + 1), row(j + 1, k), row(j, k + 1)),
                    };
                    if !((rows[r0] && rows[r1]) || (rows[r2] && rows[r3])) {
                        continue;
                    }
                    for i in 0..li {
                        let a = index(i, j, k);
                        let (b, c, d) = (a + s, a + t, a + s + t);
                        for (p, q, r, w) in [(a, d, b, c), (b, c, a, d)] {
                            let l = grid[p];
                            if l != 0 && grid[q] == l && grid[r] != l && grid[w] != l {
                                let fill = if grid[r] == 0 || grid[w] != 0 { r } else { w };
                                grid[fill] = l;
                                rows[fill / nx] = true;
                                this_pass += 1;
                            }
                        }
                    }
                }
            }
        }
        changed += this_pass;
        if this_pass == 0 {
            break;
        }
    }
    changed
}

/// Every face between voxels of different labels (outside the grid counts as background), with
/// the corners they use, in voxel-corner coordinates (corner c of an axis lies at c - 0.5).
/// What building the surfaces takes for each voxel face, at its peak (corners, faces, the
/// smoothing's neighbours, the split mesh and its normals), measured on a speckle of isolated
/// voxels, the worst case (docs/dev/PERFORMANCE.md, memory).
pub const BYTES_PER_FACE: u64 = 160;

/// The most voxel faces the surfaces may have: half of this machine's memory, at most 16 GiB.
fn face_budget() -> u64 {
    let total = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            m.lines()
                .find(|l| l.starts_with("MemTotal:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|kb| kb.parse::<u64>().ok()).map(|kb| kb * 1024))
        })
        .unwrap_or(8 << 30);
    (total / 2).min(16 << 30) / BYTES_PER_FACE
}

/// The number of voxel faces between different labels (outside the grid is background), in
/// one parallel pass that allocates nothing.
fn count_faces(grid: &[u16], dims: [usize; 3]) -> u64 {
    let [nx, ny, nz] = dims;
    let at = |i: usize, j: usize, k: usize| grid[i + nx * (j + ny * k)];
    (0..nz)
        .into_par_iter()
        .map(|k| {
            let mut n = 0u64;
            for j in 0..ny {
                for i in 0..nx {
                    let a = at(i, j, k);
                    let next = [
                        if i + 1 < nx { at(i + 1, j, k) } else { 0 },
                        if j + 1 < ny { at(i, j + 1, k) } else { 0 },
                        if k + 1 < nz { at(i, j, k + 1) } else { 0 },
                    ];
                    n += next.iter().filter(|&&b| b != a).count() as u64;
                    // The faces on the grid's low sides, against the background outside.
                    if a != 0 {
                        n += u64::from(i == 0) + u64::from(j == 0) + u64::from(k == 0);
                    }
                }
            }
            n
        })
        .sum()
}

fn voxel_faces(grid: &[u16], dims: [usize; 3]) -> (Vec<DVec3>, Vec<Face>) {
    let [nx, ny, nz] = dims;
    let at = |i: usize, j: usize, k: usize| grid[i + nx * (j + ny * k)];
    let rows = labelled_rows(grid, dims);
    let labelled = |j: usize, k: usize| rows[j + ny * k];
    let row = nx + 1;
    let plane = row * (ny + 1);
    let mut corners: Vec<DVec3> = Vec::new();
    let mut faces: Vec<Face> = Vec::new();
    // Corner (x, y) of plane z, through the rolling maps of planes k (low) and k + 1 (high).
    let id = |maps: &mut [Vec<u32>; 2], corners: &mut Vec<DVec3>, x: usize, y: usize, z: usize, upper: bool| {
        let m = &mut maps[usize::from(upper)][x + row * y];
        if *m == u32::MAX {
            *m = corners.len() as u32;
            corners.push(DVec3::new(x as f64, y as f64, z as f64));
        }
        *m
    };
    let mut maps = [vec![u32::MAX; plane], vec![u32::MAX; plane]];
    for k in 0..=nz {
        // Layer k - 1 below, layer k above: faces across z in plane k.
        let below = |i: usize, j: usize| if k == 0 { 0 } else { at(i, j, k - 1) };
        let above = |i: usize, j: usize| if k == nz { 0 } else { at(i, j, k) };
        // Plane k is `high` of the layer below; now it becomes `low`.
        maps.swap(0, 1);
        maps[1].fill(u32::MAX);
        for j in 0..ny {
            if !((k > 0 && labelled(j, k - 1)) || (k < nz && labelled(j, k))) {
                continue;
            }
            for i in 0..nx {
                let (a, b) = (below(i, j), above(i, j));
                if a != b {
                    let c = [
                        id(&mut maps, &mut corners, i, j, k, false),
                        id(&mut maps, &mut corners, i + 1, j, k, false),
                        id(&mut maps, &mut corners, i + 1, j + 1, k, false),
                        id(&mut maps, &mut corners, i, j + 1, k, false),
                    ];
                    faces.push(Face { corners: c, neg: a, pos: b });
                }
            }
        }
        if k == nz {
            break;
        }
        // Faces across x and y within layer k, between planes k (low) and k + 1 (high).
        for j in 0..ny {
            if !labelled(j, k) {
                continue;
            }
            for i in 0..=nx {
                let a = if i == 0 { 0 } else { at(i - 1, j, k) };
                let b = if i == nx { 0 } else { at(i, j, k) };
                if a != b {
                    let c = [
                        id(&mut maps, &mut corners, i, j, k, false),
                        id(&mut maps, &mut corners, i, j + 1, k, false),
                        id(&mut maps, &mut corners, i, j + 1, k + 1, true),
                        id(&mut maps, &mut corners, i, j, k + 1, true),
                    ];
                    faces.push(Face { corners: c, neg: a, pos: b });
                }
            }
        }
        for j in 0..=ny {
            if !((j > 0 && labelled(j - 1, k)) || (j < ny && labelled(j, k))) {
                continue;
            }
            for i in 0..nx {
                let a = if j == 0 { 0 } else { at(i, j - 1, k) };
                let b = if j == ny { 0 } else { at(i, j, k) };
                if a != b {
                    let c = [
                        id(&mut maps, &mut corners, i, j, k, false),
                        id(&mut maps, &mut corners, i, j, k + 1, true),
                        id(&mut maps, &mut corners, i + 1, j, k + 1, true),
                        id(&mut maps, &mut corners, i + 1, j, k, false),
                    ];
                    faces.push(Face { corners: c, neg: a, pos: b });
                }
            }
        }
    }
    (corners, faces)
}

/// For a grey-level image: puts each corner at the mean of the points where the values cross
/// `level` on the faces it is on (each interpolated between the two voxel centres either side of
/// the face, through its middle), as surface nets place their vertices, so that the surface is
/// the iso-surface, not the voxels' boundary (on a sphere: within 0.04 of a voxel, against 0.4).
fn toward_level(corners: &mut [DVec3], faces: &[Face], value: impl Fn([i64; 3]) -> Option<f32>, level: f32) {
    let mut moves = vec![(DVec3::ZERO, 0u32); corners.len()];
    for f in faces {
        let c = f.corners.map(|k| corners[k as usize]);
        let low = c.iter().fold(DVec3::splat(f64::INFINITY), |m, p| m.min(*p));
        // The face lies across the axis its four corners share.
        let Some(axis) = (0..3).find(|&a| c.iter().all(|p| p[a] == c[0][a])) else { continue };
        let mut neg = [low.x as i64, low.y as i64, low.z as i64];
        let pos = neg;
        neg[axis] -= 1;
        let (Some(a), Some(b)) = (value(neg), value(pos)) else { continue };
        if a == b {
            continue;
        }
        // Where the line between the two centres meets the level, from the face (at its middle).
        let t = (f64::from(level - a) / f64::from(b - a)).clamp(0.0, 1.0) - 0.5;
        let crossing = (c[0] + c[1] + c[2] + c[3]) / 4.0 + DVec3::AXES[axis] * t;
        for &k in &f.corners {
            let m = &mut moves[k as usize];
            *m = (m.0 + crossing, m.1 + 1);
        }
    }
    for (p, (sum, n)) in corners.iter_mut().zip(moves) {
        if n > 0 {
            *p = sum / f64::from(n);
        }
    }
}

/// Taubin λ|μ smoothing over the faces' edges. A corner on an edge that does not join exactly two
/// faces (the rim of an interface, where three faces meet; voxels touching along an edge only)
/// moves along such edges alone, and only when it has two of them; others stay.
fn smooth(
    positions: &mut [DVec3],
    faces: &[Face],
    passes: u32,
    progress: &vena_mesh::Progress,
    cancel: &vena_mesh::Cancel,
) -> Result<(), ErrorKind> {
    let n = positions.len();
    let mut edges: Vec<(u32, u32)> = faces
        .par_iter()
        .flat_map_iter(|f| {
            (0..4).map(move |e| {
                let (a, b) = (f.corners[e], f.corners[(e + 1) % 4]);
                (a.min(b), a.max(b))
            })
        })
        .collect();
    edges.par_sort_unstable();
    // Each distinct edge once, marked when it does not join exactly two faces.
    let mut unique: Vec<(u32, u32, bool)> = Vec::with_capacity(edges.len() / 2);
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j] == edges[i] {
            j += 1;
        }
        unique.push((edges[i].0, edges[i].1, j - i != 2));
        i = j;
    }
    drop(edges);
    let mut degree = vec![0u32; n + 1];
    let mut feature = vec![0u8; n];
    for &(a, b, f) in &unique {
        degree[a as usize + 1] += 1;
        degree[b as usize + 1] += 1;
        if f {
            feature[a as usize] = feature[a as usize].saturating_add(1);
            feature[b as usize] = feature[b as usize].saturating_add(1);
        }
    }
    for v in 0..n {
        degree[v + 1] += degree[v];
    }
    let offsets = degree;
    let mut next = offsets.clone();
    let mut neighbours = vec![(0u32, false); offsets[n] as usize];
    for &(a, b, f) in &unique {
        neighbours[next[a as usize] as usize] = (b, f);
        next[a as usize] += 1;
        neighbours[next[b as usize] as usize] = (a, f);
        next[b as usize] += 1;
    }
    drop(unique);
    let mut other = positions.to_vec();
    let step = |from: &[DVec3], to: &mut [DVec3], factor: f64| {
        to.par_iter_mut().enumerate().with_min_len(4096).for_each(|(v, out)| {
            let p = from[v];
            let around = &neighbours[offsets[v] as usize..offsets[v + 1] as usize];
            let (sum, count) = match feature[v] {
                0 => around.iter().fold((DVec3::ZERO, 0), |(s, c), &(u, _)| (s + from[u as usize], c + 1)),
                2 => around
                    .iter()
                    .filter(|(_, f)| *f)
                    .fold((DVec3::ZERO, 0), |(s, c), &(u, _)| (s + from[u as usize], c + 1)),
                _ => (p, 1),
            };
            *out = p + factor * (sum / f64::from(count.max(1)) - p);
        });
    };
    for pass in 0..passes {
        step(positions, &mut other, LAMBDA);
        step(&other, positions, MU);
        if cancel.is_cancelled() {
            return Err(ErrorKind::Cancelled);
        }
        progress.report("Smoothing", (pass + 1) as f32 / passes as f32);
    }
    Ok(())
}

/// One group per label, each with its own vertices; the faces of a label outward. Also says of
/// each vertex whether it lies on an interface between two labels.
fn split(positions: &[DVec3], faces: &[Face], marks: &[u16], flip: bool) -> (Mesh, Vec<bool>) {
    let mut interface = vec![false; positions.len()];
    for f in faces.iter().filter(|f| f.neg != 0 && f.pos != 0) {
        f.corners.iter().for_each(|&c| interface[c as usize] = true);
    }
    let mut out_positions: Vec<[f32; 3]> = Vec::new();
    let mut on_interface = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut groups = Vec::with_capacity(marks.len());
    let mut local = vec![(0u16, 0u32); positions.len()];
    for &label in marks {
        let first = triangles.len() as u32;
        for f in faces {
            let outward = if f.pos == label {
                false
            } else if f.neg == label {
                true
            } else {
                continue;
            };
            let mut ids = [0u32; 4];
            for (k, &c) in f.corners.iter().enumerate() {
                let slot = &mut local[c as usize];
                if slot.0 != label {
                    *slot = (label, out_positions.len() as u32);
                    out_positions.push(positions[c as usize].as_vec3().to_array());
                    on_interface.push(interface[c as usize]);
                }
                ids[k] = slot.1;
            }
            // The same diagonal for both labels of an interface face: the shorter one.
            let p = |k: usize| positions[f.corners[k] as usize];
            let [a, b, c, d] = if p(0).distance_squared(p(2)) <= p(1).distance_squared(p(3)) {
                ids
            } else {
                [ids[1], ids[2], ids[3], ids[0]]
            };
            // Corners run counter-clockwise seen from the `pos` side: outward for `neg`.
            if outward != flip {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, c, b]);
                triangles.push([a, d, c]);
            }
        }
        groups.push(Group::new(String::new(), first..triangles.len() as u32));
    }
    (Mesh { positions: out_positions, triangles, groups, ..Mesh::default() }, on_interface)
}

/// Simplifies each group alone to about `ratio` of its triangles, keeping the vertices marked in
/// `locks` (where two labels meet, so they still meet exactly).
fn decimate(mesh: &mut Mesh, locks: &[bool], ratio: f32) {
    let Ok(adapter) = meshopt::VertexDataAdapter::new(bytemuck::cast_slice(&mesh.positions), 12, 0) else { return };
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    for g in &mut mesh.groups {
        let indices: Vec<u32> =
            mesh.triangles[g.triangles.start as usize..g.triangles.end as usize].iter().flatten().copied().collect();
        let target = ((indices.len() as f32 * ratio) as usize / 3 * 3).max(3);
        let kept = meshopt::simplify_with_locks(
            &indices,
            &adapter,
            locks,
            target,
            1.0,
            meshopt::SimplifyOptions::empty(),
            None,
        );
        let start = triangles.len() as u32;
        triangles.extend(kept.chunks_exact(3).map(|t| [t[0], t[1], t[2]]));
        g.triangles = start..triangles.len() as u32;
    }
    mesh.triangles = triangles;
    // Drop the vertices no triangle uses any more.
    let mut used = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    for t in &mut mesh.triangles {
        for v in t.iter_mut() {
            if used[*v as usize] == u32::MAX {
                used[*v as usize] = positions.len() as u32;
                positions.push(mesh.positions[*v as usize]);
            }
            *v = used[*v as usize];
        }
    }
    mesh.positions = positions;
}

//! A coarse stand-in for very large models (SPEC §7.5), drawn while the view moves: vertex
//! clustering (Rossignac–Borrel). Vertices are snapped to a uniform grid, each occupied cell keeps
//! the mean of its vertices, and triangles whose corners fall into three different cells survive.
//! It is fast (a sort and two parallel passes), keeps groups, and never invents geometry; it is
//! not meant for measurement or export, only for the moving picture.

use glam::Vec3;
use rayon::prelude::*;

use crate::mesh::{Group, Mesh};
use crate::normals::compute_normals;

/// A mesh of roughly `target` triangles that looks like `mesh` from afar; `mesh` itself (cloned)
/// when it is already that small.
pub fn cluster(mesh: &Mesh, target: usize) -> Mesh {
    if mesh.triangles.len() <= target.max(1) || mesh.positions.is_empty() {
        return mesh.clone();
    }
    let bounds = mesh.bounds();
    // The cell size needs the area roughly: a million evenly spread triangles give it to well
    // under a percent, at a fraction of a pass over every triangle.
    let stride = (mesh.triangles.len() / (1 << 20)).max(1);
    let sampled: f64 =
        mesh.triangles.par_iter().step_by(stride).map(|t| f64::from(mesh.triangle_cross(t).length())).sum();
    let area = 0.5 * sampled * stride as f64;
    // A surface of area A cut into cells of side s keeps about 2.5 A / s² triangles (measured on
    // scanned and segmented models; a flat grid would give 2).
    let cell = (2.5 * area / target as f64).sqrt().max(f64::from(bounds.size().max_element()) / 2_000_000.0) as f32;
    let cell = if cell > 0.0 && cell.is_finite() { cell } else { return mesh.clone() };
    let origin = bounds.min;
    let max_cell = Vec3::splat(2_097_151.0);
    let cell_of = |p: [f32; 3]| ((Vec3::from(p) - origin) / cell).floor().max(Vec3::ZERO).min(max_cell);
    let cells = (bounds.size() / cell).floor() + Vec3::ONE;
    let (remap, positions) = if f64::from(cells.x) * f64::from(cells.y) * f64::from(cells.z) <= f64::from(1u32 << 24) {
        dense_cells(mesh, cells, cell_of)
    } else {
        sorted_cells(mesh, cell_of)
    };
    // Triangles and groups, in order.
    let mut triangles = Vec::with_capacity(target + target / 2);
    let mut groups = Vec::with_capacity(mesh.groups.len());
    for g in &mesh.groups {
        let first = triangles.len() as u32;
        let kept: Vec<[u32; 3]> = mesh.triangles[g.triangles.start as usize..g.triangles.end as usize]
            .par_iter()
            .filter_map(|t| {
                let mut c = t.map(|v| remap[v as usize]);
                if c[0] == c[1] || c[1] == c[2] || c[0] == c[2] {
                    return None;
                }
                // Snapping can fold a triangle over; turn it back to face the way the original did,
                // so the stand-in of a closed surface can still have its back faces culled.
                let p = |i: u32| Vec3::from(positions[i as usize]);
                let now = (p(c[1]) - p(c[0])).cross(p(c[2]) - p(c[0]));
                if now.dot(mesh.triangle_cross(t)) < 0.0 {
                    c.swap(1, 2);
                }
                Some(c)
            })
            .collect();
        triangles.extend(kept);
        let end = triangles.len() as u32;
        if end > first {
            groups.push(Group { triangles: first..end, ..g.clone() });
        }
    }
    let colours = mesh.colours.as_ref().map(|c| {
        let mut out = vec![[0.0f32; 3]; positions.len()];
        let mut n = vec![0u32; positions.len()];
        for (i, col) in c.iter().enumerate() {
            let k = remap[i] as usize;
            out[k] = (Vec3::from(out[k]) + Vec3::from(*col)).to_array();
            n[k] += 1;
        }
        out.iter_mut().zip(n).for_each(|(o, k)| *o = (Vec3::from(*o) / k.max(1) as f32).to_array());
        out
    });
    let normals = compute_normals(&positions, &triangles);
    Mesh { positions, triangles, normals: Some(normals), colours, groups, ..Mesh::default() }
}

/// Each vertex's cell in a grid of `cells` (at most 2²⁴ of them): a dense table from cell to new
/// vertex, numbered in order of first use, and the mean of each cell's vertices.
fn dense_cells(mesh: &Mesh, cells: Vec3, cell_of: impl Fn([f32; 3]) -> Vec3 + Sync) -> (Vec<u32>, Vec<[f32; 3]>) {
    let (nx, ny) = (cells.x as u32, cells.y as u32);
    let mut remap: Vec<u32> = mesh
        .positions
        .par_iter()
        .map(|p| {
            let q = cell_of(*p).min(cells - Vec3::ONE);
            q.x as u32 + nx * (q.y as u32 + ny * q.z as u32)
        })
        .collect();
    let mut id = vec![u32::MAX; (cells.x * cells.y * cells.z) as usize];
    let mut count = 0u32;
    for c in &mut remap {
        let slot = &mut id[*c as usize];
        if *slot == u32::MAX {
            *slot = count;
            count += 1;
        }
        *c = *slot;
    }
    drop(id);
    let sums = mesh
        .positions
        .par_iter()
        .zip(remap.par_iter())
        .with_min_len(1 << 16)
        .fold(
            || vec![(Vec3::ZERO, 0u32); count as usize],
            |mut acc, (p, &k)| {
                let e = &mut acc[k as usize];
                e.0 += Vec3::from(*p);
                e.1 += 1;
                acc
            },
        )
        .reduce(
            || vec![(Vec3::ZERO, 0u32); count as usize],
            |mut a, b| {
                a.iter_mut().zip(b).for_each(|(x, y)| {
                    x.0 += y.0;
                    x.1 += y.1;
                });
                a
            },
        );
    let positions = sums.into_iter().map(|(s, n)| (s / n.max(1) as f32).to_array()).collect();
    (remap, positions)
}

/// The same for grids too large for a table: vertices sorted by cell, each run one new vertex.
fn sorted_cells(mesh: &Mesh, cell_of: impl Fn([f32; 3]) -> Vec3 + Sync) -> (Vec<u32>, Vec<[f32; 3]>) {
    let key = |p: [f32; 3]| -> u64 {
        let q = cell_of(p);
        (q.x as u64) | ((q.y as u64) << 21) | ((q.z as u64) << 42)
    };
    let mut order: Vec<(u64, u32)> = mesh.positions.par_iter().enumerate().map(|(i, p)| (key(*p), i as u32)).collect();
    order.par_sort_unstable();
    let mut remap = vec![0u32; mesh.positions.len()];
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && order[end].0 == order[start].0 {
            end += 1;
        }
        let sum: Vec3 = order[start..end].iter().map(|(_, i)| Vec3::from(mesh.positions[*i as usize])).sum();
        let id = positions.len() as u32;
        positions.push((sum / (end - start) as f32).to_array());
        for (_, i) in &order[start..end] {
            remap[*i as usize] = id;
        }
        start = end;
    }
    (remap, positions)
}

/// The run of `stand_in`'s triangles of each of `model`'s groups, in the model's order: the
/// simplifier drops a group that lost every triangle, and what colours or hides groups by their
/// place among the model's must still find each (an empty run for a dropped one).
pub fn group_runs(stand_in: &Mesh, model: &Mesh) -> Vec<std::ops::Range<u32>> {
    let mut kept = stand_in.groups.iter().peekable();
    let mut end = 0;
    model
        .groups
        .iter()
        .map(|g| match kept.peek() {
            Some(k) if k.name == g.name => {
                let run = k.triangles.clone();
                end = run.end;
                kept.next();
                run
            }
            _ => end..end,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fine_sphere_clusters_to_about_the_target() {
        let sphere = crate::samples::icosphere(6); // 81,920 triangles
        let coarse = cluster(&sphere, 5_000);
        coarse.validate().unwrap();
        assert!(coarse.triangle_count() > 2_000 && coarse.triangle_count() < 12_000, "{}", coarse.triangle_count());
        // Still a unit sphere: every vertex close to radius 1.
        assert!(coarse.positions.iter().all(|p| (Vec3::from(*p).length() - 1.0).abs() < 0.05));
        assert_eq!(cluster(&sphere, 100_000).triangle_count(), sphere.triangle_count(), "small meshes are kept");
    }

    #[test]
    fn a_group_that_vanishes_keeps_an_empty_run() {
        let mut stand_in = crate::samples::icosphere(1);
        let n = stand_in.triangle_count() as u32;
        stand_in.groups = vec![Group::new("a", 0..10), Group::new("c", 10..n)];
        let mut model = stand_in.clone();
        model.groups = vec![Group::new("a", 0..10), Group::new("b", 10..12), Group::new("c", 12..n)];
        assert_eq!(group_runs(&stand_in, &model), vec![0..10, 10..10, 10..n]);
    }

    #[test]
    fn groups_are_kept() {
        let sample = crate::samples::neck_veins_with_voxel(2.0);
        let coarse = cluster(&sample, sample.triangle_count() / 4);
        coarse.validate().unwrap();
        let names = |m: &Mesh| m.groups.iter().map(|g| g.name.clone()).collect::<Vec<_>>();
        assert_eq!(names(&coarse), names(&sample));
    }
}

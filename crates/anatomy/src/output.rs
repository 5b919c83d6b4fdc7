//! What the tree is written as: VTK PolyData polylines with VMTK's array names (so ParaView, VMTK
//! and 3D Slicer read them as their own), and the surface split by branch.

use vena_mesh::Mesh;
use vena_mesh::io::vtp_write::{DataArray, PolyData};

use crate::Centrelines;

/// One polyline per branch, with point data `MaximumInscribedSphereRadius`, `EquivalentRadius`
/// (NaN where the section is not closed), `Abscissas` (distance from the source) and `BranchId`,
/// and cell data `BranchId`.
pub fn centreline_polydata(c: &Centrelines) -> PolyData {
    let mut data = PolyData::default();
    let (mut inscribed, mut equivalent, mut along, mut point_branch) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (b, branch) in c.branches.iter().enumerate() {
        let first = data.points.len() as u32;
        data.points.extend_from_slice(&branch.points);
        data.lines.push((first..first + branch.points.len() as u32).collect());
        inscribed.extend_from_slice(&branch.inscribed);
        equivalent.extend_from_slice(&branch.equivalent);
        along.extend_from_slice(&branch.from_source);
        point_branch.extend(std::iter::repeat_n(b as i32, branch.points.len()));
    }
    data.point_data = vec![
        DataArray::f32("MaximumInscribedSphereRadius", 1, inscribed),
        DataArray::f32("EquivalentRadius", 1, equivalent),
        DataArray::f32("Abscissas", 1, along),
        DataArray::i32("BranchId", point_branch),
    ];
    data.cell_data = vec![DataArray::i32("BranchId", (0..c.branches.len() as i32).collect())];
    data
}

/// The surface with cell data `BranchId` (the branch of each triangle).
pub fn surface_polydata(mesh: &Mesh, branch_of_triangle: &[u32]) -> PolyData {
    let mut data = PolyData {
        points: mesh.positions.clone(),
        triangles: mesh.triangles.clone(),
        cell_data: vec![DataArray::i32("BranchId", branch_of_triangle.iter().map(|&b| b as i32).collect())],
        ..PolyData::default()
    };
    if let Some(normals) = &mesh.normals {
        data.point_data.push(DataArray::f32("Normals", 3, normals.iter().flatten().copied().collect()));
    }
    data
}

/// The branch of a triangle on a part of the model that has no tree (`BranchId` −1 in files).
pub const NO_BRANCH: u32 = u32::MAX;

/// One group per branch ("branch 0", "branch 1", …), and "no centreline" for the triangles of a
/// part without a tree.
pub fn branch_labels(branch_of_triangle: &[u32]) -> vena_mesh::regroup::Labels {
    let count = branch_of_triangle.iter().copied().filter(|&b| b != NO_BRANCH).max().map_or(0, |m| m + 1);
    let labels: Vec<u32> = branch_of_triangle.iter().map(|&b| if b == NO_BRANCH { count } else { b }).collect();
    let mut names: Vec<String> = (0..count).map(|k| format!("branch {k}")).collect();
    if branch_of_triangle.contains(&NO_BRANCH) {
        names.push("no centreline".to_owned());
    }
    vena_mesh::regroup::Labels { labels, names }
}

/// The surface with its triangles regrouped, one group per branch ("branch 0", "branch 1", …).
pub fn branch_groups(mesh: &Mesh, branch_of_triangle: &[u32]) -> Mesh {
    let labels = branch_labels(branch_of_triangle);
    let (mut grouped, _) = vena_mesh::regroup::apply(mesh, &labels);
    grouped.warnings.clear();
    grouped
}

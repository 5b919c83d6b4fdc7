//! Scalar fields computed on the surface, one value per vertex: mean and Gaussian curvature, the
//! standard discrete operators of Meyer, Desbrun, Schröder and Barr (2003): the cotangent
//! Laplacian of the positions and the angle deficit, each over the vertex's mixed Voronoi area
//! (robust on obtuse triangles). Open-boundary and non-manifold vertices, where neither operator is
//! defined, get NaN ("no value"), never an invented number.

use glam::DVec3;

use crate::mesh::Mesh;
use crate::normals::compute_normals;
use crate::topology::{BOUNDARY, NON_MANIFOLD, Topology};

/// A field the library computes from the geometry alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// H = (κ1 + κ2) / 2, positive where the surface bulges outward (1/r on a sphere of radius r).
    MeanCurvature,
    /// K = κ1 κ2 (1/r² on a sphere, 0 on a cylinder).
    GaussianCurvature,
}

impl Field {
    pub fn name(self) -> &'static str {
        match self {
            Field::MeanCurvature => "curvature-mean",
            Field::GaussianCurvature => "curvature-gaussian",
        }
    }
}

/// The mean and Gaussian curvature at each vertex (NaN on boundaries, non-manifold edges and
/// vertices no triangle uses). Faces must face outward for the sign of the mean curvature.
pub fn curvatures(mesh: &Mesh) -> (Vec<f32>, Vec<f32>) {
    let n = mesh.positions.len();
    let p: Vec<DVec3> = mesh.positions.iter().map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into())).collect();
    let mut area = vec![0.0f64; n];
    let mut laplacian = vec![DVec3::ZERO; n];
    let mut angle_sum = vec![0.0f64; n];
    let mut undefined = vec![false; n];
    let mut used = vec![false; n];
    let topology = Topology::build(n, &mesh.triangles);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            used[tri[k] as usize] = true;
            let o = topology.opposite[3 * t + k];
            if o == BOUNDARY || o == NON_MANIFOLD {
                undefined[tri[k] as usize] = true;
                undefined[tri[(k + 1) % 3] as usize] = true;
            }
        }
        let [a, b, c] = tri.map(|v| p[v as usize]);
        let double_area = (b - a).cross(c - a).length();
        if double_area <= 0.0 {
            continue;
        }
        let corners = [(a, b, c), (b, c, a), (c, a, b)];
        // cot of the angle at each corner, and the angle itself.
        let cot: [f64; 3] = corners.map(|(x, y, z)| (y - x).dot(z - x) / double_area);
        let angle: [f64; 3] = corners.map(|(x, y, z)| (y - x).angle_between(z - x));
        let obtuse = angle.iter().position(|&g| g > std::f64::consts::FRAC_PI_2);
        let tri_area = double_area * 0.5;
        for k in 0..3 {
            let (i, j, l) = (tri[k] as usize, tri[(k + 1) % 3] as usize, tri[(k + 2) % 3] as usize);
            // The edge i-j is opposite corner l, the edge i-l opposite corner j.
            laplacian[i] += (p[j] - p[i]) * cot[(k + 2) % 3] + (p[l] - p[i]) * cot[(k + 1) % 3];
            angle_sum[i] += angle[k];
            area[i] += match obtuse {
                None => {
                    ((p[j] - p[i]).length_squared() * cot[(k + 2) % 3]
                        + (p[l] - p[i]).length_squared() * cot[(k + 1) % 3])
                        / 8.0
                }
                Some(o) if o == k => tri_area / 2.0,
                Some(_) => tri_area / 4.0,
            };
        }
    }
    let normals = match &mesh.normals {
        Some(normals) if normals.len() == n => normals.clone(),
        _ => compute_normals(&mesh.positions, &mesh.triangles),
    };
    let mut mean = vec![f32::NAN; n];
    let mut gaussian = vec![f32::NAN; n];
    for v in 0..n {
        if !used[v] || undefined[v] || area[v] <= 0.0 {
            continue;
        }
        let normal = DVec3::new(normals[v][0].into(), normals[v][1].into(), normals[v][2].into());
        // Δx = -2 H n, with Δx the cotangent Laplacian over twice the mixed area.
        let delta = laplacian[v] / (2.0 * area[v]);
        mean[v] = (-0.5 * delta.dot(normal)) as f32;
        gaussian[v] = ((2.0 * std::f64::consts::PI - angle_sum[v]) / area[v]) as f32;
    }
    (mean, gaussian)
}

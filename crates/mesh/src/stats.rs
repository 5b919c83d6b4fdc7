//! Whole-mesh measurements for `vena info` and the viewer's status: components, boundary and
//! non-manifold edges, closedness, area and volume.

use glam::DVec3;
use rayon::prelude::*;

use crate::mesh::{Bounds, Mesh};
use crate::topology::{BOUNDARY, Components, EdgeCounts, NON_MANIFOLD, Topology};

/// What `vena info` reports about a mesh's shape.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshStats {
    pub vertices: usize,
    pub triangles: usize,
    pub components: u32,
    /// Components with no boundary or non-manifold edge.
    pub closed_components: u32,
    pub edges: EdgeCounts,
    pub bounds: Bounds,
    pub area: f64,
    /// Sum of the closed components' enclosed volumes (positive when they face outward).
    pub closed_volume: f64,
}

impl MeshStats {
    pub fn compute(mesh: &Mesh, topology: &Topology) -> MeshStats {
        let components = Components::compute(mesh.positions.len(), &mesh.triangles);
        let count = components.count as usize;
        // Per component: open? and signed volume (meaningful only when closed).
        let mut open = vec![false; count];
        let mut volume = vec![0.0f64; count];
        let bounds = mesh.bounds();
        let origin = bounds.center().as_dvec3();
        let per_triangle: Vec<(bool, f64)> = mesh
            .triangles
            .par_iter()
            .enumerate()
            .map(|(t, tri)| {
                let o = &topology.opposite[3 * t..3 * t + 3];
                let is_open = o.iter().any(|&h| h == BOUNDARY || h == NON_MANIFOLD);
                let p = |i: u32| DVec3::from(mesh.positions[i as usize].map(f64::from)) - origin;
                (is_open, p(tri[0]).dot(p(tri[1]).cross(p(tri[2]))) / 6.0)
            })
            .collect();
        for (t, (is_open, v)) in per_triangle.into_iter().enumerate() {
            let c = components.triangle_labels[t] as usize;
            open[c] |= is_open;
            volume[c] += v;
        }
        let closed_components = open.iter().filter(|o| !**o).count() as u32;
        let closed_volume = volume.iter().zip(&open).filter(|(_, o)| !**o).map(|(v, _)| *v).sum();
        MeshStats {
            vertices: mesh.positions.len(),
            triangles: mesh.triangles.len(),
            components: components.count,
            closed_components,
            edges: topology.edge_counts(&mesh.triangles),
            bounds,
            area: mesh.area(),
            closed_volume,
        }
    }

    pub fn is_closed(&self) -> bool {
        self.edges.boundary == 0 && self.edges.non_manifold == 0
    }
}

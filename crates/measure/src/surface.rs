//! The surface as distances and sections walk it: positions, triangles, the triangle across each
//! edge, the numbered edges and which triangles hold each edge and each vertex.

use glam::Vec3;
use vena_mesh::topology::Edges;
use vena_mesh::{Topology, VertexFans};

use crate::MeasureError;

pub struct Surface {
    pub(crate) positions: Vec<Vec3>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) topology: Topology,
    pub(crate) edges: Edges,
    pub(crate) fans: VertexFans,
    /// `edge_triangles[edge_offsets[e]..edge_offsets[e + 1]]` hold edge `e`.
    edge_offsets: Vec<u32>,
    edge_triangles: Vec<u32>,
}

impl Surface {
    /// About 60 bytes per triangle beyond the mesh; linear time.
    pub fn new(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<Surface, MeasureError> {
        if triangles.is_empty() {
            return Err(MeasureError::Empty);
        }
        for (k, t) in triangles.iter().enumerate() {
            if t.iter().any(|&v| v as usize >= positions.len()) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(MeasureError::Hierarchy(format!(
                    "triangle {k} ({} {} {}) is not a triangle",
                    t[0], t[1], t[2]
                )));
            }
        }
        let (topology, edges) = Topology::build_with_edges(positions.len(), triangles);
        let fans = VertexFans::build(positions.len(), triangles);
        let mut edge_offsets = vec![0u32; edges.count() + 1];
        for &e in &edges.of_half_edge {
            edge_offsets[e as usize + 1] += 1;
        }
        for e in 0..edges.count() {
            edge_offsets[e + 1] += edge_offsets[e];
        }
        let mut fill = edge_offsets.clone();
        let mut edge_triangles = vec![0u32; edges.of_half_edge.len()];
        for (h, &e) in edges.of_half_edge.iter().enumerate() {
            edge_triangles[fill[e as usize] as usize] = (h / 3) as u32;
            fill[e as usize] += 1;
        }
        Ok(Surface {
            positions: positions.iter().map(|&p| Vec3::from(p)).collect(),
            triangles: triangles.to_vec(),
            topology,
            edges,
            fans,
            edge_offsets,
            edge_triangles,
        })
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    pub(crate) fn triangles_of_edge(&self, e: u32) -> &[u32] {
        &self.edge_triangles[self.edge_offsets[e as usize] as usize..self.edge_offsets[e as usize + 1] as usize]
    }

    pub(crate) fn check(&self, triangle: u32) -> Result<(), MeasureError> {
        if triangle as usize >= self.triangles.len() {
            return Err(MeasureError::NoTriangle { triangle, count: self.triangles.len() });
        }
        Ok(())
    }

    pub(crate) fn corners(&self, triangle: u32) -> [Vec3; 3] {
        self.triangles[triangle as usize].map(|v| self.positions[v as usize])
    }
}

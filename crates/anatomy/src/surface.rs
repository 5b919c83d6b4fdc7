//! The surface's distance queries, through parry3d's bounding volume hierarchy: the closest point
//! (the exact radius of the inscribed sphere at a point) and the wall a ray meets (sections).

use glam::Vec3;
use parry3d::math::Vector;
use parry3d::query::{PointQueryWithLocation, Ray};
use parry3d::shape::{CompositeShapeRef, TriMesh};
use vena_mesh::Topology;

use crate::AnatomyError;

pub(crate) fn to_parry(p: Vec3) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

pub(crate) fn from_parry(p: Vector) -> Vec3 {
    Vec3::new(p.x, p.y, p.z)
}

/// The model's surface (as given: open ends stay open) with its hierarchy.
pub(crate) struct Surface {
    tree: TriMesh,
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// The triangle across each edge, for walking around sections.
    pub topology: Topology,
}

impl Surface {
    /// `triangles` must not repeat a vertex within a triangle; `topology` is theirs.
    pub fn new(positions: &[[f32; 3]], triangles: &[[u32; 3]], topology: Topology) -> Result<Surface, AnatomyError> {
        let vertices = positions.iter().map(|p| Vector::new(p[0], p[1], p[2])).collect();
        let tree = TriMesh::new(vertices, triangles.to_vec()).map_err(|e| AnatomyError::Surface(e.to_string()))?;
        Ok(Surface {
            tree,
            positions: positions.iter().map(|p| Vec3::from(*p)).collect(),
            triangles: triangles.to_vec(),
            topology,
        })
    }

    /// How far a ray from `origin` along the unit `dir` goes before it meets the surface.
    pub fn ray(&self, origin: Vec3, dir: Vec3) -> Option<f32> {
        let ray = Ray::new(to_parry(origin), to_parry(dir));
        CompositeShapeRef(&self.tree)
            .cast_local_ray_and_get_normal(&ray, f32::MAX, false)
            .map(|(_, hit)| hit.time_of_impact)
    }

    /// The first triangle a ray from `origin` along `dir` meets.
    pub fn hit(&self, origin: Vec3, dir: Vec3) -> Option<u32> {
        let ray = Ray::new(to_parry(origin), to_parry(dir));
        CompositeShapeRef(&self.tree).cast_local_ray_and_get_normal(&ray, f32::MAX, false).map(|(t, _)| t)
    }

    /// The distance from `p` to the surface and the nearest surface point.
    pub fn closest(&self, p: Vec3) -> (f32, Vec3) {
        let (projection, _) = self.tree.project_local_point_and_get_location(to_parry(p), false);
        let q = from_parry(projection.point);
        ((p - q).length(), q)
    }

    pub fn distance(&self, p: Vec3) -> f32 {
        self.closest(p).0
    }
}

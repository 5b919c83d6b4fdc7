//! `vena-measure` owns what Vena measures on a surface: which point, triangle and normal lie under
//! a ray (picking, through obvhs's bounding volume hierarchy, shared by `vena pick` and the
//! viewer), the distance between two surface points along the surface (a shortest path through
//! points placed along every edge, within a fraction of a percent of the exact polyhedral
//! geodesic), plane sections with their area and diameters (the vessel's diameter at a point), and
//! angles, sections across a centreline at steps along it with the degree of a stenosis, and
//! the distance from one surface to another (with a rigid alignment first when the
//! two are not in one space). It depends on `vena-mesh` only; it knows nothing of cameras, GPUs or windows.

pub mod along;
pub mod compare;
mod error;
pub mod geodesic;
pub mod pick;
pub mod section;
mod surface;

pub use error::MeasureError;
pub use geodesic::{SurfacePath, SurfacePoint, surface_distance};
pub use pick::{Feature, Hit, Picker, Ray};
pub use section::{Section, diameter_section, section_at, thinnest_section};
pub use surface::Surface;

use glam::Vec3;

/// The angle at `b` between the rays to `a` and to `c`, in degrees; `None` when a ray has no length.
pub fn angle_degrees(a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (u, v) = ((a - b).try_normalize()?, (c - b).try_normalize()?);
    Some(u.dot(v).clamp(-1.0, 1.0).acos().to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_and_straight_angles() {
        let a = angle_degrees(Vec3::X, Vec3::ZERO, Vec3::Y).unwrap();
        assert!((a - 90.0).abs() < 1e-4, "{a}");
        let s = angle_degrees(Vec3::X, Vec3::ZERO, -Vec3::X * 3.0).unwrap();
        assert!((s - 180.0).abs() < 1e-3, "{s}");
        assert_eq!(angle_degrees(Vec3::ZERO, Vec3::ZERO, Vec3::Y), None);
    }
}

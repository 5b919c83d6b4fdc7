//! Projections: perspective (with the framing distance of SPEC §1.5) and orthographic, as
//! right-handed matrices with a [0, 1] depth range, as wgpu expects.

use glam::Mat4;
// wgpu's clip space is DirectX's: y up, depth 0..1.
use glam::camera::rh::proj::directx;

/// How the view is projected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Vertical field of view in radians.
    Perspective { fov_y: f32 },
    /// Half the view's height in model units.
    Orthographic { half_height: f32 },
}

impl Projection {
    /// The projection matrix for a view of `aspect` = width / height between `near` and `far`.
    pub fn matrix(&self, aspect: f32, near: f32, far: f32) -> Mat4 {
        let aspect = aspect.max(1e-6);
        match *self {
            Projection::Perspective { fov_y } => directx::perspective(fov_y, aspect, near, far),
            Projection::Orthographic { half_height } => {
                let h = half_height.max(f32::MIN_POSITIVE);
                let w = h * aspect;
                directx::orthographic(-w, w, -h, h, near, far)
            }
        }
    }

    pub fn is_orthographic(&self) -> bool {
        matches!(self, Projection::Orthographic { .. })
    }
}

/// Near and far planes that hold a sphere of `radius` around the origin seen from `distance`,
/// with a margin so that dollying and rotating never clip the model.
pub fn clip_planes(distance: f32, radius: f32) -> (f32, f32) {
    let radius = radius.max(f32::MIN_POSITIVE);
    let far = distance.abs() + 2.0 * radius;
    let near = (distance.abs() - 2.0 * radius).max(far * 1e-4).max(radius * 1e-3);
    (near, far)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn depth_range_is_zero_to_one() {
        for p in [Projection::Perspective { fov_y: 0.6 }, Projection::Orthographic { half_height: 2.0 }] {
            let m = p.matrix(1.5, 1.0, 10.0);
            let near = m.project_point3(Vec3::new(0.0, 0.0, -1.0));
            let far = m.project_point3(Vec3::new(0.0, 0.0, -10.0));
            assert!(near.z.abs() < 1e-5 && (far.z - 1.0).abs() < 1e-5, "{p:?}: {near} {far}");
        }
    }

    #[test]
    fn clip_planes_hold_the_sphere() {
        let (n, f) = clip_planes(10.0, 2.0);
        assert!(n <= 8.0 && f >= 12.0 && n > 0.0);
        let (n, _) = clip_planes(0.5, 2.0);
        assert!(n > 0.0, "the camera inside the sphere still has a positive near plane");
    }
}

//! The camera: a position and an orientation (a unit quaternion), in the model's centred frame.
//! It looks along its own −Z with +Y up. The view matrix is built from the inverse orientation and
//! the negated position (SPEC §4.2).

use glam::{Mat4, Quat, Vec3};

use crate::projection::{Projection, clip_planes};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub orientation: Quat,
    pub projection: Projection,
}

impl Camera {
    /// A camera at `distance` from `target` whose orientation is `orientation`.
    pub fn orbiting(target: Vec3, orientation: Quat, distance: f32, projection: Projection) -> Camera {
        Camera { position: target + orientation * Vec3::new(0.0, 0.0, distance), orientation, projection }
    }

    pub fn view_matrix(&self) -> Mat4 {
        Mat4::from_quat(self.orientation.inverse()) * Mat4::from_translation(-self.position)
    }

    /// The projection for a view of `aspect`, with clip planes that hold a model of `radius`
    /// around the origin.
    pub fn projection_matrix(&self, aspect: f32, radius: f32) -> Mat4 {
        let (near, far) = clip_planes(self.position.length(), radius);
        self.projection.matrix(aspect, near, far)
    }

    pub fn forward(&self) -> Vec3 {
        self.orientation * Vec3::NEG_Z
    }

    pub fn right(&self) -> Vec3 {
        self.orientation * Vec3::X
    }

    pub fn up(&self) -> Vec3 {
        self.orientation * Vec3::Y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_matrix_puts_the_target_in_front() {
        let cam = Camera::orbiting(Vec3::ZERO, Quat::IDENTITY, 5.0, Projection::Perspective { fov_y: 0.5 });
        assert_eq!(cam.position, Vec3::new(0.0, 0.0, 5.0));
        let p = cam.view_matrix().transform_point3(Vec3::ZERO);
        assert!((p - Vec3::new(0.0, 0.0, -5.0)).length() < 1e-6);
        let turned = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let cam = Camera::orbiting(Vec3::ZERO, turned, 5.0, Projection::Perspective { fov_y: 0.5 });
        assert!((cam.position - Vec3::new(5.0, 0.0, 0.0)).length() < 1e-5, "{}", cam.position);
        assert!((cam.view_matrix().transform_point3(Vec3::ZERO) - Vec3::new(0.0, 0.0, -5.0)).length() < 1e-5);
    }
}

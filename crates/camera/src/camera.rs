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

    /// The ray from the camera through a point of the view given in normalised device coordinates
    /// (x right, y up, both −1..1), for a view of `aspect` = width / height.
    pub fn ray_through(&self, ndc_x: f32, ndc_y: f32, aspect: f32) -> crate::Ray {
        match self.projection {
            Projection::Perspective { fov_y } => {
                let t = (fov_y * 0.5).tan();
                let local = Vec3::new(ndc_x * t * aspect, ndc_y * t, -1.0).normalize();
                crate::Ray { origin: self.position, direction: self.orientation * local }
            }
            Projection::Orthographic { half_height } => {
                let offset = self.orientation * Vec3::new(ndc_x * half_height * aspect, ndc_y * half_height, 0.0);
                crate::Ray { origin: self.position + offset, direction: self.forward() }
            }
        }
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
    fn rays_pass_through_the_pixels_they_name() {
        for projection in [Projection::Perspective { fov_y: 0.7 }, Projection::Orthographic { half_height: 3.0 }] {
            let cam = Camera::orbiting(Vec3::ZERO, Quat::from_rotation_y(0.5), 8.0, projection);
            let aspect = 1.6;
            let vp = cam.projection_matrix(aspect, 2.0) * cam.view_matrix();
            for (x, y) in [(0.0, 0.0), (0.5, -0.25), (-0.9, 0.8)] {
                let ray = cam.ray_through(x, y, aspect);
                let p = ray.origin + ray.direction * 7.0;
                let ndc = vp.project_point3(p);
                assert!((ndc.x - x).abs() < 1e-4 && (ndc.y - y).abs() < 1e-4, "{projection:?}: {ndc} for ({x}, {y})");
            }
        }
    }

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

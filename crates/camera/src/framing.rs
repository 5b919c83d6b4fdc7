//! Framing (SPEC §1.5): the model is centred at the origin and the camera placed at
//! d = r / tan(θ/2), where r is the radius of the sphere around the model's bounding box and θ the
//! smaller of the vertical and horizontal fields of view.

use glam::{Quat, Vec3};

use crate::{Camera, Projection};

/// Where the model and camera go so that the whole model is in view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// Translation that moves the model's bounding-box centre to the origin.
    pub model_offset: Vec3,
    /// Radius of the sphere around the bounding box.
    pub radius: f32,
    /// Camera distance from the origin.
    pub distance: f32,
}

impl Framing {
    /// Frames a box given by its corners for a perspective camera with vertical field of view
    /// `fov_y` (radians) and `aspect` = width / height.
    pub fn for_box(min: Vec3, max: Vec3, fov_y: f32, aspect: f32) -> Framing {
        let centre = (min + max) * 0.5;
        let radius = ((max - min).length() * 0.5).max(f32::MIN_POSITIVE);
        Framing { model_offset: -centre, radius, distance: fit_distance(radius, fov_y, aspect) }
    }

    /// The camera that frames the centred model from `orientation`. An orthographic camera shows the
    /// same sphere: half its height is the radius over the smaller of 1 and the aspect ratio.
    pub fn camera(&self, orientation: Quat, orthographic: bool, fov_y: f32, aspect: f32) -> Camera {
        let projection = if orthographic {
            Projection::Orthographic { half_height: self.radius / aspect.clamp(1e-6, 1.0) }
        } else {
            Projection::Perspective { fov_y }
        };
        Camera::orbiting(Vec3::ZERO, orientation, self.distance, projection)
    }
}

/// The horizontal field of view that goes with a vertical one at this aspect ratio.
pub fn horizontal_fov(fov_y: f32, aspect: f32) -> f32 {
    2.0 * ((fov_y * 0.5).tan() * aspect).atan()
}

/// d = r / tan(θ/2), θ = min(vertical, horizontal field of view).
pub fn fit_distance(radius: f32, fov_y: f32, aspect: f32) -> f32 {
    let theta = fov_y.min(horizontal_fov(fov_y, aspect.max(1e-6)));
    radius / (theta * 0.5).tan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_view_uses_the_vertical_fov() {
        let d = fit_distance(1.0, 90f32.to_radians(), 1.0);
        assert!((d - 1.0).abs() < 1e-5, "tan(45°) = 1, so d = r: {d}");
    }

    #[test]
    fn wide_view_uses_the_vertical_fov_and_tall_view_the_horizontal() {
        let fov = 60f32.to_radians();
        let wide = fit_distance(2.0, fov, 16.0 / 9.0);
        assert!((wide - 2.0 / (30f32.to_radians()).tan()).abs() < 1e-4);
        let tall = fit_distance(2.0, fov, 0.5);
        let h = horizontal_fov(fov, 0.5);
        assert!(h < fov);
        assert!((tall - 2.0 / (h * 0.5).tan()).abs() < 1e-4);
        assert!(tall > wide, "a narrower view needs the camera further away");
    }

    #[test]
    fn framing_centres_the_box() {
        let f = Framing::for_box(Vec3::new(10.0, 20.0, 30.0), Vec3::new(12.0, 24.0, 34.0), 1.0, 1.0);
        assert_eq!(f.model_offset, Vec3::new(-11.0, -22.0, -32.0));
        assert!((f.radius - 3.0).abs() < 1e-6, "half of the box diagonal (2, 4, 4) is 3");
        assert!((f.distance - 3.0 / 0.5f32.tan()).abs() < 1e-4);
    }
}

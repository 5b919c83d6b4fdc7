//! The arcball (SPEC §4.1): a ray from the camera through the cursor meets a virtual sphere around
//! the model; while the button is held the sphere turns so that the grabbed point follows the cursor.

use glam::{Quat, Vec3};

/// A ray in the model's centred frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
}

/// Where the ray meets the sphere of `radius` around the origin, nearest the camera. A ray that
/// misses takes the sphere point closest to it (on the silhouette), so dragging past the edge of the
/// sphere keeps turning smoothly.
pub fn sphere_point(ray: &Ray, radius: f32) -> Vec3 {
    let d = ray.direction.normalize_or(Vec3::NEG_Z);
    let o = ray.origin;
    let b = o.dot(d);
    let c = o.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc >= 0.0 {
        let t = -b - disc.sqrt();
        if t >= 0.0 {
            return o + d * t;
        }
    }
    // Closest point of the ray to the centre, pushed out to the sphere.
    let closest = o - d * b;
    closest.normalize_or(-d) * radius
}

/// An arcball drag in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arcball {
    grabbed: Vec3,
    start: Quat,
    radius: f32,
}

impl Arcball {
    /// Starts a drag: `ray` through the cursor, the model's `orientation` now, the sphere's `radius`.
    pub fn grab(ray: &Ray, orientation: Quat, radius: f32) -> Arcball {
        Arcball { grabbed: sphere_point(ray, radius), start: orientation, radius }
    }

    /// The model orientation that puts the grabbed point under the cursor's new `ray`.
    pub fn drag(&self, ray: &Ray) -> Quat {
        let now = sphere_point(ray, self.radius);
        let from = self.grabbed.normalize_or(Vec3::Z);
        let to = now.normalize_or(Vec3::Z);
        (Quat::from_rotation_arc(from, to) * self.start).normalize()
    }

    /// The grabbed point, as it was on the sphere when the drag began.
    pub fn grabbed(&self) -> Vec3 {
        self.grabbed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grabbed_point_follows_the_cursor() {
        let radius = 2.0;
        let camera = Vec3::new(0.0, 0.0, 10.0);
        let ray_to = |target: Vec3| Ray { origin: camera, direction: (target - camera).normalize() };
        let start = Quat::from_rotation_y(0.3);
        let ball = Arcball::grab(&ray_to(Vec3::new(0.5, 0.4, 0.0)), start, radius);
        let grabbed_in_model = start.inverse() * ball.grabbed();
        for target in [Vec3::new(-0.7, 0.2, 0.0), Vec3::new(1.2, -1.1, 0.0), Vec3::new(0.0, 1.5, 0.0)] {
            let ray = ray_to(target);
            let q = ball.drag(&ray);
            let moved = q * grabbed_in_model;
            let under_cursor = sphere_point(&ray, radius);
            assert!((moved - under_cursor).length() < 1e-4, "{moved} vs {under_cursor}");
            assert!((q.length() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn missing_the_sphere_lands_on_its_silhouette() {
        let ray = Ray { origin: Vec3::new(5.0, 0.0, 10.0), direction: Vec3::NEG_Z };
        let p = sphere_point(&ray, 1.0);
        assert!((p.length() - 1.0).abs() < 1e-6);
        assert!((p - Vec3::X).length() < 1e-6, "{p}");
    }
}

//! Where the model and the camera are, and how input moves them: the arcball turns the model about
//! its centre; the free camera, wheel and pan move the camera. Pure state, no GPU, no UI.

use glam::{Mat4, Quat, Vec2, Vec3};
use vena_camera::{Arcball, Camera, FlyInput, FrameCamera, Framing, Projection, StandardView, fly};
use vena_mesh::Bounds;

#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Translation that centres the model (SPEC §1.5).
    pub model_offset: Vec3,
    /// The model's turn about its centre (the arcball's quaternion).
    pub model_rotation: Quat,
    /// Radius of the sphere around the model's bounding box.
    pub radius: f32,
    pub camera: Camera,
    pub fov_y: f32,
    pub orthographic: bool,
    arcball: Option<Arcball>,
}

impl Scene {
    /// The model framed from the front, as it opens.
    pub fn new(bounds: &Bounds, fov_y: f32, aspect: f32, orthographic: bool) -> Scene {
        let (min, max) =
            if bounds.is_empty() { (Vec3::splat(-1.0), Vec3::splat(1.0)) } else { (bounds.min, bounds.max) };
        let framing = Framing::for_box(min, max, fov_y, aspect);
        let mut scene = Scene {
            model_offset: framing.model_offset,
            model_rotation: Quat::IDENTITY,
            radius: framing.radius,
            camera: framing.camera(StandardView::Front.orientation(), false, fov_y, aspect),
            fov_y,
            orthographic,
            arcball: None,
        };
        scene.update_projection();
        scene
    }

    /// Home: the camera back at the framing distance, looking at the centre from where it looks now.
    pub fn fit(&mut self, aspect: f32) {
        let distance = vena_camera::fit_distance(self.radius, self.fov_y, aspect);
        self.camera.position = self.camera.orientation * Vec3::new(0.0, 0.0, distance);
        self.update_projection();
    }

    /// A standard view of the unturned model, framed.
    pub fn standard_view(&mut self, view: StandardView, aspect: f32) {
        self.model_rotation = Quat::IDENTITY;
        self.camera.orientation = view.orientation();
        self.fit(aspect);
    }

    /// The camera, turned as it is, looking at `point` (model coordinates) from `distance` (at
    /// least a hundredth of the model, as the wheel allows).
    pub fn look_at(&mut self, point: Vec3, distance: f32) {
        let at = self.model_matrix().transform_point3(point);
        self.camera.position = at - self.camera.forward() * distance.max(self.radius * 0.01);
        self.update_projection();
    }

    /// The camera on the line through `point` along `direction` (model coordinates), `distance`
    /// before it, looking along that direction; its up turned as little as it can be (a section
    /// seen face on, the vessel going away from the eye).
    pub fn look_along(&mut self, point: Vec3, direction: Vec3, distance: f32) {
        let Some(forward) = (self.model_rotation * direction).try_normalize() else {
            return self.look_at(point, distance);
        };
        let up = self.camera.up();
        let up = (up - forward * up.dot(forward))
            .try_normalize()
            .or_else(|| {
                let right = self.camera.right();
                (right - forward * right.dot(forward)).try_normalize().map(|r| r.cross(forward))
            })
            .unwrap_or_else(|| forward.any_orthonormal_vector());
        let right = forward.cross(up);
        self.camera.orientation = Quat::from_mat3(&glam::Mat3::from_cols(right, up, -forward)).normalize();
        self.look_at(point, distance);
    }

    pub fn set_orthographic(&mut self, on: bool) {
        self.orthographic = on;
        self.update_projection();
    }

    /// The orthographic view shows what the perspective one shows at the model's centre.
    fn update_projection(&mut self) {
        self.camera.projection = if self.orthographic {
            let depth = (-self.camera.position).dot(self.camera.forward()).max(self.radius * 1e-3);
            Projection::Orthographic { half_height: depth * (self.fov_y * 0.5).tan() }
        } else {
            Projection::Perspective { fov_y: self.fov_y }
        };
    }

    pub fn model_matrix(&self) -> Mat4 {
        Mat4::from_quat(self.model_rotation) * Mat4::from_translation(self.model_offset)
    }

    pub fn frame(&self, aspect: f32) -> FrameCamera {
        FrameCamera {
            view: self.camera.view_matrix(),
            projection: self.camera.projection_matrix(aspect, self.radius),
            orthographic: self.orthographic,
        }
    }

    /// Starts an arcball drag at a point of the view in normalised device coordinates.
    pub fn begin_rotate(&mut self, ndc: Vec2, aspect: f32) {
        let ray = self.camera.ray_through(ndc.x, ndc.y, aspect);
        self.arcball = Some(Arcball::grab(&ray, self.model_rotation, self.radius));
    }

    pub fn rotate_to(&mut self, ndc: Vec2, aspect: f32) {
        if let Some(ball) = &self.arcball {
            let ray = self.camera.ray_through(ndc.x, ndc.y, aspect);
            self.model_rotation = ball.drag(&ray);
        }
    }

    pub fn end_rotate(&mut self) {
        self.arcball = None;
    }

    pub fn is_rotating(&self) -> bool {
        self.arcball.is_some()
    }

    /// Where a view point's ray meets the plane through the model centre facing the camera.
    fn point_on_centre_plane(&self, ndc: Vec2, aspect: f32) -> Vec3 {
        let ray = self.camera.ray_through(ndc.x, ndc.y, aspect);
        let forward = self.camera.forward();
        let along = ray.direction.dot(forward).max(1e-6);
        let t = ((-ray.origin).dot(forward) / along).max(self.radius * 0.05);
        ray.origin + ray.direction * t
    }

    /// Moves towards (positive `steps`) or away from the point under the cursor; that point stays
    /// under the cursor.
    pub fn dolly(&mut self, ndc: Vec2, aspect: f32, steps: f32) {
        let target = self.point_on_centre_plane(ndc, aspect);
        let factor = 0.85f32.powf(steps.clamp(-20.0, 20.0));
        let next = target + (self.camera.position - target) * factor;
        // Never closer to the target than a hundredth of the model.
        if (next - target).length() > self.radius * 0.01 {
            self.camera.position = next;
        }
        self.update_projection();
    }

    /// Pans by a drag of `delta` in normalised device coordinates: the point at the model's centre
    /// depth follows the cursor.
    pub fn pan(&mut self, from: Vec2, to: Vec2, aspect: f32) {
        let a = self.point_on_centre_plane(from, aspect);
        let b = self.point_on_centre_plane(to, aspect);
        self.camera.position -= b - a;
    }

    /// Turns the camera by a drag (right button): `delta` in normalised device coordinates.
    pub fn look(&mut self, delta: Vec2) {
        fly::turn_right(&mut self.camera, delta.x * self.fov_y * 0.5);
        fly::pitch_up(&mut self.camera, delta.y * self.fov_y * 0.5);
    }

    /// Flies the camera for `dt` seconds; `speed` is in model radii per second.
    pub fn fly(&mut self, input: &FlyInput, dt: f32, speed: f32) {
        fly::step(&mut self.camera, input, dt, speed * self.radius, 60f32.to_radians());
        self.update_projection();
    }

    /// Where a model point (file coordinates) lands in the view, in normalised device coordinates.
    pub fn project(&self, point: Vec3, aspect: f32) -> Vec3 {
        let f = self.frame(aspect);
        (f.projection * f.view * self.model_matrix()).project_point3(point)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let b = Bounds { min: Vec3::new(10.0, 20.0, 30.0), max: Vec3::new(14.0, 26.0, 32.0) };
        Scene::new(&b, 30f32.to_radians(), 1.5, false)
    }

    #[test]
    fn opens_framed_with_the_centre_in_the_middle() {
        let s = scene();
        let c = s.project(Vec3::new(12.0, 23.0, 31.0), 1.5);
        assert!(c.x.abs() < 1e-5 && c.y.abs() < 1e-5, "{c}");
    }

    #[test]
    fn arcball_keeps_the_centre_and_turns_the_model() {
        let mut s = scene();
        s.begin_rotate(Vec2::new(0.1, 0.1), 1.5);
        s.rotate_to(Vec2::new(0.4, -0.2), 1.5);
        s.end_rotate();
        assert!(s.model_rotation.angle_between(Quat::IDENTITY) > 0.1);
        let c = s.project(Vec3::new(12.0, 23.0, 31.0), 1.5);
        assert!(c.x.abs() < 1e-5 && c.y.abs() < 1e-5, "the centre stays put: {c}");
    }

    #[test]
    fn look_along_puts_the_point_ahead_on_the_line_and_keeps_up_up() {
        let mut s = scene();
        s.model_rotation = Quat::from_rotation_y(0.4);
        let (point, direction) = (Vec3::new(11.0, 21.0, 31.0), Vec3::new(1.0, 0.2, -0.5).normalize());
        s.look_along(point, direction, 3.0);
        let forward = s.model_rotation * direction;
        assert!(s.camera.forward().dot(forward) > 0.9999, "{} along {forward}", s.camera.forward());
        let at = s.model_matrix().transform_point3(point);
        assert!((s.camera.position + forward * 3.0 - at).length() < 1e-4);
        assert!(s.camera.up().dot(Vec3::Y) > 0.9, "up stays up: {}", s.camera.up());
        let c = s.project(point, 1.5);
        assert!(c.x.abs() < 1e-4 && c.y.abs() < 1e-4, "the point is in the middle: {c}");
        // Straight up or down, the up is made from the right.
        s.look_along(point, s.model_rotation.inverse() * Vec3::Y, 3.0);
        assert!(s.camera.forward().dot(Vec3::Y) > 0.9999 && s.camera.up().is_finite());
    }

    #[test]
    fn dolly_keeps_the_point_under_the_cursor() {
        let mut s = scene();
        let cursor = Vec2::new(0.3, -0.2);
        let target = s.point_on_centre_plane(cursor, 1.5);
        let before = (s.camera.position - target).length();
        s.dolly(cursor, 1.5, 2.0);
        let after = (s.camera.position - target).length();
        assert!(after < before * 0.8);
        let p = s.frame(1.5);
        let ndc = (p.projection * p.view).project_point3(target);
        assert!((ndc.x - cursor.x).abs() < 1e-4 && (ndc.y - cursor.y).abs() < 1e-4, "{ndc}");
    }

    #[test]
    fn orthographic_shows_the_same_size() {
        let mut s = scene();
        let corner = Vec3::new(14.0, 26.0, 31.0);
        let a = s.project(corner, 1.5);
        s.set_orthographic(true);
        let b = s.project(corner, 1.5);
        assert!((a.x - b.x).abs() < 0.05 && (a.y - b.y).abs() < 0.05, "{a} vs {b}");
    }
}

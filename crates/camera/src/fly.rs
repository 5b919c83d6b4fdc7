//! The free camera (SPEC §4.2): moves and turns in the camera's own frame. Turning multiplies the
//! orientation on the right by the turn; a move is rotated by the orientation before it is added to
//! the position; the view comes from the inverse orientation and the negated position
//! ([`crate::Camera::view_matrix`]).

use glam::{Quat, Vec3};

use crate::Camera;

/// How the camera should move, each axis in −1..1, in the camera's own frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlyInput {
    /// x right, y up, z forward.
    pub translate: Vec3,
    /// x yaw right, y pitch up, z roll right (clockwise on screen).
    pub rotate: Vec3,
}

impl FlyInput {
    pub fn is_idle(&self) -> bool {
        self.translate == Vec3::ZERO && self.rotate == Vec3::ZERO
    }
}

/// Turns the camera by `angle` radians to the right: `orientation * rotation`, in its own frame.
pub fn turn_right(camera: &mut Camera, angle: f32) {
    camera.orientation = (camera.orientation * Quat::from_rotation_y(-angle)).normalize();
}

/// Pitches the camera up by `angle` radians, in its own frame.
pub fn pitch_up(camera: &mut Camera, angle: f32) {
    camera.orientation = (camera.orientation * Quat::from_rotation_x(angle)).normalize();
}

/// Rolls the camera clockwise (as the viewer sees it) by `angle` radians.
pub fn roll_right(camera: &mut Camera, angle: f32) {
    camera.orientation = (camera.orientation * Quat::from_rotation_z(-angle)).normalize();
}

/// Moves the camera by `local` (x right, y up, z forward), rotated into the world by its orientation.
pub fn move_local(camera: &mut Camera, local: Vec3) {
    camera.position += camera.orientation * Vec3::new(local.x, local.y, -local.z);
}

/// Advances the camera by `dt` seconds of `input`: `speed` model units per second, `turn_rate` radians
/// per second at full deflection. Independent of the frame rate.
pub fn step(camera: &mut Camera, input: &FlyInput, dt: f32, speed: f32, turn_rate: f32) {
    if input.rotate.x != 0.0 {
        turn_right(camera, input.rotate.x * turn_rate * dt);
    }
    if input.rotate.y != 0.0 {
        pitch_up(camera, input.rotate.y * turn_rate * dt);
    }
    if input.rotate.z != 0.0 {
        roll_right(camera, input.rotate.z * turn_rate * dt);
    }
    if input.translate != Vec3::ZERO {
        move_local(camera, input.translate * speed * dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Projection;

    fn camera() -> Camera {
        Camera {
            position: Vec3::new(1.0, 2.0, 3.0),
            orientation: Quat::from_rotation_x(0.4) * Quat::from_rotation_y(1.1),
            projection: Projection::Perspective { fov_y: 0.5 },
        }
    }

    #[test]
    fn turning_right_multiplies_on_the_right() {
        let mut c = camera();
        let before = c.orientation;
        turn_right(&mut c, 30f32.to_radians());
        let expected = before * Quat::from_axis_angle(Vec3::Y, -30f32.to_radians());
        assert!(c.orientation.abs_diff_eq(expected, 1e-6), "{} vs {expected}", c.orientation);
        // In the camera's own frame the new forward is 30° to the right of the old one.
        let old_forward = before * Vec3::NEG_Z;
        let old_right = before * Vec3::X;
        let new_forward = c.forward();
        assert!((new_forward.angle_between(old_forward) - 30f32.to_radians()).abs() < 1e-5);
        assert!(new_forward.dot(old_right) > 0.0, "turned towards the right");
    }

    #[test]
    fn moves_are_in_the_camera_frame() {
        let mut c = camera();
        let (start, forward, right, up) = (c.position, c.forward(), c.right(), c.up());
        move_local(&mut c, Vec3::new(0.0, 0.0, 2.0));
        assert!((c.position - (start + 2.0 * forward)).length() < 1e-5);
        move_local(&mut c, Vec3::new(1.0, -3.0, 0.0));
        assert!((c.position - (start + 2.0 * forward + right - 3.0 * up)).length() < 1e-5);
    }

    #[test]
    fn unit_quaternions_stay_unit_over_a_hundred_thousand_steps() {
        let mut c = camera();
        let input = FlyInput { translate: Vec3::new(0.3, -0.2, 1.0), rotate: Vec3::new(0.7, -0.4, 0.9) };
        for _ in 0..100_000 {
            step(&mut c, &input, 1.0 / 60.0, 1.0, 1.3);
        }
        assert!((c.orientation.length() - 1.0).abs() < 1e-5, "{}", c.orientation.length());
        assert!(c.position.is_finite());
    }

    #[test]
    fn motion_does_not_depend_on_the_frame_rate() {
        let input = FlyInput { translate: Vec3::new(0.0, 0.0, 1.0), rotate: Vec3::ZERO };
        let (mut a, mut b) = (camera(), camera());
        for _ in 0..30 {
            step(&mut a, &input, 1.0 / 30.0, 2.0, 1.0);
        }
        for _ in 0..144 {
            step(&mut b, &input, 1.0 / 144.0, 2.0, 1.0);
        }
        assert!((a.position - b.position).length() < 1e-4);
    }
}

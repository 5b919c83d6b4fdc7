//! The stereo rig (SPEC §5): two eyes displaced along the camera's right axis, each with an
//! off-axis (asymmetric) frustum so that both views meet at the convergence distance: what lies
//! there has no parallax and appears in the screen's plane; nearer things stand out of it. The eyes
//! keep their parallel view directions, so no vertical parallax appears (toe-in would add it).
//!
//! A negative eye separation puts the left eye on the right: the eyes swap, which is how a viewer
//! that does not know which screen rows each eye sees lets the user fix it.
//!
//! An orthographic view has no perspective to shift: its eyes instead turn about the convergence
//! point by the angle the separation subtends there, which gives the same parallax at that depth.

use glam::{Mat4, Quat, Vec3, Vec4};

use crate::{Camera, Projection};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Eye {
    Left,
    Right,
}

impl Eye {
    pub const BOTH: [Eye; 2] = [Eye::Left, Eye::Right];

    /// Which way along the camera's right axis the eye sits.
    pub fn sign(self) -> f32 {
        match self {
            Eye::Left => -1.0,
            Eye::Right => 1.0,
        }
    }
}

/// The camera matrices for one picture (one eye, in stereo), as the renderer takes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameCamera {
    pub view: Mat4,
    pub projection: Mat4,
    pub orthographic: bool,
}

/// Where a stereo rig's eyes go, in model units; `None` lets [`StereoRig::for_camera`] derive
/// them from the model. Kept with the picture's stereo options, used only here.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct RigParams {
    /// Distance between the eyes; negative swaps them.
    pub eye_separation: Option<f32>,
    /// Distance of the zero-parallax plane from the camera.
    pub convergence: Option<f32>,
}

/// How far apart the eyes are and where their views meet, in model units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StereoRig {
    /// Distance between the eyes; negative swaps them.
    pub eye_separation: f32,
    /// Distance in front of the camera at which the two views coincide (zero parallax).
    pub convergence: f32,
}

impl StereoRig {
    /// The default separation as a fraction of the convergence distance: the stereographers' rule
    /// of about 1/30, comfortable on desktop 3D monitors.
    pub const SEPARATION_PER_CONVERGENCE: f32 = 1.0 / 30.0;

    /// The default convergence distance for `camera`: the depth of the model's centre (the origin
    /// of the centred frame), so that the model straddles the screen plane. Never closer than a
    /// twentieth of the model's `radius`, so a camera inside or past the model still converges.
    pub fn default_convergence(camera: &Camera, radius: f32) -> f32 {
        (-camera.position).dot(camera.forward()).max(radius * 0.05).max(f32::MIN_POSITIVE)
    }

    /// A rig for `camera`; `None` takes the defaults (convergence on the model's centre, separation
    /// a thirtieth of the convergence distance).
    pub fn for_camera(camera: &Camera, radius: f32, separation: Option<f32>, convergence: Option<f32>) -> StereoRig {
        let convergence = convergence
            .filter(|c| c.is_finite() && *c > 0.0)
            .unwrap_or_else(|| Self::default_convergence(camera, radius));
        let eye_separation =
            separation.filter(|s| s.is_finite()).unwrap_or(convergence * Self::SEPARATION_PER_CONVERGENCE);
        StereoRig { eye_separation, convergence }
    }

    /// The left and right eye's cameras for `camera` with a rig of `separation` and
    /// `convergence` (`None`: the defaults; a separation of zero gives mono, the camera twice):
    /// the one place the command line, the viewer and the tests turn a camera into eyes.
    pub fn eye_frames(
        camera: &Camera,
        radius: f32,
        separation: Option<f32>,
        convergence: Option<f32>,
        aspect: f32,
    ) -> [FrameCamera; 2] {
        let rig = StereoRig::for_camera(camera, radius, separation, convergence);
        let orthographic = camera.projection.is_orthographic();
        rig.eye_matrices(camera, aspect, radius).map(|(view, projection)| FrameCamera {
            view,
            projection,
            orthographic,
        })
    }

    /// The view and projection matrices of the left and the right eye.
    pub fn eye_matrices(&self, camera: &Camera, aspect: f32, radius: f32) -> [(Mat4, Mat4); 2] {
        Eye::BOTH.map(|eye| (self.view(camera, eye), self.projection(camera, eye, aspect, radius)))
    }

    /// The eye's displacement along the camera's right axis.
    pub fn offset(&self, eye: Eye) -> f32 {
        eye.sign() * self.eye_separation * 0.5
    }

    /// The view matrix of one eye of `camera`.
    pub fn view(&self, camera: &Camera, eye: Eye) -> Mat4 {
        let offset = self.offset(eye);
        match camera.projection {
            // In the camera's own frame the right axis is +x: shift the world the other way.
            Projection::Perspective { .. } => {
                Mat4::from_translation(Vec3::new(-offset, 0.0, 0.0)) * camera.view_matrix()
            }
            Projection::Orthographic { .. } => {
                let pivot = camera.position + camera.forward() * self.convergence;
                let turn = Quat::from_axis_angle(camera.up(), (offset / self.convergence).atan());
                let eye_camera = Camera {
                    position: pivot + turn * (camera.position - pivot),
                    orientation: (turn * camera.orientation).normalize(),
                    projection: camera.projection,
                };
                eye_camera.view_matrix()
            }
        }
    }

    /// The projection of one eye: `camera`'s own (`radius` sets its clip planes, as for the mono
    /// view, so both eyes share a depth range), with the frustum slid sideways so that the
    /// convergence plane lines up in both eyes.
    pub fn projection(&self, camera: &Camera, eye: Eye, aspect: f32, radius: f32) -> Mat4 {
        let projection = camera.projection_matrix(aspect, radius);
        match camera.projection {
            Projection::Perspective { .. } => {
                // x_clip += k·w_clip: at depth c the eye's offset o maps to x_ndc = p00·(−o)/c, so
                // k = p00·o/c brings it back to the centre.
                let k = projection.x_axis.x * self.offset(eye) / self.convergence;
                let shear = Mat4::from_cols(Vec4::X, Vec4::Y, Vec4::Z, Vec4::new(k, 0.0, 0.0, 1.0));
                shear * projection
            }
            Projection::Orthographic { .. } => projection,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(projection: Projection) -> Camera {
        Camera::orbiting(Vec3::ZERO, Quat::from_rotation_y(0.4) * Quat::from_rotation_x(-0.3), 10.0, projection)
    }

    fn project(rig: &StereoRig, cam: &Camera, eye: Eye, p: Vec3) -> Vec3 {
        (rig.projection(cam, eye, 1.5, 3.0) * rig.view(cam, eye)).project_point3(p)
    }

    #[test]
    fn the_eyes_meet_at_the_convergence_distance_and_parallax_flips_across_it() {
        for projection in [Projection::Perspective { fov_y: 0.6 }, Projection::Orthographic { half_height: 3.0 }] {
            let cam = camera(projection);
            let rig = StereoRig { eye_separation: 0.4, convergence: 9.0 };
            let at = |depth: f32, side: Vec3| cam.position + cam.forward() * depth + side;
            // Off the axis too: every point of the perspective convergence plane lines up.
            let sides = if projection.is_orthographic() {
                vec![Vec3::ZERO, cam.up() * 1.5]
            } else {
                vec![Vec3::ZERO, cam.right() * 1.2 + cam.up() * -0.7]
            };
            for side in sides {
                let (l, r) =
                    (project(&rig, &cam, Eye::Left, at(9.0, side)), project(&rig, &cam, Eye::Right, at(9.0, side)));
                assert!((l - r).truncate().length() < 1e-5, "{projection:?}: {l} vs {r}");
                assert!((l.y - r.y).abs() < 1e-5, "no vertical parallax");
            }
            let parallax = |depth: f32| {
                project(&rig, &cam, Eye::Right, at(depth, Vec3::ZERO)).x
                    - project(&rig, &cam, Eye::Left, at(depth, Vec3::ZERO)).x
            };
            // Nearer than the convergence plane: crossed (negative) parallax; farther: positive.
            assert!(parallax(7.5) < -1e-3, "{projection:?}: {}", parallax(7.5));
            assert!(parallax(11.0) > 1e-3, "{projection:?}: {}", parallax(11.0));
        }
    }

    #[test]
    fn a_negative_separation_swaps_the_eyes_exactly() {
        for projection in [Projection::Perspective { fov_y: 0.6 }, Projection::Orthographic { half_height: 3.0 }] {
            let cam = camera(projection);
            let rig = StereoRig { eye_separation: 0.3, convergence: 8.0 };
            let swapped = StereoRig { eye_separation: -0.3, ..rig };
            for (a, b) in [(Eye::Left, Eye::Right), (Eye::Right, Eye::Left)] {
                assert_eq!(rig.view(&cam, a), swapped.view(&cam, b));
                assert_eq!(rig.projection(&cam, a, 1.2, 2.0), swapped.projection(&cam, b, 1.2, 2.0));
            }
        }
    }

    #[test]
    fn zero_separation_is_the_mono_camera() {
        let cam = camera(Projection::Perspective { fov_y: 0.6 });
        let rig = StereoRig { eye_separation: 0.0, convergence: 8.0 };
        for eye in Eye::BOTH {
            assert!(rig.view(&cam, eye).abs_diff_eq(cam.view_matrix(), 1e-6));
            assert!(rig.projection(&cam, eye, 1.3, 2.0).abs_diff_eq(cam.projection_matrix(1.3, 2.0), 1e-6));
        }
    }

    #[test]
    fn the_eyes_sit_on_the_right_axis_and_the_left_eye_on_the_left() {
        let cam = camera(Projection::Perspective { fov_y: 0.6 });
        let rig = StereoRig { eye_separation: 0.5, convergence: 10.0 };
        let position = |eye| rig.view(&cam, eye).inverse().transform_point3(Vec3::ZERO);
        let (l, r) = (position(Eye::Left), position(Eye::Right));
        assert!(((r - l) - cam.right() * 0.5).length() < 1e-5, "{l} {r}");
        assert!(((l + r) * 0.5 - cam.position).length() < 1e-5);
    }

    #[test]
    fn defaults_converge_on_the_model_centre() {
        let cam = camera(Projection::Perspective { fov_y: 0.6 });
        let rig = StereoRig::for_camera(&cam, 3.0, None, None);
        assert!((rig.convergence - 10.0).abs() < 1e-4, "{}", rig.convergence);
        assert!((rig.eye_separation - 10.0 / 30.0).abs() < 1e-5);
        let chosen = StereoRig::for_camera(&cam, 3.0, Some(-0.2), Some(6.0));
        assert_eq!(chosen, StereoRig { eye_separation: -0.2, convergence: 6.0 });
        // Looking away from the model: still a positive convergence distance.
        let away = Camera { orientation: cam.orientation * Quat::from_rotation_y(std::f32::consts::PI), ..cam };
        assert!(StereoRig::default_convergence(&away, 3.0) > 0.0);
    }
}

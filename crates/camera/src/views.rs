//! Standard views and azimuth / elevation / roll about the model centre. A view is a camera
//! orientation; the camera orbits the (centred) model at the framing distance.

use glam::{Quat, Vec3};

/// The usual named views. Front looks at the model's +Z side with +Y up, as most mesh tools do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StandardView {
    #[default]
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
    /// From the front-right-top corner.
    Iso,
}

impl StandardView {
    pub const ALL: [StandardView; 7] = [
        StandardView::Front,
        StandardView::Back,
        StandardView::Left,
        StandardView::Right,
        StandardView::Top,
        StandardView::Bottom,
        StandardView::Iso,
    ];

    pub fn name(self) -> &'static str {
        match self {
            StandardView::Front => "front",
            StandardView::Back => "back",
            StandardView::Left => "left",
            StandardView::Right => "right",
            StandardView::Top => "top",
            StandardView::Bottom => "bottom",
            StandardView::Iso => "iso",
        }
    }

    pub fn from_name(name: &str) -> Option<StandardView> {
        Self::ALL.into_iter().find(|v| v.name().eq_ignore_ascii_case(name))
    }

    /// The camera orientation: the camera sits on the side the view is named after, looking at the centre.
    pub fn orientation(self) -> Quat {
        use std::f32::consts::{FRAC_PI_2, PI};
        match self {
            StandardView::Front => Quat::IDENTITY,
            StandardView::Back => Quat::from_rotation_y(PI),
            StandardView::Left => Quat::from_rotation_y(-FRAC_PI_2),
            StandardView::Right => Quat::from_rotation_y(FRAC_PI_2),
            StandardView::Top => Quat::from_rotation_x(-FRAC_PI_2),
            StandardView::Bottom => Quat::from_rotation_x(FRAC_PI_2),
            StandardView::Iso => {
                Quat::from_rotation_y(FRAC_PI_2 / 2.0) * Quat::from_rotation_x(-(1.0f32 / 3f32.sqrt()).asin())
            }
        }
    }
}

/// A standard view turned by azimuth (about the view's up axis), then elevation (about its right
/// axis), then roll (about the line of sight); angles in degrees, positive azimuth moves the camera
/// to the right around the model, positive elevation moves it up.
pub fn orbit(view: StandardView, azimuth: f32, elevation: f32, roll: f32) -> Quat {
    let base = view.orientation();
    let up = base * Vec3::Y;
    let turned = Quat::from_axis_angle(up, azimuth.to_radians()) * base;
    let right = turned * Vec3::X;
    let raised = Quat::from_axis_angle(right, -elevation.to_radians()) * turned;
    (raised * Quat::from_rotation_z(-roll.to_radians())).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera_side(q: Quat) -> Vec3 {
        q * Vec3::Z
    }

    #[test]
    fn standard_views_look_from_their_side() {
        let near = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
        assert!(near(camera_side(StandardView::Front.orientation()), Vec3::Z));
        assert!(near(camera_side(StandardView::Back.orientation()), -Vec3::Z));
        assert!(near(camera_side(StandardView::Left.orientation()), -Vec3::X));
        assert!(near(camera_side(StandardView::Right.orientation()), Vec3::X));
        assert!(near(camera_side(StandardView::Top.orientation()), Vec3::Y));
        assert!(near(camera_side(StandardView::Bottom.orientation()), -Vec3::Y));
        let iso = camera_side(StandardView::Iso.orientation());
        assert!(near(iso, Vec3::ONE.normalize()), "{iso}");
        // Top view: the model's front is at the bottom of the screen.
        assert!(near(StandardView::Top.orientation() * Vec3::Y, -Vec3::Z));
    }

    #[test]
    fn azimuth_and_elevation_move_the_camera() {
        let q = orbit(StandardView::Front, 90.0, 0.0, 0.0);
        assert!((camera_side(q) - Vec3::X).length() < 1e-5, "azimuth +90° from the front is the right side");
        let q = orbit(StandardView::Front, 0.0, 90.0, 0.0);
        assert!((camera_side(q) - Vec3::Y).length() < 1e-5, "elevation +90° looks from the top");
        let q = orbit(StandardView::Front, 0.0, 0.0, 90.0);
        assert!((camera_side(q) - Vec3::Z).length() < 1e-5, "roll keeps the camera where it is");
        assert!(((q * Vec3::Y) - Vec3::X).length() < 1e-5, "roll +90° turns the picture clockwise");
        for view in StandardView::ALL {
            assert_eq!(StandardView::from_name(view.name()), Some(view));
        }
    }
}

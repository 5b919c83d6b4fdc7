//! The on-screen HUD (SPEC §4.3): two translucent ellipse pads over the view, one to move and one to
//! turn the camera. The circle at a pad's centre drives the two screen axes in proportion to the
//! offset from the centre; the rest of the ellipse — its two ends, told apart from the outside with
//! the focal-distance test — are two buttons for the third axis. While a pad is held, an arrow blended
//! over the view shows the direction and magnitude.

use egui::{Color32, Pos2, Rect, Shape, Stroke, Vec2, epaint::PathShape};
use vena_camera::FlyInput;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadKind {
    /// Circle: move right/left and up/down; ends (top, bottom): forward and back.
    Move,
    /// Circle: yaw and pitch; ends (left, right): roll.
    Turn,
}

/// One pad: an ellipse with a circle at its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pad {
    pub kind: PadKind,
    pub centre: Pos2,
    /// Half the long axis.
    pub a: f32,
    /// Half the short axis.
    pub b: f32,
    /// The long axis is vertical (the move pad) or horizontal (the turn pad).
    pub vertical: bool,
    pub circle_radius: f32,
}

/// Where a point falls on a pad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PadPart {
    /// In the centre circle, offset −1..1 on each screen axis (x right, y up).
    Circle(Vec2),
    /// In one end of the ellipse: −1 (bottom or left) or +1 (top or right).
    End(f32),
    Outside,
}

impl Pad {
    /// The foci, on the long axis at ±√(a² − b²) from the centre.
    pub fn foci(&self) -> (Pos2, Pos2) {
        let c = (self.a * self.a - self.b * self.b).max(0.0).sqrt();
        let axis = if self.vertical { Vec2::new(0.0, c) } else { Vec2::new(c, 0.0) };
        (self.centre - axis, self.centre + axis)
    }

    /// Inside the ellipse: the distances to the two foci add up to at most the long axis, 2a.
    pub fn contains(&self, p: Pos2) -> bool {
        let (f1, f2) = self.foci();
        p.distance(f1) + p.distance(f2) <= 2.0 * self.a
    }

    pub fn hit(&self, p: Pos2) -> PadPart {
        let d = p - self.centre;
        if d.length() <= self.circle_radius {
            // Screen y grows downwards; the pads' y grows upwards.
            return PadPart::Circle(Vec2::new(d.x, -d.y) / self.circle_radius);
        }
        if !self.contains(p) {
            return PadPart::Outside;
        }
        let along = if self.vertical { -d.y } else { d.x };
        PadPart::End(along.signum())
    }

    /// What pressing `part` asks of the free camera.
    pub fn input(&self, part: PadPart) -> FlyInput {
        let mut input = FlyInput::default();
        match (self.kind, part) {
            (PadKind::Move, PadPart::Circle(o)) => input.translate = glam::Vec3::new(o.x, o.y, 0.0),
            (PadKind::Move, PadPart::End(s)) => input.translate = glam::Vec3::new(0.0, 0.0, s),
            (PadKind::Turn, PadPart::Circle(o)) => input.rotate = glam::Vec3::new(o.x, o.y, 0.0),
            (PadKind::Turn, PadPart::End(s)) => input.rotate = glam::Vec3::new(0.0, 0.0, s),
            (_, PadPart::Outside) => {}
        }
        input
    }

    pub fn bounding_rect(&self) -> Rect {
        let half = if self.vertical { Vec2::new(self.b, self.a) } else { Vec2::new(self.a, self.b) };
        Rect::from_center_size(self.centre, half * 2.0)
    }
}

/// The two pads for a view: move at the bottom left, turn at the bottom right, sized to the view.
pub fn pads(view: Rect) -> [Pad; 2] {
    let size = (view.width().min(view.height()) * 0.12).clamp(36.0, 90.0);
    let (a, b) = (size, size * 0.62);
    let margin = 18.0 + size;
    let circle_radius = b * 0.72;
    [
        Pad {
            kind: PadKind::Move,
            centre: Pos2::new(view.left() + margin, view.bottom() - margin),
            a,
            b,
            vertical: true,
            circle_radius,
        },
        Pad {
            kind: PadKind::Turn,
            centre: Pos2::new(view.right() - margin, view.bottom() - margin),
            a,
            b,
            vertical: false,
            circle_radius,
        },
    ]
}

/// The pad under a point, and where on it.
pub fn hit(pads: &[Pad; 2], p: Pos2) -> Option<(usize, PadPart)> {
    pads.iter().enumerate().find_map(|(i, pad)| match pad.hit(p) {
        PadPart::Outside => None,
        part => Some((i, part)),
    })
}

fn ellipse(pad: &Pad, fill: Color32, stroke: Stroke) -> Shape {
    let points = (0..48)
        .map(|k| {
            let t = k as f32 / 48.0 * std::f32::consts::TAU;
            let (x, y) =
                if pad.vertical { (pad.b * t.cos(), pad.a * t.sin()) } else { (pad.a * t.cos(), pad.b * t.sin()) };
            pad.centre + Vec2::new(x, y)
        })
        .collect();
    Shape::Path(PathShape::convex_polygon(points, fill, stroke))
}

/// Paints the pads, and the arrow for the part being pressed.
pub fn paint(painter: &egui::Painter, pads: &[Pad; 2], active: Option<(usize, PadPart)>) {
    let fill = Color32::from_white_alpha(18);
    let stroke = Stroke::new(1.5, Color32::from_white_alpha(90));
    for (i, pad) in pads.iter().enumerate() {
        let pressed = active.is_some_and(|(j, _)| j == i);
        painter.add(ellipse(pad, if pressed { Color32::from_white_alpha(34) } else { fill }, stroke));
        painter.circle(pad.centre, pad.circle_radius, Color32::from_white_alpha(14), stroke);
        let label = match pad.kind {
            PadKind::Move => "move",
            PadKind::Turn => "turn",
        };
        painter.text(
            pad.centre,
            egui::Align2::CENTER_CENTER,
            label,
            egui::FontId::proportional(11.0),
            Color32::from_white_alpha(110),
        );
    }
    if let Some((i, part)) = active {
        let pad = &pads[i];
        let (dir, magnitude) = match part {
            PadPart::Circle(o) => (Vec2::new(o.x, -o.y), o.length().min(1.0)),
            PadPart::End(s) => (if pad.vertical { Vec2::new(0.0, -s) } else { Vec2::new(s, 0.0) }, 1.0),
            PadPart::Outside => return,
        };
        if magnitude > 0.02 {
            arrow(painter, pad.centre, dir.normalized() * (pad.a * 0.9 * magnitude.max(0.25)));
        }
    }
}

/// A semi-transparent arrow from `from` along `v`.
fn arrow(painter: &egui::Painter, from: Pos2, v: Vec2) {
    let colour = Color32::from_rgba_unmultiplied(255, 230, 120, 150);
    let tip = from + v;
    let head = v.normalized() * v.length().clamp(8.0, 16.0);
    let side = Vec2::new(-head.y, head.x) * 0.55;
    painter.line_segment([from, tip - head * 0.6], Stroke::new(5.0, colour));
    painter.add(Shape::convex_polygon(vec![tip, tip - head + side, tip - head - side], colour, Stroke::NONE));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn move_pad() -> Pad {
        pads(Rect::from_min_size(Pos2::ZERO, Vec2::new(800.0, 600.0)))[0]
    }

    #[test]
    fn focal_distance_test_matches_the_ellipse_equation() {
        let pad = move_pad();
        for (dx, dy) in [(0.0, 0.99), (0.0, 1.01), (0.99, 0.0), (1.01, 0.0), (0.6, 0.6), (0.75, 0.75)] {
            // Vertical pad: x spans the short axis b, y the long axis a.
            let p = pad.centre + Vec2::new(dx * pad.b, dy * pad.a);
            let inside = dx * dx + dy * dy <= 1.0;
            assert_eq!(pad.contains(p), inside, "({dx}, {dy})");
        }
    }

    #[test]
    fn circle_gives_proportional_axes_and_ends_give_the_third() {
        let pad = move_pad();
        match pad.hit(pad.centre + Vec2::new(pad.circle_radius * 0.5, -pad.circle_radius * 0.25)) {
            PadPart::Circle(o) => assert!((o - Vec2::new(0.5, 0.25)).length() < 1e-5, "{o:?}"),
            other => panic!("{other:?}"),
        }
        let top = pad.centre - Vec2::new(0.0, pad.a * 0.9);
        assert_eq!(pad.hit(top), PadPart::End(1.0));
        assert_eq!(pad.input(pad.hit(top)).translate, glam::Vec3::new(0.0, 0.0, 1.0), "the top end moves forward");
        assert_eq!(pad.hit(pad.centre + Vec2::new(0.0, pad.a * 0.9)), PadPart::End(-1.0));
        assert_eq!(pad.hit(pad.centre + Vec2::new(pad.b * 1.1, 0.0)), PadPart::Outside);
        let turn = pads(Rect::from_min_size(Pos2::ZERO, Vec2::new(800.0, 600.0)))[1];
        let right_end = turn.centre + Vec2::new(turn.a * 0.9, 0.0);
        assert_eq!(turn.input(turn.hit(right_end)).rotate, glam::Vec3::new(0.0, 0.0, 1.0), "the right end rolls right");
    }
}

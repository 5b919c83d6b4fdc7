//! What the pointer, wheel, HUD pads and held keys do to the scene, as plain data in and camera
//! changes out: the view panel gathers one [`InputFrame`] from egui each frame, and tests can
//! feed frames without a window.

use egui::{Key, Modifiers, Pos2, Rect};
use glam::Vec2;
use vena_camera::FlyInput;

use crate::hud::{self, Pad, PadPart};
use crate::scene::Scene;

/// Which button started a drag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Button {
    Primary,
    Middle,
    Secondary,
}

/// One frame's input over the view, in points.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct InputFrame {
    /// A drag began this frame: where the button went down, and which button.
    pub drag_started: Option<(Pos2, Button)>,
    /// Where the pointer is, while it is over the window.
    pub pointer: Option<Pos2>,
    /// A button is held down on the view (a press on a pad acts before any drag threshold).
    pub pressed_on_view: bool,
    /// Any button is down anywhere.
    pub any_down: bool,
    /// Wheel steps this frame (positive: towards the model), and where the pointer hovers the
    /// view, if it does.
    pub scroll: f32,
    pub hover: Option<Pos2>,
    /// Seconds since the last frame.
    pub dt: f32,
    /// Held free-camera keys, and whether Shift makes them faster.
    pub fly: FlyInput,
    pub fast: bool,
}

/// What a frame's input did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Outcome {
    /// The view moves (draw the quick picture).
    pub moving: bool,
    /// Something keeps moving without new events (held keys, a pressed pad, a wheel glide).
    pub animate: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Drag {
    Rotate,
    Pan(Pos2),
    Look(Pos2),
    Pad(usize),
}

/// The drag in progress and the pad held.
#[derive(Debug, Clone, Default)]
pub struct ViewControl {
    drag: Option<Drag>,
    /// The HUD pad being pressed, and where.
    pub pad_active: Option<(usize, PadPart)>,
}

impl ViewControl {
    /// Applies one frame of input over the view `rect` to `scene`; `hud` says whether the pads are
    /// shown, `speed` is the free camera's in model radii per second.
    pub fn apply(&mut self, scene: &mut Scene, rect: Rect, input: &InputFrame, hud: bool, speed: f32) -> Outcome {
        let aspect = rect.width().max(1.0) / rect.height().max(1.0);
        let ndc = |p: Pos2| {
            Vec2::new((p.x - rect.left()) / rect.width() * 2.0 - 1.0, 1.0 - (p.y - rect.top()) / rect.height() * 2.0)
        };
        let pads: [Pad; 2] = hud::pads(rect);
        let pad_at = |p: Pos2| hud.then(|| hud::hit(&pads, p)).flatten();
        if let Some((p, button)) = input.drag_started {
            self.drag = Some(match button {
                Button::Middle => Drag::Pan(p),
                Button::Secondary => Drag::Look(p),
                Button::Primary => match pad_at(p) {
                    Some((pad, _)) => Drag::Pad(pad),
                    None => {
                        scene.begin_rotate(ndc(p), aspect);
                        Drag::Rotate
                    }
                },
            });
        }
        if input.pressed_on_view
            && self.drag.is_none()
            && let Some((pad, _)) = input.pointer.and_then(pad_at)
        {
            self.drag = Some(Drag::Pad(pad));
        }
        self.pad_active = None;
        if let (Some(drag), Some(p)) = (self.drag, input.pointer) {
            match drag {
                Drag::Rotate => scene.rotate_to(ndc(p), aspect),
                Drag::Pan(last) => {
                    scene.pan(ndc(last), ndc(p), aspect);
                    self.drag = Some(Drag::Pan(p));
                }
                Drag::Look(last) => {
                    scene.look(ndc(p) - ndc(last));
                    self.drag = Some(Drag::Look(p));
                }
                Drag::Pad(i) => {
                    let part = match pads[i].hit(p) {
                        PadPart::Outside => {
                            // Keep the direction when the pointer slides off the pad.
                            let d = p - pads[i].centre;
                            let o = egui::vec2(d.x, -d.y) / pads[i].circle_radius;
                            PadPart::Circle(o.normalized())
                        }
                        part => part,
                    };
                    self.pad_active = Some((i, part));
                    scene.fly(&pads[i].input(part), input.dt, speed);
                }
            }
        }
        if !input.any_down {
            if self.drag == Some(Drag::Rotate) {
                scene.end_rotate();
            }
            self.drag = None;
        }
        // The wheel dollies towards the point under the cursor.
        if input.scroll != 0.0
            && let Some(p) = input.hover
        {
            scene.dolly(ndc(p), aspect, input.scroll / 50.0);
        }
        // Held keys fly the camera.
        let mut fly = input.fly;
        if !fly.is_idle() {
            fly.translate *= if input.fast { 4.0 } else { 1.0 };
            scene.fly(&fly, input.dt, speed);
        }
        let animate = !fly.is_idle() || self.pad_active.is_some() || input.scroll != 0.0;
        Outcome { moving: animate || self.drag.is_some(), animate }
    }

    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vena_mesh::Bounds;

    fn scene() -> Scene {
        let b = Bounds { min: glam::Vec3::splat(-1.0), max: glam::Vec3::splat(1.0) };
        Scene::new(&b, 30f32.to_radians(), 1.5, false)
    }

    const RECT: Rect = Rect { min: Pos2::new(0.0, 20.0), max: Pos2::new(600.0, 420.0) };

    fn frame(pointer: Pos2, down: bool) -> InputFrame {
        InputFrame { pointer: Some(pointer), any_down: down, pressed_on_view: down, dt: 0.016, ..Default::default() }
    }

    #[test]
    fn a_left_drag_turns_the_model_and_ends_on_release() {
        let (mut s, mut c) = (scene(), ViewControl::default());
        let start = Pos2::new(280.0, 200.0);
        let first = InputFrame { drag_started: Some((start, Button::Primary)), ..frame(start, true) };
        assert!(c.apply(&mut s, RECT, &first, false, 1.0).moving);
        c.apply(&mut s, RECT, &frame(Pos2::new(360.0, 240.0), true), false, 1.0);
        assert!(s.model_rotation.angle_between(glam::Quat::IDENTITY) > 0.1, "the model turned");
        assert!(s.is_rotating());
        let out = c.apply(&mut s, RECT, &frame(Pos2::new(360.0, 240.0), false), false, 1.0);
        assert!(!s.is_rotating() && !c.dragging() && !out.moving);
    }

    #[test]
    fn middle_drag_pans_and_right_drag_turns_the_camera() {
        let (mut s, mut c) = (scene(), ViewControl::default());
        let before = s.camera;
        let p = Pos2::new(300.0, 220.0);
        c.apply(&mut s, RECT, &InputFrame { drag_started: Some((p, Button::Middle)), ..frame(p, true) }, false, 1.0);
        c.apply(&mut s, RECT, &frame(Pos2::new(340.0, 220.0), true), false, 1.0);
        assert_eq!(s.camera.orientation, before.orientation);
        assert!(s.camera.position.x < before.position.x, "the model follows the cursor right: the camera goes left");
        c.apply(&mut s, RECT, &frame(p, false), false, 1.0);
        let moved = s.camera;
        c.apply(&mut s, RECT, &InputFrame { drag_started: Some((p, Button::Secondary)), ..frame(p, true) }, false, 1.0);
        c.apply(&mut s, RECT, &frame(Pos2::new(340.0, 220.0), true), false, 1.0);
        assert_eq!(s.camera.position, moved.position);
        assert_ne!(s.camera.orientation, moved.orientation, "a right drag turns the camera");
    }

    #[test]
    fn a_press_on_a_pad_flies_at_once_and_the_wheel_dollies() {
        let (mut s, mut c) = (scene(), ViewControl::default());
        let pads = hud::pads(RECT);
        let before = s.camera.position;
        // The top end of the move pad: forward.
        let top = pads[0].centre - egui::vec2(0.0, pads[0].a * 0.9);
        let out = c.apply(&mut s, RECT, &frame(top, true), true, 1.0);
        assert!(out.animate && c.pad_active.is_some(), "the pad acts before any drag starts");
        assert!((s.camera.position - before).dot(s.camera.forward()) > 0.0, "forward");
        c.apply(&mut s, RECT, &frame(top, false), true, 1.0);
        let here = s.camera.position;
        let wheel = InputFrame { scroll: 50.0, hover: Some(RECT.center()), ..frame(RECT.center(), false) };
        c.apply(&mut s, RECT, &wheel, true, 1.0);
        assert!(s.camera.position.length() < here.length(), "the wheel moves towards the model");
    }
}

/// Presses of keys, told from the platform's auto-repeat by the physical key. egui's own `repeat`
/// flag follows the logical key: Shift+= gives "+", and when Shift is let go first the release
/// is "=", so "+" would stay down for ever and every later "+" would count as a repeat. That
/// happens on a real keyboard as well as under xdotool.
#[derive(Debug, Default)]
pub(crate) struct KeyPresses {
    held: std::collections::HashSet<Key>,
}

impl KeyPresses {
    /// The keys newly pressed in `events`, with their modifiers; a press of a key still held
    /// (auto-repeat) is not one.
    pub(crate) fn fresh(&mut self, events: &[egui::Event]) -> Vec<(Key, Modifiers)> {
        let mut out = Vec::new();
        for e in events {
            match e {
                egui::Event::Key { key, physical_key, pressed, modifiers, .. } => {
                    let id = physical_key.unwrap_or(*key);
                    if !*pressed {
                        self.held.remove(&id);
                    } else if self.held.insert(id) {
                        out.push((*key, *modifiers));
                    }
                }
                // Releases that happen while another window has the keyboard never arrive.
                egui::Event::WindowFocused(false) => self.held.clear(),
                _ => {}
            }
        }
        out
    }
}

#[cfg(test)]
mod key_press_tests {
    use super::KeyPresses;
    use egui::{Event, Key, Modifiers};

    fn key(key: Key, physical: Key, pressed: bool, modifiers: Modifiers) -> Event {
        Event::Key { key, physical_key: Some(physical), pressed, repeat: false, modifiers }
    }

    #[test]
    fn plus_released_after_shift_counts_again_but_auto_repeat_does_not() {
        let mut k = KeyPresses::default();
        let shift = Modifiers::SHIFT;
        // Shift down, "=" down (gives "+"), Shift up, "=" up (now "="), then "+" once more.
        let first =
            k.fresh(&[key(Key::Plus, Key::Equals, true, shift), key(Key::Equals, Key::Equals, false, Modifiers::NONE)]);
        let second = k.fresh(&[key(Key::Plus, Key::Equals, true, shift)]);
        assert_eq!(first, vec![(Key::Plus, shift)]);
        assert_eq!(second, vec![(Key::Plus, shift)], "the second + was taken for a repeat");
        // Held down: the platform repeats the press without a release.
        assert!(k.fresh(&[key(Key::Plus, Key::Equals, true, shift)]).is_empty());
        // A lost focus forgets what was held.
        k.fresh(&[Event::WindowFocused(false)]);
        assert_eq!(k.fresh(&[key(Key::Plus, Key::Equals, true, shift)]).len(), 1);
    }
}

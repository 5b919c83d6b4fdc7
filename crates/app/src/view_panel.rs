//! The 3D view's panel: gathers the frame's input from egui for [`ViewControl`], then draws the
//! model (or what to do when there is none) and the HUD pads over it.

use std::time::{Duration, Instant};

use egui::{PointerButton, Sense};
use vena_render::RenderOptions;

use crate::app::VenaApp;
use crate::hud;
use crate::scene::Scene;
use crate::settings::Settings;
use crate::view_input::{Button, InputFrame};
use crate::view3d::pixel_rect;

/// How often the window's place on the monitor is read while interlaced stereo is on.
const WINDOW_POSITION_POLL: Duration = Duration::from_millis(100);

/// How long after the last motion the view is drawn in full again.
pub const MOTION_SETTLE: Duration = Duration::from_millis(250);

/// What the 3D view draws with: the chosen look, and stereo for the current camera with the
/// view's top-left corner at `corner` on the monitor.
pub fn view_options(settings: &Settings, scene: &Scene, corner: [i32; 2]) -> RenderOptions {
    RenderOptions { stereo: settings.stereo.stereo(&scene.camera, scene.radius, corner), ..settings.render.clone() }
}

impl VenaApp {
    /// Everything the view draws `model` with now: the settings, stereo, and this model's colour by
    /// value, group styles and clipping plane (the saved picture uses the same).
    pub(crate) fn frame_options(&self, scene: &Scene, model: &crate::model::Model) -> RenderOptions {
        let mut options = view_options(&self.state.settings, scene, self.view_corner);
        options.colour_by = self.features.colouring.colour_by(model.generation);
        options.groups = self.features.groups.styles();
        options.clip = self.features.clipping.plane(&model.bounds);
        options
    }

    /// Lays out, steers and paints the view; returns how long the 3D draw took (0 when the
    /// picture was unchanged and not drawn again).
    pub(crate) fn view_panel(&mut self, ui: &mut egui::Ui) -> f32 {
        let ppp = ui.ctx().pixels_per_point();
        let (rect, size) = pixel_rect(ui.available_rect_before_wrap(), ppp);
        self.view_size = size;
        self.view_rect = rect;
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let mut input = gather(ui, &response, rect);
        // Ctrl+drag moves the clipping plane instead of turning the model.
        if self.features.clipping.on && ui.input(|i| i.modifiers.command) {
            if response.dragged() {
                self.features.clipping.drag(response.drag_delta().y, rect.height());
            }
            input.drag_started = None;
        }
        if let (Some(model), Some(scene)) = (self.state.models.shown(), &self.state.scene) {
            self.features.annotations.drawn =
                vena_render::VisibleSurface::of(&model.mesh, &self.frame_options(scene, model));
        }
        let message = self.annotate(ui, &response, rect, &mut input);
        if let Some(m) = message {
            self.notify(m);
        }
        if let Some(scene) = &mut self.state.scene {
            let outcome =
                self.control.apply(scene, rect, &input, self.state.settings.hud, self.state.settings.camera_speed);
            if outcome.animate {
                ui.ctx().request_repaint();
            }
            if outcome.moving || self.benchmark.is_some_and(|b| b.moving()) {
                self.moving_until = Some(Instant::now() + MOTION_SETTLE);
            }
        }
        let painter = ui.painter_at(rect);
        let mut draw_ms = 0.0;
        // Interlaced rows and columns count from the monitor's corner: where the view is on it.
        let window = ui.ctx().input(|i| i.viewport().inner_rect).map_or(egui::Pos2::ZERO, |r| r.min);
        let corner = ((window.to_vec2() + rect.min.to_vec2()) * ppp).round();
        self.view_corner = [corner.x as i32, corner.y as i32];
        let options = match (self.state.models.shown(), &self.state.scene) {
            (Some(model), Some(scene)) => {
                let mut options = self.frame_options(scene, model);
                // In stereo the lines and marks are drawn in each eye, at their depth.
                if self.state.settings.stereo.on {
                    let by_branch = options.colour_by.is_some_and(|c| c.map == vena_render::ColourMap::Categorical);
                    let mut overlay = Vec::new();
                    self.features.anatomy.overlay(by_branch, ppp, &mut overlay);
                    self.features.sections.overlay(ppp, &mut overlay);
                    self.features.annotations.overlay(ppp, &mut overlay);
                    options.overlay = overlay.into();
                }
                Some(options)
            }
            _ => None,
        };
        match (&mut self.view, self.state.models.shown(), &self.state.scene, options) {
            (Some(view), Some(model), Some(scene), Some(options)) => {
                let moving = self.moving_until.is_some_and(|t| Instant::now() < t);
                if self.state.settings.stereo.on && self.state.settings.stereo.mode.uses_screen_parity() {
                    // Moving the window sends no event that repaints: look again shortly, so that
                    // the rows follow the window (the picture is redrawn only if they must).
                    ui.ctx().request_repaint_after(WINDOW_POSITION_POLL);
                }
                draw_ms = view.paint(&painter, rect, size, model, scene, &options, moving);
                // In stereo the renderer draws the lines and marks in each eye (their labels,
                // drawn once, would stand at the screen in one place for both eyes: left out).
                if !self.state.settings.stereo.on {
                    let by_branch = options.colour_by.is_some_and(|c| c.map == vena_render::ColourMap::Categorical);
                    self.features.anatomy.paint(&painter, rect, scene, input.hover, by_branch);
                    self.features.sections.paint(&painter, rect, scene);
                    self.features.annotations.paint(&painter, rect, scene);
                }
                if options.colour_by.is_some() {
                    self.features.colouring.legend(&painter, rect, model.generation, model.units);
                    if !self.state.settings.stereo.on
                        && let Some(at) = input.hover
                        && let Some(hit) = self.features.annotations.pick(scene, rect, at)
                    {
                        self.features.colouring.readout(&painter, at, model, &hit);
                    }
                } else {
                    self.features.groups.key(&painter, rect);
                }
                if let Some(e) = view.error.take()
                    && !self.state.errors.contains(&e)
                {
                    self.state.errors.push(e);
                }
                if moving {
                    // Come back for the full picture once the motion stops.
                    ui.ctx().request_repaint_after(MOTION_SETTLE);
                }
                self.frames_drawn += 1;
            }
            _ => {
                painter.rect_filled(rect, 0.0, egui::Color32::from_gray(20));
                let text = if self.state.models.load.is_some() {
                    "Loading…"
                } else {
                    "Open a model with File > Open (Ctrl+O) or drop one here"
                };
                painter.text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    text,
                    egui::FontId::proportional(16.0),
                    egui::Color32::GRAY,
                );
            }
        }
        if self.state.settings.hud {
            hud::paint(&painter, &hud::pads(rect), self.control.pad_active);
        }
        draw_ms
    }
}

impl VenaApp {
    /// Clicks place marks with the current tool (or select a landmark); a drag that starts on a
    /// landmark moves it along the surface instead of turning the model. Returns a message for
    /// the user, if any.
    fn annotate(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        rect: egui::Rect,
        input: &mut InputFrame,
    ) -> Option<String> {
        let scene = self.state.scene.as_ref()?;
        let on_pad = |p: egui::Pos2| self.state.settings.hud && hud::hit(&hud::pads(rect), p).is_some();
        if let Some((p, Button::Primary)) = input.drag_started
            && !on_pad(p)
            && self.features.annotations.begin_drag(scene, rect, p)
        {
            input.drag_started = None;
        }
        if self.features.annotations.dragging() {
            if let Some(p) = input.pointer {
                self.features.annotations.drag_to(scene, rect, p);
            }
            if !input.any_down {
                self.features.annotations.end_drag();
            }
            input.drag_started = None;
            return None;
        }
        let p = response.interact_pointer_pos().filter(|_| response.clicked()).filter(|&p| !on_pad(p))?;
        let centrelines = self.state.models.shown().and_then(|m| match self.features.anatomy.of(m.shape) {
            crate::anatomy::Known::Done(c) => Some(c),
            _ => None,
        });
        self.features.annotations.click(scene, rect, p, centrelines, ui.ctx())
    }
}

/// This frame's pointer, wheel and held keys over the view, as plain data.
fn gather(ui: &egui::Ui, response: &egui::Response, rect: egui::Rect) -> InputFrame {
    let drag_started = response.drag_started().then(|| {
        // Where the button went down, not where the drag was recognised a few pixels later.
        let p = ui.input(|i| i.pointer.press_origin()).or(response.interact_pointer_pos()).unwrap_or(rect.center());
        let button = ui.input(|i| {
            if i.pointer.button_down(PointerButton::Middle) {
                Button::Middle
            } else if i.pointer.button_down(PointerButton::Secondary) {
                Button::Secondary
            } else {
                Button::Primary
            }
        });
        (p, button)
    });
    InputFrame {
        drag_started,
        pointer: ui.input(|i| i.pointer.interact_pos()),
        pressed_on_view: response.is_pointer_button_down_on(),
        any_down: ui.input(|i| i.pointer.any_down()),
        scroll: ui.input(|i| i.smooth_scroll_delta.y),
        hover: if response.hovered() { ui.input(|i| i.pointer.hover_pos()) } else { None },
        dt: ui.input(|i| i.stable_dt).clamp(0.0, 0.1),
        fly: crate::actions::fly_keys(ui.ctx()),
        fast: ui.input(|i| i.modifiers.shift),
    }
}

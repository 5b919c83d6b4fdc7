//! Display choices (SPEC §6.1): window size presets, fullscreen (borderless), the monitor's video
//! modes (resolution, colour depth, refresh rate) and exclusive fullscreen in one of them, where the
//! platform allows it; and the colour choices of the View menu.

use vena_render::{Background, RenderOptions, Srgb};

/// Window sizes offered, in points.
pub const PRESETS: &[(f32, f32)] = &[(1024.0, 768.0), (1280.0, 800.0), (1600.0, 900.0), (1920.0, 1080.0)];

#[derive(Debug, Default)]
pub struct Display {
    pub open: bool,
    /// What the last attempt at exclusive fullscreen said.
    status: Option<String>,
}

/// One video mode of the current monitor, as the platform reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    pub width: u32,
    pub height: u32,
    pub bit_depth: u16,
    pub refresh_millihertz: u32,
}

impl Mode {
    pub fn label(&self) -> String {
        format!(
            "{} × {}, {}-bit, {:.2} Hz",
            self.width,
            self.height,
            self.bit_depth,
            self.refresh_millihertz as f32 / 1000.0
        )
    }
}

fn modes(window: &winit::window::Window) -> Vec<(Mode, winit::monitor::VideoModeHandle)> {
    let Some(monitor) = window.current_monitor() else { return Vec::new() };
    let mut modes: Vec<(Mode, winit::monitor::VideoModeHandle)> = monitor
        .video_modes()
        .map(|m| {
            let size = m.size();
            let mode = Mode {
                width: size.width,
                height: size.height,
                bit_depth: m.bit_depth(),
                refresh_millihertz: m.refresh_rate_millihertz(),
            };
            (mode, m)
        })
        .collect();
    modes.sort_by(|a, b| {
        (b.0.width * b.0.height, b.0.refresh_millihertz).cmp(&(a.0.width * a.0.height, a.0.refresh_millihertz))
    });
    modes.dedup_by(|a, b| a.0 == b.0);
    modes
}

impl Display {
    /// The Display window. Window sizes and borderless fullscreen are asked for as actions; the
    /// monitor's exclusive modes need the native window, so they are set here.
    pub fn window(&mut self, ctx: &egui::Context, frame: &eframe::Frame, state: &mut crate::AppState) {
        if !self.open {
            return;
        }
        let mut open = true;
        egui::Window::new("Display").open(&mut open).show(ctx, |ui| {
            ui.heading("Window size");
            ui.horizontal_wrapped(|ui| {
                for (w, h) in PRESETS {
                    if ui.button(format!("{w} × {h}")).clicked() {
                        state.push(crate::bindings::Action::Set(crate::edit::Edit::WindowSize([*w, *h])));
                    }
                }
            });
            let mut full = state.settings.window.fullscreen;
            if ui.checkbox(&mut full, "Fullscreen, borderless at the desktop's mode (F11)").changed() {
                state.push(crate::bindings::Action::ToggleFullscreen);
            }
            ui.separator();
            ui.heading("Video modes of this monitor");
            match frame.winit_window() {
                None => {
                    ui.label("Not available here (no native window).");
                }
                Some(window) => {
                    let modes = modes(window);
                    if modes.is_empty() {
                        ui.label("The platform reports no video modes (Wayland does not offer exclusive fullscreen).");
                    }
                    egui::ScrollArea::vertical().max_height(240.0).show(ui, |ui| {
                        for (mode, handle) in &modes {
                            ui.horizontal(|ui| {
                                ui.label(mode.label());
                                if ui.small_button("Exclusive fullscreen").clicked() {
                                    window.set_fullscreen(Some(winit::window::Fullscreen::Exclusive(handle.clone())));
                                    state.settings.window.fullscreen = true;
                                    self.status =
                                        Some(format!("Asked for {}; press F11 or Esc to leave.", mode.label()));
                                }
                            });
                        }
                    });
                    if ui.button("Leave fullscreen").clicked() {
                        window.set_fullscreen(None);
                        state.settings.window.fullscreen = false;
                    }
                }
            }
            if let Some(s) = &self.status {
                ui.label(s);
            }
        });
        self.open = open;
    }
}

fn colour_edit(ui: &mut egui::Ui, label: &str, colour: &mut Srgb) {
    let mut c = colour.0;
    ui.horizontal(|ui| {
        if ui.color_edit_button_srgb(&mut c).changed() {
            *colour = Srgb(c);
        }
        ui.label(label);
    });
}

/// Model and background colours: edits a copy of the render options and asks for the change.
pub fn colour_menu(ui: &mut egui::Ui, state: &mut crate::AppState) {
    let mut copy = state.settings.render.clone();
    colours(ui, &mut copy);
    let (m, r) = (&copy.material, &state.settings.render);
    if (m.colour, copy.background, copy.wireframe_colour, m.vertex_colours)
        != (r.material.colour, r.background, r.wireframe_colour, r.material.vertex_colours)
    {
        state.push(crate::bindings::Action::Set(crate::edit::Edit::Colours {
            model: m.colour,
            background: copy.background,
            wireframe: copy.wireframe_colour,
            vertex_colours: m.vertex_colours,
        }));
    }
}

fn colours(ui: &mut egui::Ui, options: &mut RenderOptions) {
    colour_edit(ui, "Model", &mut options.material.colour);
    if ui.button("Blood red (default)").clicked() {
        options.material.colour = vena_render::Material::default().colour;
    }
    ui.separator();
    let mut gradient = matches!(options.background, Background::Gradient { .. });
    if ui.checkbox(&mut gradient, "Gradient background").changed() {
        options.background = match (gradient, options.background) {
            (true, Background::Solid(c)) => Background::Gradient { top: c, bottom: Srgb([0, 0, 0]) },
            (false, Background::Gradient { top, .. }) => Background::Solid(top),
            (_, b) => b,
        };
    }
    match &mut options.background {
        Background::Solid(c) => colour_edit(ui, "Background", c),
        Background::Gradient { top, bottom } => {
            colour_edit(ui, "Top", top);
            colour_edit(ui, "Bottom", bottom);
        }
    }
    if ui.button("Default background").clicked() {
        options.background = Background::default();
    }
    ui.separator();
    colour_edit(ui, "Wireframe", &mut options.wireframe_colour);
    ui.checkbox(&mut options.material.vertex_colours, "Use the file's vertex colours");
}

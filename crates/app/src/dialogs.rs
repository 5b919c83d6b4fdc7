//! The viewer's windows over the view: help, licences, "open a path", problems (one at a time,
//! until dismissed) and passing notices.

use std::path::PathBuf;
use std::time::Duration;

use egui::Key;

use crate::app::VenaApp;

/// How long a notice stays.
const NOTICE_SECONDS: u64 = 8;

impl VenaApp {
    pub(crate) fn windows(&mut self, ctx: &egui::Context) {
        crate::help::help_window(ctx, &mut self.help_open);
        crate::help::licences_window(ctx, &mut self.licences_open);
        self.open_path_window(ctx);
        self.floating_panels(ctx);
        if !self.state.errors.is_empty() {
            let mut dismiss = false;
            egui::Window::new("Problem").collapsible(false).resizable(false).show(ctx, |ui| {
                ui.label(&self.state.errors[0]);
                if ui.button("OK").clicked() {
                    dismiss = true;
                }
            });
            if dismiss {
                self.state.errors.remove(0);
            }
        }
        self.state.notices.retain(|(_, t)| t.elapsed().as_secs() < NOTICE_SECONDS);
        if !self.state.notices.is_empty() {
            // Clicks go through to what they cover (a docked panel's buttons): they only inform.
            let area = egui::Area::new(egui::Id::unique("notices"))
                .anchor(egui::Align2::RIGHT_TOP, egui::vec2(-10.0, 30.0))
                .interactable(false);
            area.show(ctx, |ui| {
                for (n, _) in &self.state.notices {
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.set_max_width(420.0);
                        ui.label(n);
                    });
                }
            });
            ctx.request_repaint_after(Duration::from_millis(500));
        }
    }

    fn open_path_window(&mut self, ctx: &egui::Context) {
        if !self.open_path_open {
            return;
        }
        let mut open_path = None;
        let mut open = true;
        let (title, button) =
            if self.path_for_compare { ("Compare with a path", "Compare") } else { ("Open a path", "Open") };
        egui::Window::new(title).open(&mut open).collapsible(false).show(ctx, |ui| {
            ui.label("Path of an OBJ, STL, PLY, VTK or VTP file, or a volume:");
            let edit = ui.text_edit_singleline(&mut self.open_path_text);
            if ui.button(button).clicked() || (edit.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter))) {
                open_path = Some(PathBuf::from(self.open_path_text.trim()));
            }
            // Typing goes to the path, not to the view's keys, from the start (asked after the
            // check above: the field that just gave up focus on Enter would take it back).
            if open_path.is_none() && ui.memory(|m| m.focused().is_none()) {
                edit.request_focus();
            }
        });
        self.open_path_open = open && open_path.is_none();
        if let Some(p) = open_path {
            self.open_picked(p, ctx);
        }
    }
}

//! The side panel the viewer's panels dock in (Groups, Clipping, Annotations, Cases, Branches,
//! Sections),
//! one collapsible section each, so the 3D view is never covered. A panel can be floated over
//! the view as a window and docked again; the dock's width and which panels float are kept in the
//! settings.

use crate::app::VenaApp;
use crate::bindings::Action;
use crate::edit::Edit;
use crate::panels::{PanelId, WIDTHS};

impl VenaApp {
    pub fn panel_open(&self, panel: PanelId) -> bool {
        self.features.panel_open(panel)
    }

    pub(crate) fn set_panel_open(&mut self, panel: PanelId, open: bool) {
        if let Some(f) = self.features.with_panel(panel) {
            f.set_panel_open(open);
        }
    }

    fn panel_contents(&mut self, panel: PanelId, ui: &mut egui::Ui) {
        if let Some(f) = self.features.with_panel(panel) {
            f.panel_ui(ui, &mut self.state);
        }
    }

    /// The dock at the right of the view, with every open panel that does not float; drawn
    /// before the view, so the view takes what is left.
    pub(crate) fn dock(&mut self, root: &mut egui::Ui) {
        let docked: Vec<PanelId> =
            PanelId::ALL.into_iter().filter(|&p| self.panel_open(p) && !self.state.settings.dock.floats(p)).collect();
        if docked.is_empty() {
            return;
        }
        let width = self.state.settings.dock.width.clamp(*WIDTHS.start(), *WIDTHS.end());
        let shown =
            egui::Panel::right("dock").resizable(true).default_size(width).size_range(WIDTHS).show(root, |ui| {
                egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
                    for panel in docked {
                        let id = ui.make_persistent_id(("dock section", panel.title()));
                        egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, true)
                            .show_header(ui, |ui| {
                                ui.strong(panel.title());
                                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                                    if ui.small_button("×").on_hover_text("Close").clicked() {
                                        self.push(Action::Set(Edit::PanelOpen { panel, open: false }));
                                    }
                                    if ui
                                        .small_button("Float")
                                        .on_hover_text("Show it as a window over the view")
                                        .clicked()
                                    {
                                        self.push(Action::Set(Edit::PanelFloats { panel, floats: true }));
                                    }
                                });
                            })
                            .body(|ui| self.panel_contents(panel, ui));
                        ui.separator();
                    }
                });
            });
        self.state.settings.dock.width = shown.response.rect.width();
    }

    /// The panels that float, as windows over the view.
    pub(crate) fn floating_panels(&mut self, ctx: &egui::Context) {
        for panel in PanelId::ALL {
            if !self.panel_open(panel) || !self.state.settings.dock.floats(panel) {
                continue;
            }
            let mut open = true;
            egui::Window::new(panel.title()).open(&mut open).default_width(panel.window_width()).show(ctx, |ui| {
                if ui.small_button("Dock").on_hover_text("Back into the side panel").clicked() {
                    self.push(Action::Set(Edit::PanelFloats { panel, floats: false }));
                }
                self.panel_contents(panel, ui);
            });
            if !open {
                self.push(Action::Set(Edit::PanelOpen { panel, open: false }));
            }
        }
    }
}

//! The side panel the viewer's panels dock in (Groups, Clipping, Annotations, Cases, Branches),
//! one collapsible section each, so the 3D view is never covered. A panel can be floated over
//! the view as a window and docked again; the dock's width and which panels float are kept in the
//! settings.

use serde::{Deserialize, Serialize};

use crate::app::VenaApp;

/// A panel that docks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PanelId {
    Groups,
    Clipping,
    Annotations,
    Cases,
    Branches,
}

impl PanelId {
    /// In the order they are stacked in the dock.
    pub const ALL: [PanelId; 5] =
        [PanelId::Groups, PanelId::Clipping, PanelId::Annotations, PanelId::Cases, PanelId::Branches];

    pub fn title(self) -> &'static str {
        match self {
            PanelId::Groups => "Groups",
            PanelId::Clipping => "Clipping plane",
            PanelId::Annotations => "Annotations",
            PanelId::Cases => "Cases",
            PanelId::Branches => "Branches",
        }
    }

    /// The width of the panel as a floating window, in points.
    fn window_width(self) -> f32 {
        match self {
            PanelId::Groups => 360.0,
            PanelId::Clipping => 320.0,
            PanelId::Annotations => 340.0,
            PanelId::Cases => 420.0,
            PanelId::Branches => 640.0,
        }
    }
}

/// What the settings keep of the dock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DockSettings {
    /// The side panel's width, in points.
    pub width: f32,
    /// The titles of the panels shown as floating windows instead of in the dock.
    pub floating: Vec<String>,
}

impl Default for DockSettings {
    fn default() -> Self {
        DockSettings { width: DEFAULT_WIDTH, floating: Vec::new() }
    }
}

const DEFAULT_WIDTH: f32 = 380.0;
const WIDTHS: std::ops::RangeInclusive<f32> = 240.0..=900.0;

impl DockSettings {
    pub fn floats(&self, panel: PanelId) -> bool {
        self.floating.iter().any(|t| t == panel.title())
    }

    pub fn set_floating(&mut self, panel: PanelId, floating: bool) {
        self.floating.retain(|t| t != panel.title());
        if floating {
            self.floating.push(panel.title().to_owned());
        }
    }
}

impl VenaApp {
    pub fn panel_open(&self, panel: PanelId) -> bool {
        match panel {
            PanelId::Groups => self.groups.open,
            PanelId::Clipping => self.clipping.open,
            PanelId::Annotations => self.annotations.open,
            PanelId::Cases => self.cases.open,
            PanelId::Branches => self.anatomy.list_open && self.anatomy.result.is_some(),
        }
    }

    pub(crate) fn set_panel_open(&mut self, panel: PanelId, open: bool) {
        match panel {
            PanelId::Groups => self.groups.open = open,
            PanelId::Clipping => self.clipping.open = open,
            PanelId::Annotations => self.annotations.open = open,
            PanelId::Cases => self.cases.open = open,
            PanelId::Branches => self.anatomy.list_open = open,
        }
    }

    fn panel_contents(&mut self, panel: PanelId, ui: &mut egui::Ui) {
        match panel {
            PanelId::Groups => self.groups.contents(ui, self.settings.render.material.color),
            PanelId::Clipping => self.clipping.contents(ui, self.scene.as_ref()),
            PanelId::Annotations => self.annotations_panel(ui),
            PanelId::Cases => self.cases_panel(ui),
            PanelId::Branches => self.anatomy.list_contents(ui),
        }
    }

    /// The dock at the right of the view, with every open panel that does not float; drawn
    /// before the view, so the view takes what is left.
    pub(crate) fn dock(&mut self, root: &mut egui::Ui) {
        let docked: Vec<PanelId> =
            PanelId::ALL.into_iter().filter(|&p| self.panel_open(p) && !self.settings.dock.floats(p)).collect();
        if docked.is_empty() {
            return;
        }
        let width = self.settings.dock.width.clamp(*WIDTHS.start(), *WIDTHS.end());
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
                                        self.set_panel_open(panel, false);
                                    }
                                    if ui
                                        .small_button("Float")
                                        .on_hover_text("Show it as a window over the view")
                                        .clicked()
                                    {
                                        self.settings.dock.set_floating(panel, true);
                                    }
                                });
                            })
                            .body(|ui| self.panel_contents(panel, ui));
                        ui.separator();
                    }
                });
            });
        self.settings.dock.width = shown.response.rect.width();
    }

    /// The panels that float, as windows over the view.
    pub(crate) fn floating_panels(&mut self, ctx: &egui::Context) {
        for panel in PanelId::ALL {
            if !self.panel_open(panel) || !self.settings.dock.floats(panel) {
                continue;
            }
            let mut open = true;
            egui::Window::new(panel.title()).open(&mut open).default_width(panel.window_width()).show(ctx, |ui| {
                if ui.small_button("Dock").on_hover_text("Back into the side panel").clicked() {
                    self.settings.dock.set_floating(panel, false);
                }
                self.panel_contents(panel, ui);
            });
            if !open {
                self.set_panel_open(panel, false);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panel_floats_and_docks_again() {
        let mut d = DockSettings::default();
        assert!(PanelId::ALL.iter().all(|&p| !d.floats(p)), "every panel docks by default");
        d.set_floating(PanelId::Cases, true);
        d.set_floating(PanelId::Cases, true);
        assert_eq!(d.floating, vec!["Cases".to_owned()]);
        assert!(d.floats(PanelId::Cases) && !d.floats(PanelId::Groups));
        d.set_floating(PanelId::Cases, false);
        assert!(!d.floats(PanelId::Cases));
    }
}

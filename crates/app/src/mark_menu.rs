//! The Mark menu: every annotation tool, undo and redo, saved views, the Annotations and Cases
//! panels, each with its key.

use crate::annotations::Tool;
use crate::app::VenaApp;
use crate::bindings::Action;
use crate::menus::shortcut_text;

impl VenaApp {
    pub(crate) fn mark_menu(&mut self, ui: &mut egui::Ui) {
        for t in Tool::ALL {
            let key = shortcut_text(Action::Tool(t));
            if ui.radio(self.annotations.tool == t, format!("{}    {key}", t.label())).clicked() {
                self.push(Action::Tool(t));
                ui.close();
            }
        }
        ui.separator();
        let item = |ui: &mut egui::Ui, enabled: bool, text: &str, action: Action| {
            ui.add_enabled(enabled, egui::Button::new(format!("{text}    {}", shortcut_text(action)))).clicked()
        };
        let mut chosen = None;
        if item(ui, self.annotations.can_undo(), "Undo", Action::Undo) {
            chosen = Some(Action::Undo);
        }
        if item(ui, self.annotations.can_redo(), "Redo", Action::Redo) {
            chosen = Some(Action::Redo);
        }
        ui.separator();
        if item(ui, self.scene.is_some(), "Save this view", Action::SaveView) {
            chosen = Some(Action::SaveView);
        }
        if item(ui, true, "Annotations…", Action::AnnotationsPanel) {
            chosen = Some(Action::AnnotationsPanel);
        }
        ui.separator();
        if item(ui, true, "Cases…", Action::CasesPanel) {
            chosen = Some(Action::CasesPanel);
        }
        let save = if self.cases.current.is_some() { "Save the case" } else { "New case from the open file" };
        if item(ui, self.shown().is_some(), save, Action::SaveCase) {
            chosen = Some(Action::SaveCase);
        }
        if let Some(a) = chosen {
            self.push(a);
            ui.close();
        }
    }
}

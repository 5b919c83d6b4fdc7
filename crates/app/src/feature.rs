//! What every feature of the viewer (centrelines, colour by value, groups, clipping, annotations,
//! cases) does the same way: forget what belonged to the old model when a new one opens, follow
//! the model and take what its jobs finished, report its work in flight to the status bar, give
//! that work up on Esc or Cancel, and draw its panel in the dock (or floating). The app reaches
//! them through one list ([`crate::features::Features::all_mut`]), so it wires none of them by
//! hand: a new feature is its module, its `impl Feature`, and one line in features.rs.
//!
//! A feature sees the [`AppState`] (settings, models, scene, messages, the action queue), never
//! the app: what only the app can do (save a case with the view's thumbnail, restore a view into
//! the camera) it asks for by pushing an action.

use crate::app_state::AppState;
use crate::panels::PanelId;

/// Work a feature has in flight, as the status bar shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Working {
    /// What is being done, ready to show ("Computing the centrelines…").
    pub what: String,
    /// How far, 0 to 1.
    pub fraction: f32,
    /// Whether the status bar offers Cancel (a write to the case library is not given up).
    pub cancellable: bool,
}

impl Working {
    /// A job's label and (stage, fraction), as [`crate::loader::Job`] reports them.
    pub fn of(label: &str, (stage, fraction): (String, f32), cancellable: bool) -> Working {
        Working { what: format!("{stage}: {label}…"), fraction, cancellable }
    }
}

pub trait Feature {
    /// A new model replaced the old one: forget what belonged to the old one.
    fn model_opened(&mut self) {}

    /// Once a frame: follow the model on screen and take what the feature's jobs finished
    /// (their errors and notices go to `state`).
    fn poll(&mut self, _state: &mut AppState, _ctx: &egui::Context) {}

    /// The work in flight, if any.
    fn working(&self) -> Option<Working> {
        None
    }

    /// Gives up the work in flight (or the clicks of an unfinished measurement); whether there
    /// was any.
    fn cancel(&mut self) -> bool {
        false
    }

    /// The panel it draws in the dock, if it has one.
    fn panel(&self) -> Option<PanelId> {
        None
    }

    /// Whether its panel is shown.
    fn panel_open(&self) -> bool {
        false
    }

    fn set_panel_open(&mut self, _open: bool) {}

    /// Draws its panel's contents.
    fn panel_ui(&mut self, _ui: &mut egui::Ui, _state: &mut AppState) {}

    /// The menus it adds entries to.
    fn menus(&self) -> &'static [Menu] {
        &[]
    }

    /// Adds its entries to `menu`, one of [`Feature::menus`] (the features that add to a menu are
    /// given it in the registry's order, a separator between them).
    fn menu_ui(&mut self, _menu: Menu, _ui: &mut egui::Ui, _state: &mut AppState) {}
}

/// The panel methods of a feature whose panel shows while its `open` field says so:
/// `impl Feature for X { panel_shown_by!(PanelId::X, open); … }`.
macro_rules! panel_shown_by {
    ($panel:expr, $field:ident) => {
        fn panel(&self) -> Option<crate::panels::PanelId> {
            Some($panel)
        }

        fn panel_open(&self) -> bool {
            self.$field
        }

        fn set_panel_open(&mut self, open: bool) {
            self.$field = open;
        }
    };
}
pub(crate) use panel_shown_by;

/// The menus that features add entries to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Menu {
    Anatomy,
    Mark,
}

/// Menu items, each `(enabled, text, action)` with its key, a separator after the first `group`;
/// the chosen one is pushed onto the queue.
pub(crate) fn menu_items(
    ui: &mut egui::Ui,
    state: &mut AppState,
    items: &[(bool, &str, crate::bindings::Action)],
    group: usize,
) {
    for (k, (enabled, text, action)) in items.iter().enumerate() {
        if k == group {
            ui.separator();
        }
        let label = format!("{text}    {}", crate::bindings::shortcut_text(action.clone()));
        if ui.add_enabled(*enabled, egui::Button::new(label)).clicked() {
            state.push(action.clone());
            ui.close();
        }
    }
}

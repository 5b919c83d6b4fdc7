//! The panels that dock (Groups, Clipping, Annotations, Cases, Branches, Sections,
//! Slices) and what the settings
//! keep of the dock; the dock itself is dock.rs.

use serde::{Deserialize, Serialize};

/// A panel that docks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PanelId {
    Groups,
    Clipping,
    Annotations,
    Cases,
    Branches,
    Sections,
    Slices,
}

impl PanelId {
    /// In the order they are stacked in the dock.
    pub const ALL: [PanelId; 7] = [
        PanelId::Groups,
        PanelId::Clipping,
        PanelId::Annotations,
        PanelId::Cases,
        PanelId::Branches,
        PanelId::Sections,
        PanelId::Slices,
    ];

    pub fn title(self) -> &'static str {
        match self {
            PanelId::Groups => "Groups",
            PanelId::Clipping => "Clipping plane",
            PanelId::Annotations => "Annotations",
            PanelId::Cases => "Cases",
            PanelId::Branches => "Branches",
            PanelId::Sections => "Sections",
            PanelId::Slices => "Slices",
        }
    }

    /// The width of the panel as a floating window, in points.
    pub(crate) fn window_width(self) -> f32 {
        match self {
            PanelId::Groups => 360.0,
            PanelId::Clipping => 320.0,
            PanelId::Annotations => 340.0,
            PanelId::Cases => 420.0,
            PanelId::Branches => 640.0,
            PanelId::Sections => 560.0,
            PanelId::Slices => 420.0,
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

pub(crate) const DEFAULT_WIDTH: f32 = 380.0;
/// The widths the dock may be dragged to, in points.
pub(crate) const WIDTHS: std::ops::RangeInclusive<f32> = 240.0..=900.0;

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

//! The registry: every feature of the viewer, in one list.

use crate::feature::Feature;
use crate::panels::PanelId;

/// The registry: the struct of every feature, and the one list of them in the order given (the
/// order Esc cancels their work in, and the order they add to a menu in).
macro_rules! registry {
    ($($(#[$doc:meta])* $field:ident: $ty:ty,)*) => {
        /// Every feature of the viewer.
        #[derive(Default)]
        pub struct Features {
            $($(#[$doc])* pub $field: $ty,)*
        }

        impl Features {
            pub fn all_mut(&mut self) -> Vec<&mut dyn Feature> {
                vec![$(&mut self.$field),*]
            }

            pub fn all(&self) -> Vec<&dyn Feature> {
                vec![$(&self.$field),*]
            }
        }
    };
}

// A new feature is one line here (and its module).
registry! {
    /// Landmarks, measurements and saved views (Mark menu, the Annotations panel).
    annotations: crate::annotations::Annotations,
    /// The centrelines of the model on screen, and how they are shown (the Branches panel).
    anatomy: crate::anatomy::Anatomy,
    /// The sections along a branch, plotted (the Sections panel).
    sections: crate::sections::Sections,
    /// A volume's slices (the Slices panel).
    slices: crate::slices::Slices,
    /// Colour by value (View > Colour by).
    colouring: crate::colour::Colouring,
    /// How each group is shown (the Groups panel).
    groups: crate::groups::Groups,
    /// The clipping plane (the Clipping panel).
    clipping: crate::clipping::Clipping,
    /// The case library (the Cases panel; Mark menu).
    cases: crate::cases::Cases,
    /// File > Compare with…: colours a comparison by its distances once it is shown.
    compare: crate::compare::Comparison,
}

impl Features {
    /// The feature that draws `panel`.
    pub fn with_panel(&mut self, panel: PanelId) -> Option<&mut dyn Feature> {
        self.all_mut().into_iter().find(|f| f.panel() == Some(panel))
    }

    pub fn panel_open(&self, panel: PanelId) -> bool {
        self.all().iter().any(|f| f.panel() == Some(panel) && f.panel_open())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feature::Menu;

    #[test]
    fn every_panel_is_drawn_by_one_feature_and_every_feature_menu_has_entries() {
        let mut features = Features::default();
        for panel in PanelId::ALL {
            let drawing = features.all().iter().filter(|f| f.panel() == Some(panel)).count();
            assert_eq!(drawing, 1, "{panel:?} is drawn by {drawing} features");
            let f = features.with_panel(panel).unwrap();
            f.set_panel_open(true);
            // The branch list opens once there are branches; the others at once.
            assert_eq!(features.panel_open(panel), panel != PanelId::Branches, "{panel:?}");
        }
        for menu in [Menu::Anatomy, Menu::Mark] {
            let adding = features.all().iter().filter(|f| f.menus().contains(&menu)).count();
            assert!(adding >= 1, "{menu:?}");
        }
    }
}

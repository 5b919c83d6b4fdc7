//! What the annotations ask of the app: a saved view kept with the camera and display settings
//! and, once the full picture is on screen, its thumbnail; a saved view restored into the camera.
//! The panel itself is annotations_panel.rs.

use vena_cases::SavedView;

use crate::app::VenaApp;
use crate::thumbnails::thumbnail;

impl VenaApp {
    /// Keeps the current view as a named saved view; its thumbnail follows once the full picture
    /// is on screen.
    pub fn save_view(&mut self, name: Option<String>) {
        let Some(scene) = &self.state.scene else { return };
        let name = name.unwrap_or_else(|| format!("View {}", self.features.annotations.views.len() + 1));
        let state = crate::view_state::state(scene, &self.state.settings.render);
        self.features.annotations.views.push(SavedView { name, state, thumbnail: None });
        self.features.annotations.unsaved = true;
        self.thumbnail_pending = Some(self.features.annotations.views.len() - 1);
    }

    /// Restores saved view `k`: camera, projection, model turn and display settings.
    pub fn restore_view(&mut self, k: usize) {
        self.features.annotations.restore_view(k, &mut self.state);
    }

    /// The view's finished picture as a thumbnail, when one is wanted and the picture is there.
    pub(crate) fn capture_thumbnail(&mut self) -> Option<Vec<u8>> {
        let (Some(view), Some(model), Some(scene)) = (&self.view, self.state.models.shown(), &self.state.scene) else {
            return None;
        };
        let options = self.frame_options(scene, model);
        let picture = view.read_full(model, scene, &options, self.view_size)?.ok()?;
        thumbnail(&picture)
    }

    pub(crate) fn thumbnails_step(&mut self) {
        let Some(k) = self.thumbnail_pending else { return };
        if let Some(png) = self.capture_thumbnail() {
            if let Some(v) = self.features.annotations.views.get_mut(k) {
                v.thumbnail = Some(png);
            }
            self.thumbnail_pending = None;
        }
    }
}

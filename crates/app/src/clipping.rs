//! The clipping plane (View > Clipping plane…, X): cuts the model on screen so that the inside of
//! a vessel or aneurysm shows, the cut of a closed model filled. The plane is across an axis of the
//! model or facing the view, moved along its normal by a slider or by Ctrl+drag in the view.

use glam::Vec3;
use vena_mesh::Bounds;
use vena_render::ClipPlane;

use crate::scene::Scene;

#[derive(Clone)]
pub struct Clipping {
    pub on: bool,
    pub open: bool,
    /// Unit normal in model coordinates, towards the part that is kept.
    pub normal: Vec3,
    /// Where the plane is along the normal, from the model's centre: −1 and 1 are the model's
    /// extremes that way.
    pub offset: f32,
}

impl Default for Clipping {
    fn default() -> Self {
        // Cut the front half away: looking from the front, the inside shows.
        Clipping { on: false, open: false, normal: Vec3::NEG_Z, offset: 0.0 }
    }
}

impl Clipping {
    /// The plane for a model with `bounds`.
    pub fn plane(&self, bounds: &Bounds) -> Option<ClipPlane> {
        if !self.on || bounds.is_empty() {
            return None;
        }
        let n = self.normal.try_normalize().unwrap_or(Vec3::NEG_Z);
        let half = 0.5 * (bounds.max - bounds.min);
        let reach = half.x * n.x.abs() + half.y * n.y.abs() + half.z * n.z.abs();
        let point = bounds.center() + n * (self.offset * reach);
        Some(ClipPlane { point: point.to_array(), normal: n.to_array() })
    }

    /// Facing the viewer: the half nearer the camera is cut away.
    pub fn face_view(&mut self, scene: &Scene) {
        self.normal = (scene.model_rotation.inverse() * scene.camera.forward()).normalize_or(Vec3::NEG_Z);
        self.offset = 0.0;
    }

    /// Moves the plane by a drag of `dy` points over a view `height` points high.
    pub fn drag(&mut self, dy: f32, height: f32) {
        self.offset = (self.offset - 2.0 * dy / height.max(1.0)).clamp(-1.0, 1.0);
    }

    /// The panel: each change is asked for as an action.
    pub fn contents(&self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        use crate::bindings::Action;
        use crate::edit::Edit;
        let mut asked = Vec::new();
        let mut on = self.on;
        if ui.checkbox(&mut on, "Cut the model (X)").changed() {
            asked.push(Edit::ClipOn(on));
        }
        ui.horizontal(|ui| {
            ui.label("Across");
            for (label, n) in [("x", Vec3::X), ("y", Vec3::Y), ("z", Vec3::Z)] {
                if ui.selectable_label(self.normal == n || self.normal == -n, label).clicked() {
                    asked.extend([Edit::ClipPlane { normal: n.into(), offset: self.offset }, Edit::ClipOn(true)]);
                }
            }
            if let Some(scene) = &state.scene
                && ui.button("Facing the view").clicked()
            {
                let mut faced = self.clone();
                faced.face_view(scene);
                asked.extend([
                    Edit::ClipPlane { normal: faced.normal.into(), offset: faced.offset },
                    Edit::ClipOn(true),
                ]);
            }
            if ui.button("Flip").on_hover_text("Keep the other side").clicked() {
                asked.push(Edit::ClipPlane { normal: (-self.normal).into(), offset: -self.offset });
            }
        });
        let mut offset = self.offset;
        if ui.add(egui::Slider::new(&mut offset, -1.0..=1.0).text("position")).changed() {
            asked.push(Edit::ClipOffset(offset));
        }
        for edit in asked {
            state.push(Action::Set(edit));
        }
        ui.weak("Ctrl+drag up or down in the view moves the plane. A closed model's cut is filled.");
    }
}

/// The plane stays where it is across models; it has no work of its own.
impl crate::feature::Feature for Clipping {
    crate::feature::panel_shown_by!(crate::panels::PanelId::Clipping, open);

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        self.contents(ui, state);
    }
}

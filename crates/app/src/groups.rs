//! Per-group display (View > Groups…, G): each group of the model on screen (the file's groups,
//! the sample's vessels) shown or hidden, coloured or isolated, and "each group in its own colour"
//! with a key of their names. The choices belong to a model's groups: they are kept while the
//! groups stay the same (through subdivision levels) and start afresh with another model. Where
//! the groups come from (the file, the connected parts, the branches) is chosen here too, and the
//! app regroups the model to follow (`VenaApp::follow_grouping`, below).

use vena_render::{GroupStyle, Srgb, own_group_colour};

use crate::model::{Grouping, Model};

/// One group's choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    pub visible: bool,
    /// A colour the user picked for it.
    pub colour: Option<Srgb>,
    pub opacity: f32,
}

#[derive(Default)]
pub struct Groups {
    pub open: bool,
    /// The names of the groups the choices are for, and their triangle counts.
    names: Vec<(String, usize)>,
    /// The colours the file gives its groups (a segmentation's segment colours).
    file_colours: Vec<Option<[f32; 3]>>,
    pub choices: Vec<Choice>,
    /// Each group in its own colour (where none was picked for it).
    pub by_group: bool,
    /// The model last followed.
    seen: u64,
    /// Where the groups should come from (the model follows: see `VenaApp::follow_grouping`, in actions.rs).
    pub wanted: Grouping,
    /// The grouping last asked of the models, so that one that failed is not asked again.
    pub asked: Option<Grouping>,
    /// The centrelines were started for grouping by branch.
    pub computing: bool,
}

impl Groups {
    /// Takes up the groups of the model on screen: the same groups keep their choices; another
    /// model's start with every group shown, each in its own colour for the built-in sample.
    pub fn follow(&mut self, model: Option<&Model>) {
        let Some(model) = model.filter(|m| m.generation != self.seen) else { return };
        self.seen = model.generation;
        let same = self.names.len() == model.mesh.groups.len()
            && self.names.iter().zip(&model.mesh.groups).all(|((n, _), g)| *n == g.name);
        if same {
            // A subdivided level has the same groups with more triangles.
            for ((_, n), g) in self.names.iter_mut().zip(&model.mesh.groups) {
                *n = g.len();
            }
            return;
        }
        self.names = model.mesh.groups.iter().map(|g| (g.name.clone(), g.len())).collect();
        self.file_colours = model.mesh.groups.iter().map(|g| g.colour).collect();
        self.choices = vec![Choice { visible: true, colour: None, opacity: 1.0 }; self.names.len()];
        // The sample's vessels, a segmentation's labels and groups made from parts or branches
        // are told apart by colour from the start.
        let labels = model.path.as_deref().is_some_and(vena_volume::is_volume);
        self.by_group = (model.path.is_none() || labels || model.grouping != Grouping::File) && self.names.len() > 1;
        // A comparison's other surface is seen through.
        if let Some(choice) = model.compared.as_ref().and_then(|c| self.choices.get_mut(c.group)) {
            choice.opacity = crate::model::Compared::OPACITY;
        }
    }

    /// A new model starts with its file's groups.
    pub fn reset_grouping(&mut self) {
        self.wanted = Grouping::File;
        self.asked = Some(Grouping::File);
        self.computing = false;
    }

    /// What the renderer draws each group with (empty: every group as usual).
    pub fn styles(&self) -> Vec<GroupStyle> {
        let plain = self.choices.iter().all(|c| c.visible && c.colour.is_none() && c.opacity >= 1.0);
        if plain && !self.by_group {
            return Vec::new();
        }
        self.choices
            .iter()
            .enumerate()
            .map(|(k, c)| GroupStyle {
                visible: c.visible,
                colour: c.colour.or(self.by_group.then(|| self.automatic(k))),
                opacity: c.opacity,
            })
            .collect()
    }

    /// How many groups the model on screen has.
    pub fn count(&self) -> usize {
        self.names.len()
    }

    /// Shows only group `k`, or every group again when `k` is the only one shown.
    pub fn isolate(&mut self, k: usize) {
        let alone = self.choices.iter().enumerate().all(|(j, c)| c.visible == (j == k));
        for (j, c) in self.choices.iter_mut().enumerate() {
            c.visible = alone || j == k;
        }
    }

    pub fn show_all(&mut self, visible: bool) {
        for c in &mut self.choices {
            c.visible = visible;
        }
    }

    fn colour_of(&self, k: usize) -> Option<Srgb> {
        self.choices[k].colour.or(self.by_group.then(|| self.automatic(k)))
    }

    /// A group's own colour: the file's, else the categorical palette's.
    fn automatic(&self, k: usize) -> Srgb {
        own_group_colour(self.file_colours.get(k).copied().flatten(), k)
    }

    /// The panel; `model` is the colour of groups without one of their own.
    /// The panel: each change is asked for as an action.
    pub fn contents(&self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        use crate::bindings::Action;
        let model = state.settings.render.material.colour;
        let mut asked = Vec::new();
        ui.horizontal(|ui| {
            ui.label("Groups from");
            egui::ComboBox::from_id_salt("grouping").selected_text(self.wanted.label()).show_ui(ui, |ui| {
                for g in Grouping::ALL {
                    if ui.selectable_label(self.wanted == g, g.label()).clicked() {
                        asked.push(Action::GroupsFrom(g));
                    }
                }
            });
        });
        self.rows(ui, model, &mut asked);
        for action in asked {
            state.push(action);
        }
    }

    fn rows(&self, ui: &mut egui::Ui, model: Srgb, asked: &mut Vec<crate::bindings::Action>) {
        use crate::bindings::Action;
        use crate::edit::Edit;
        if self.names.is_empty() {
            ui.label("The model on screen has no groups.");
            return;
        }
        let mut by_group = self.by_group;
        if ui.checkbox(&mut by_group, "Each group in its own colour").changed() {
            asked.push(Action::Set(Edit::GroupColours(by_group)));
        }
        ui.horizontal(|ui| {
            if ui.button("Show all").clicked() {
                asked.push(Action::Set(Edit::AllGroups(true)));
            }
            if ui.button("Hide all").clicked() {
                asked.push(Action::Set(Edit::AllGroups(false)));
            }
            let n = self.names.len();
            ui.weak(if n == 1 { "1 group".to_owned() } else { format!("{n} groups") });
        });
        ui.separator();
        let row = ui.spacing().interact_size.y + 2.0;
        egui::ScrollArea::vertical().max_height(420.0).show_rows(ui, row, self.names.len(), |ui, rows| {
            for k in rows {
                ui.horizontal(|ui| {
                    let (name, triangles) = self.names[k].clone();
                    let mut c = self.choices[k];
                    ui.checkbox(&mut c.visible, "").on_hover_text("Show or hide");
                    let mut rgb = self.colour_of(k).unwrap_or(model).0;
                    if ui.color_edit_button_srgb(&mut rgb).changed() {
                        c.colour = Some(Srgb(rgb));
                    }
                    if c.colour.is_some()
                        && ui.small_button("×").on_hover_text("Back to the automatic colour").clicked()
                    {
                        c.colour = None;
                    }
                    ui.add(egui::DragValue::new(&mut c.opacity).range(0.0..=1.0).speed(0.01))
                        .on_hover_text("Opacity: 1 opaque, less to see through it");
                    if c != self.choices[k] {
                        let Choice { visible, colour, opacity } = c;
                        asked.push(Action::Set(Edit::Group { k, visible, colour, opacity }));
                    }
                    if ui.small_button("Isolate").on_hover_text("Show only this group (again: show all)").clicked() {
                        asked.push(Action::Set(Edit::IsolateGroup(k)));
                    }
                    ui.label(name).on_hover_text(format!("{triangles} triangles"));
                });
            }
        });
    }

    /// The key of group colours at the top left of the view, when each group has its own.
    pub fn key(&self, painter: &egui::Painter, rect: egui::Rect) {
        if !self.by_group || self.names.len() < 2 {
            return;
        }
        const MAX: usize = 16;
        let font = egui::FontId::proportional(12.0);
        let shown: Vec<usize> = (0..self.names.len()).filter(|&k| self.choices[k].visible).collect();
        let rows = shown.len().min(MAX) + usize::from(shown.len() > MAX);
        let line = 16.0;
        let origin = rect.left_top() + egui::vec2(12.0, 12.0);
        let width = shown
            .iter()
            .take(MAX)
            .map(|&k| painter.layout_no_wrap(self.names[k].0.clone(), font.clone(), egui::Color32::WHITE).size().x)
            .fold(0.0f32, f32::max)
            + 30.0;
        let frame = egui::Rect::from_min_size(
            origin - egui::vec2(6.0, 6.0),
            egui::vec2(width + 12.0, rows as f32 * line + 10.0),
        );
        painter.rect_filled(frame, 4.0, egui::Color32::from_black_alpha(170));
        for (i, &k) in shown.iter().take(MAX).enumerate() {
            let y = origin.y + i as f32 * line;
            let [r, g, b] = self.colour_of(k).map_or([200; 3], |c| c.0);
            let swatch = egui::Rect::from_min_size(egui::pos2(origin.x, y + 2.0), egui::vec2(18.0, 11.0));
            painter.rect_filled(swatch, 2.0, egui::Color32::from_rgb(r, g, b));
            painter.text(
                egui::pos2(origin.x + 26.0, y),
                egui::Align2::LEFT_TOP,
                &self.names[k].0,
                font.clone(),
                egui::Color32::WHITE,
            );
        }
        if shown.len() > MAX {
            painter.text(
                egui::pos2(origin.x, origin.y + MAX as f32 * line),
                egui::Align2::LEFT_TOP,
                format!("… and {} more (View > Groups…)", shown.len() - MAX),
                font,
                egui::Color32::LIGHT_GRAY,
            );
        }
    }
}

impl crate::feature::Feature for Groups {
    fn model_opened(&mut self) {
        self.reset_grouping();
    }

    fn poll(&mut self, state: &mut crate::AppState, _ctx: &egui::Context) {
        self.follow(state.models.shown());
    }

    crate::feature::panel_shown_by!(crate::panels::PanelId::Groups, open);

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        self.contents(ui, state);
    }
}

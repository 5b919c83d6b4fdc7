//! The Anatomy menu's state: the vessel centrelines of the model on screen, computed in a worker
//! (with progress and cancel), drawn over the 3D view as lines with the ends and bifurcations
//! marked and a readout of the centreline point under the cursor, the surface coloured by branch,
//! and the list of branches and bifurcations with their measurements.

use std::sync::Arc;

use glam::Vec3;
use vena_anatomy::{Centrelines, EndKind, Node};
use vena_render::OverlaySegment;

use crate::loader::{Job, JobError};
use crate::model::Event;
use crate::model::Model;
use crate::scene::Scene;

/// A branch's colour: the categorical colours the surface is coloured by branch with.
pub fn branch_colour(branch: usize) -> egui::Color32 {
    let [r, g, b] = vena_render::CATEGORICAL[branch % vena_render::CATEGORICAL.len()];
    egui::Color32::from_rgb(r, g, b)
}

/// Centrelines of one model.
pub struct Computed {
    /// The shape of the model they were computed for (see [`Model::shape`]).
    pub shape: u64,
    pub centrelines: Arc<Centrelines>,
    pub seconds: f32,
}

/// What is known of one model's centrelines.
pub enum Known {
    Done(Arc<Centrelines>),
    /// Being computed.
    Coming,
    No,
}

#[derive(Default)]
pub struct Anatomy {
    /// The computation running, and the model it is for.
    job: Option<(u64, Job<Computed>)>,
    pub result: Option<Computed>,
    /// Draw the centrelines over the view.
    pub show: bool,
    /// Mark the ends and bifurcations.
    pub marks: bool,
    pub list_open: bool,
    /// What the model's lengths are in, for the readout and the list.
    units: vena_mesh::units::Units,
}

impl Anatomy {
    /// Starts computing the centrelines of `model` (a running computation is cancelled).
    pub fn compute(&mut self, model: &Model, ctx: &egui::Context) {
        self.cancel();
        let mesh = model.mesh.clone();
        let shape = model.shape;
        self.units = model.units;
        self.show = true;
        self.job = Some((
            shape,
            Job::spawn("the centrelines", "Finding ends", ctx.clone(), move |cancel, progress| {
                let started = std::time::Instant::now();
                let options = vena_anatomy::Options {
                    cancel,
                    progress: vena_mesh::Progress::new(move |stage, f| {
                        progress.report(&crate::bindings::capitalised(stage), f)
                    }),
                    ..vena_anatomy::Options::default()
                };
                let centrelines = vena_anatomy::centrelines(&mesh, &options).map_err(|e| match e {
                    vena_anatomy::AnatomyError::Cancelled => JobError::Cancelled,
                    e => JobError::within(e, "No centrelines: ", "."),
                })?;
                let seconds = started.elapsed().as_secs_f32();
                Ok(Computed { shape, centrelines: Arc::new(centrelines), seconds })
            }),
        ));
    }

    /// Cancels a computation; whether there was one.
    pub fn cancel(&mut self) -> bool {
        crate::loader::cancel_kept(&mut self.job)
    }

    /// Forgets the centrelines (another model was opened).
    pub fn clear(&mut self) {
        self.cancel();
        self.result = None;
    }

    pub fn job(&self) -> Option<(&str, (String, f32))> {
        self.job.as_ref().map(|(_, j)| (j.label(), j.progress()))
    }

    /// The centrelines of the models of `shape`, as far as they are known.
    pub fn of(&self, shape: u64) -> Known {
        match (&self.result, &self.job) {
            (Some(r), _) if r.shape == shape => Known::Done(r.centrelines.clone()),
            (_, Some((g, _))) if *g == shape => Known::Coming,
            _ => Known::No,
        }
    }

    /// What finished since the last poll.
    pub fn finished(&mut self) -> Vec<Event> {
        let Some(outcome) = self.job.as_ref().and_then(|(_, j)| j.poll()) else { return Vec::new() };
        self.job = None;
        match outcome {
            Ok(computed) => {
                let c = &computed.centrelines;
                let mut events = vec![Event::Notice(format!(
                    "Centrelines: {} ends, {} branches, {} bifurcations ({:.2} s)",
                    c.ends.len(),
                    c.branches.len(),
                    c.bifurcations.len(),
                    computed.seconds
                ))];
                events.extend(c.warnings.iter().map(|w| Event::Notice(format!("Centrelines: {w}"))));
                self.result = Some(computed);
                events
            }
            Err(JobError::Cancelled) => Vec::new(),
            Err(e @ JobError::Failed(_)) => vec![Event::Error(e.to_string())],
        }
    }

    /// The centrelines and the end and bifurcation marks as lines and dots that the renderer
    /// draws in each eye (stereo), as [`Self::paint`] draws them in 2-D; `ppp` is pixels per point.
    /// The labels and the hover readout are left out: text drawn once would stand at the screen
    /// in one eye only.
    pub fn overlay(&self, by_branch: bool, ppp: f32, out: &mut Vec<OverlaySegment>) {
        let Some(result) = &self.result else { return };
        let c = &result.centrelines;
        if self.show {
            for (b, branch) in c.branches.iter().enumerate() {
                let colour = if by_branch { egui::Color32::WHITE } else { branch_colour(b) };
                for w in branch.points.windows(2) {
                    let (a, z) = (Vec3::from(w[0]), Vec3::from(w[1]));
                    out.push(OverlaySegment::line(a, z, [0, 0, 0, 160], 3.0 * ppp));
                    out.push(OverlaySegment::line(a, z, colour.to_srgba_unmultiplied(), 1.6 * ppp));
                }
            }
        }
        if self.marks {
            for (i, e) in c.ends.iter().enumerate() {
                let (fill, r) = if i == c.source { ([0, 200, 90, 255], 6.0) } else { ([60, 140, 255, 255], 4.5) };
                out.push(OverlaySegment::dot(Vec3::from(e.position), [0, 0, 0, 255], (2.0 * r + 2.0) * ppp));
                out.push(OverlaySegment::dot(Vec3::from(e.position), fill, 2.0 * r * ppp));
            }
            for f in &c.bifurcations {
                out.push(OverlaySegment::dot(Vec3::from(f.position), [255, 120, 40, 255], 9.0 * ppp));
            }
        }
    }

    /// Draws the centrelines over the view (over the surface, as in an X-ray), and the readout of
    /// the centreline point nearest `hover`.
    /// `by_branch`: the surface shows the branch colours, so the lines are white.
    pub fn paint(
        &self,
        painter: &egui::Painter,
        rect: egui::Rect,
        scene: &Scene,
        hover: Option<egui::Pos2>,
        by_branch: bool,
    ) {
        let Some(result) = &self.result else { return };
        if !self.show && !self.marks {
            return;
        }
        let c = &result.centrelines;
        let aspect = rect.width().max(1.0) / rect.height().max(1.0);
        let to_screen = |p: [f32; 3]| {
            let ndc = scene.project(Vec3::from(p), aspect);
            (ndc.z > 0.0 && ndc.z < 1.0 && ndc.x.is_finite()).then(|| {
                egui::pos2(
                    rect.min.x + (ndc.x + 1.0) * 0.5 * rect.width(),
                    rect.min.y + (1.0 - ndc.y) * 0.5 * rect.height(),
                )
            })
        };
        let mut nearest: Option<(f32, usize, usize, egui::Pos2)> = None;
        for (b, branch) in c.branches.iter().enumerate() {
            let colour = if by_branch { egui::Color32::WHITE } else { branch_colour(b) };
            let screen: Vec<Option<egui::Pos2>> = branch.points.iter().map(|&p| to_screen(p)).collect();
            if self.show {
                for w in screen.windows(2) {
                    if let [Some(a), Some(b)] = w {
                        painter.line_segment([*a, *b], egui::Stroke::new(3.0, egui::Color32::from_black_alpha(160)));
                        painter.line_segment([*a, *b], egui::Stroke::new(1.6, colour));
                    }
                }
            }
            if let Some(h) = hover {
                for (k, s) in screen.iter().enumerate() {
                    if let Some(s) = s {
                        let d = s.distance(h);
                        if d < 10.0 && nearest.is_none_or(|(best, ..)| d < best) {
                            nearest = Some((d, b, k, *s));
                        }
                    }
                }
            }
        }
        if self.marks {
            let font = egui::FontId::proportional(12.0);
            for (i, e) in c.ends.iter().enumerate() {
                if let Some(s) = to_screen(e.position) {
                    let (fill, r) = if i == c.source {
                        (egui::Color32::from_rgb(0, 200, 90), 6.0)
                    } else {
                        (egui::Color32::from_rgb(60, 140, 255), 4.5)
                    };
                    painter.circle(s, r, fill, egui::Stroke::new(1.0, egui::Color32::BLACK));
                    let kind = match e.kind {
                        EndKind::Open => "open end",
                        EndKind::Cap => "cap",
                        EndKind::Tip => "tip",
                        EndKind::Given => "given end",
                    };
                    let what = if i == c.source { format!("E{i} (source, {kind})") } else { format!("E{i}") };
                    painter.text(
                        s + egui::vec2(7.0, -7.0),
                        egui::Align2::LEFT_BOTTOM,
                        what,
                        font.clone(),
                        egui::Color32::WHITE,
                    );
                }
            }
            for (i, f) in c.bifurcations.iter().enumerate() {
                if let Some(s) = to_screen(f.position) {
                    let r = egui::Rect::from_center_size(s, egui::vec2(8.0, 8.0));
                    painter.rect_filled(r, 1.0, egui::Color32::from_rgb(255, 120, 40));
                    painter.text(
                        s + egui::vec2(7.0, 7.0),
                        egui::Align2::LEFT_TOP,
                        format!("B{i}"),
                        font.clone(),
                        egui::Color32::WHITE,
                    );
                }
            }
        }
        if let Some((_, b, k, s)) = nearest {
            let branch = &c.branches[b];
            let mm = self.units.length();
            let text = format!(
                "branch {b}\ninscribed radius {:.3} {mm}\nequivalent radius {}\n{:.2} {mm} from the source",
                branch.inscribed[k],
                if branch.equivalent[k].is_finite() {
                    format!("{:.3} {mm}", branch.equivalent[k])
                } else {
                    "(section not closed)".to_owned()
                },
                branch.from_source[k]
            );
            painter.circle_stroke(s, 5.0, egui::Stroke::new(2.0, egui::Color32::WHITE));
            let galley = painter.layout_no_wrap(text, egui::FontId::proportional(13.0), egui::Color32::WHITE);
            let at = s + egui::vec2(12.0, 12.0);
            let frame = egui::Rect::from_min_size(at, galley.size()).expand(4.0);
            painter.rect_filled(frame, 3.0, egui::Color32::from_black_alpha(200));
            painter.galley(at, galley, egui::Color32::WHITE);
        }
    }

    /// The branches and bifurcations with their measurements; a click on a least or greatest
    /// radius takes the camera there.
    pub fn list_contents(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        let Some(result) = &self.result else { return };
        let c = result.centrelines.clone();
        ui.label(format!(
            "{} ends (source: end {}), {} branches, {} bifurcations. Lengths and radii in {}.",
            c.ends.len(),
            c.source,
            c.branches.len(),
            c.bifurcations.len(),
            match self.units.unknown_note() {
                None => self.units.length(),
                Some(_) => "model units (the file does not say what they are)",
            }
        ));
        egui::ScrollArea::vertical().max_height(420.0).show(ui, |ui| {
            egui::Grid::new("branches").striped(true).show(ui, |ui| {
                for h in [
                    "",
                    "branch",
                    "from, to",
                    "length",
                    "tortuosity",
                    "inscribed r (mean, min–max)",
                    "equivalent r (mean, min–max)",
                    "",
                ] {
                    ui.strong(h);
                }
                ui.end_row();
                let node = |n: Node| match n {
                    Node::End(e) => format!("E{e}"),
                    Node::Bifurcation(b) => format!("B{b}"),
                };
                for (i, b) in c.branches.iter().enumerate() {
                    let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
                    ui.painter().rect_filled(rect, 2.0, branch_colour(i));
                    ui.label(format!("{i}"));
                    ui.label(format!("{}, {}", node(b.start), node(b.stop)));
                    ui.label(format!("{:.2}", b.length));
                    ui.label(format!("{:.3}", b.tortuosity));
                    for range in [b.inscribed_radius, b.equivalent_radius] {
                        let Some(r) = range else {
                            ui.label("–").on_hover_text(
                                "Too short: nothing is left between the zones of its ends and bifurcations (docs/user/04-centrelines.md)",
                            );
                            continue;
                        };
                        ui.horizontal(|ui| {
                            ui.spacing_mut().item_spacing.x = 2.0;
                            ui.label(format!("{:.3} (", r.mean));
                            for (value, at, what) in [(r.min, r.min_at, "least"), (r.max, r.max_at, "greatest")] {
                                let go = ui
                                    .link(format!("{value:.3}"))
                                    .on_hover_text(format!("The {what}, {at:.2} along the branch: click to look there"));
                                if go.clicked() {
                                    state.push(crate::bindings::Action::GoToBranch { branch: i, at });
                                }
                                if what == "least" {
                                    ui.label("–");
                                }
                            }
                            ui.label(")");
                        });
                    }
                    let plot = ui.link("sections").on_hover_text(format!(
                        "Plot branch {i}'s area and diameters along it, with its narrowest section ({})",
                        crate::bindings::shortcut_text(crate::bindings::Action::SectionsPanel)
                    ));
                    if plot.clicked() {
                        state.push(crate::bindings::Action::SectionsOf(i));
                    }
                    ui.end_row();
                }
            });
            ui.separator();
            for (i, f) in c.bifurcations.iter().enumerate() {
                let angles: Vec<String> =
                    f.between_daughters.iter().map(|a| format!("{} and {}: {:.1}°", a.a, a.b, a.degrees)).collect();
                let turns: Vec<String> =
                    f.from_parent.iter().map(|a| format!("{}: {:.1}°", a.branch, a.degrees)).collect();
                ui.label(format!(
                    "B{i}: radius {:.3} {}; between daughters {}; turn from the parent {}",
                    f.radius,
                    self.units.length(),
                    angles.join(", "),
                    if turns.is_empty() { "–".to_owned() } else { turns.join(", ") }
                ));
            }
        });
    }
}

impl crate::feature::Feature for Anatomy {
    fn model_opened(&mut self) {
        self.clear();
    }

    fn working(&self) -> Option<crate::feature::Working> {
        self.job().map(|(label, progress)| crate::feature::Working::of(label, progress, true))
    }

    fn cancel(&mut self) -> bool {
        Anatomy::cancel(self)
    }

    fn poll(&mut self, state: &mut crate::AppState, _ctx: &egui::Context) {
        state.report(self.finished());
    }

    fn panel(&self) -> Option<crate::panels::PanelId> {
        Some(crate::panels::PanelId::Branches)
    }

    /// The branch list shows once there are branches to list.
    fn panel_open(&self) -> bool {
        self.list_open && self.result.is_some()
    }

    fn set_panel_open(&mut self, open: bool) {
        self.list_open = open;
    }

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        self.list_contents(ui, state);
    }

    fn menus(&self) -> &'static [crate::feature::Menu] {
        &[crate::feature::Menu::Anatomy]
    }

    fn menu_ui(&mut self, _menu: crate::feature::Menu, ui: &mut egui::Ui, state: &mut crate::AppState) {
        use crate::bindings::Action;
        let current = match (&self.result, state.models.shown()) {
            (Some(r), Some(m)) => r.shape == m.shape,
            _ => false,
        };
        if ui.button(Action::ComputeCentrelines.label()).clicked() {
            state.push(Action::ComputeCentrelines);
            ui.close();
        }
        if !current && self.result.is_some() {
            ui.label("(computed for another level of this model)");
        }
        ui.separator();
        let hint = |a: Action| format!("{}  ({})", a.label(), crate::bindings::shortcut_text(a));
        ui.add_enabled_ui(self.result.is_some(), |ui| {
            let (mut show, mut marks) = (self.show, self.marks);
            if ui.checkbox(&mut show, "Show the centrelines").on_hover_text(hint(Action::Centrelines)).changed() {
                state.push(Action::Set(crate::edit::Edit::ShowCentrelines(show)));
            }
            let marked = ui.checkbox(&mut marks, "Mark the ends and bifurcations");
            if marked.on_hover_text(hint(Action::CentrelineMarks)).changed() {
                state.push(Action::Set(crate::edit::Edit::MarkCentrelineEnds(marks)));
            }
            let branches =
                format!("Branches and bifurcations…    {}", crate::bindings::shortcut_text(Action::BranchList));
            if ui.button(branches).clicked() {
                state.push(Action::ShowPanel(crate::panels::PanelId::Branches));
                ui.close();
            }
        });
    }
}

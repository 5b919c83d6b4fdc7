//! The Sections panel: the lumen cut across the centreline at steps along one branch (vena-measure's
//! `along`, as `vena sections` takes them), in a worker, plotted as area and diameters against the
//! distance along the branch (egui_plot). The section under the plot's cursor is drawn on the model,
//! a click on the plot looks along the vessel there, and the narrowest section, the healthy ones it
//! is measured against and the stenosis are marked.

use std::sync::Arc;

use egui_plot::{Line, LineStyle, Plot, PlotPoints, Points, Span, VLine};
use glam::Vec3;
use vena_anatomy::{Centrelines, Over};
use vena_measure::along::{self, Along, Stenosis};
use vena_measure::{Picker, Surface};
use vena_render::OverlaySegment;

use crate::bindings::Action;
use crate::loader::{Job, JobError};
use crate::model::Model;
use crate::scene::Scene;

/// What the sections were taken for: the surface's shape, the centrelines (by identity) and the
/// branch. Another of any of them takes them again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Key {
    shape: u64,
    centrelines: usize,
    branch: usize,
}

/// The surface and its closest-point hierarchy, kept for the next branch of the same shape.
struct Cutter {
    shape: u64,
    surface: Surface,
    picker: Picker,
}

/// One branch's sections.
pub struct Taken {
    key: Key,
    pub branch: usize,
    pub sections: Vec<Along>,
    pub stenosis: Option<Stenosis>,
    /// The branch less its ends' and bifurcations' zones: where the stenosis is looked for.
    pub over: Option<Over>,
    cutter: Arc<Cutter>,
}

#[derive(Default)]
pub struct Sections {
    pub open: bool,
    /// The branch asked for.
    pub branch: usize,
    job: Option<(Key, Job<Taken>)>,
    pub taken: Option<Taken>,
    /// The section under the plot's cursor, and the one last clicked (indices into the sections).
    pub hovered: Option<usize>,
    pub chosen: Option<usize>,
    /// Where the diameters' plot was last drawn (tests point at it).
    pub plot_rect: Option<egui::Rect>,
    /// The centrelines the sections are taken across (the Anatomy feature's).
    centrelines: Option<Arc<Centrelines>>,
    units: vena_mesh::units::Units,
}

/// The colours of the marks, in the plot and on the model.
const NARROWEST: egui::Color32 = egui::Color32::from_rgb(230, 60, 60);
const HEALTHY: egui::Color32 = egui::Color32::from_rgb(70, 190, 110);
const HOVERED: egui::Color32 = egui::Color32::from_rgb(255, 220, 60);

impl Sections {
    /// Follows the centrelines and the model on screen: takes the chosen branch's sections in a
    /// worker when the panel is open and they are not taken for these yet (the app's glue calls
    /// it each frame, as the sections need another feature's centrelines).
    pub fn follow(&mut self, centrelines: Option<&Arc<Centrelines>>, model: Option<&Model>, ctx: &egui::Context) {
        self.centrelines = centrelines.cloned();
        let (true, Some(c), Some(model)) = (self.open, centrelines, model) else { return };
        if c.branches.is_empty() {
            return;
        }
        self.branch = self.branch.min(c.branches.len() - 1);
        let key = Key { shape: model.shape, centrelines: Arc::as_ptr(c) as usize, branch: self.branch };
        if self.taken.as_ref().is_some_and(|t| t.key == key) || self.job.as_ref().is_some_and(|(k, _)| *k == key) {
            return;
        }
        self.cancel();
        self.units = model.units;
        let cutter = self.taken.as_ref().map(|t| t.cutter.clone()).filter(|t| t.shape == model.shape);
        let (mesh, c) = (model.mesh.clone(), c.clone());
        let job = Job::spawn("the sections", "Taking sections", ctx.clone(), move |cancel, progress| {
            let cutter = match cutter {
                Some(c) => c,
                None => {
                    let failed = |e| JobError::within(e, "No sections: ", ".");
                    let surface = Surface::new(&mesh.positions, &mesh.triangles).map_err(failed)?;
                    let picker = Picker::new(&mesh.positions, &mesh.triangles).map_err(failed)?;
                    Arc::new(Cutter { shape: key.shape, surface, picker })
                }
            };
            let b = &c.branches[key.branch];
            let points: Vec<Vec3> = b.points.iter().map(|&p| Vec3::from(p)).collect();
            let length = b.length.max(f32::MIN_POSITIVE);
            let done = std::cell::Cell::new(0.0f32);
            // The inscribed radius is there at every point, where a section may not be.
            let sections = along::sections_along(
                &cutter.surface,
                &cutter.picker,
                &points,
                &b.inscribed,
                |r| {
                    done.set(done.get() + r / 5.0);
                    progress.report("Taking sections", (done.get() / length).min(1.0));
                    r / 5.0
                },
                || cancel.is_cancelled(),
            )
            .map_err(|e| match e {
                vena_measure::MeasureError::Cancelled => JobError::Cancelled,
                e => JobError::within(e, format!("No sections of branch {}: ", key.branch), "."),
            })?;
            let stenosis = b.over.and_then(|o| along::stenosis(&sections, o.from, o.to));
            Ok(Taken { key, branch: key.branch, sections, stenosis, over: b.over, cutter })
        });
        self.job = Some((key, job));
    }

    pub fn cancel(&mut self) -> bool {
        crate::loader::cancel_kept(&mut self.job)
    }

    /// Shows `branch`'s sections (the panel opens).
    pub fn show_branch(&mut self, branch: usize) {
        self.open = true;
        if branch != self.branch {
            self.branch = branch;
            self.hovered = None;
            self.chosen = None;
        }
    }

    /// The section `at` along the branch nearest it: its centre, direction and radius, for the
    /// camera to look along.
    pub fn place(&self, branch: usize, at: f32) -> Option<(Vec3, Vec3, f32)> {
        let t = self.taken.as_ref().filter(|t| t.branch == branch)?;
        let a = t.sections.iter().min_by(|a, b| (a.at - at).abs().total_cmp(&(b.at - at).abs()))?;
        Some((a.centre, a.direction, 0.5 * a.section.diameter))
    }

    /// The sections drawn on the model: the one under the plot's cursor (else the one clicked) and
    /// the narrowest, each as its loop of points with a colour.
    fn marked(&self) -> Vec<(&[Vec3], egui::Color32)> {
        let Some(t) = &self.taken else { return Vec::new() };
        let mut out = Vec::new();
        if let Some(s) = &t.stenosis
            && let Some(a) = t.sections.get(s.narrowest)
        {
            out.push((a.section.points.as_slice(), NARROWEST));
        }
        if let Some(a) = self.hovered.or(self.chosen).and_then(|k| t.sections.get(k)) {
            out.push((a.section.points.as_slice(), HOVERED));
        }
        out
    }

    /// Draws the marked sections over the view (over the surface, as the centrelines are).
    pub fn paint(&self, painter: &egui::Painter, rect: egui::Rect, scene: &Scene) {
        if !self.open {
            return;
        }
        let aspect = rect.width().max(1.0) / rect.height().max(1.0);
        let to_screen = |p: Vec3| {
            let ndc = scene.project(p, aspect);
            (ndc.z > 0.0 && ndc.z < 1.0 && ndc.x.is_finite()).then(|| {
                egui::pos2(
                    rect.min.x + (ndc.x + 1.0) * 0.5 * rect.width(),
                    rect.min.y + (1.0 - ndc.y) * 0.5 * rect.height(),
                )
            })
        };
        for (points, colour) in self.marked() {
            let screen: Vec<Option<egui::Pos2>> = points.iter().map(|&p| to_screen(p)).collect();
            for k in 0..screen.len() {
                if let (Some(a), Some(b)) = (screen[k], screen[(k + 1) % screen.len()]) {
                    painter.line_segment([a, b], egui::Stroke::new(4.0, egui::Color32::from_black_alpha(170)));
                    painter.line_segment([a, b], egui::Stroke::new(2.0, colour));
                }
            }
        }
    }

    /// The marked sections as lines the renderer draws in each eye (stereo).
    pub fn overlay(&self, ppp: f32, out: &mut Vec<OverlaySegment>) {
        if !self.open {
            return;
        }
        for (points, colour) in self.marked() {
            for k in 0..points.len() {
                let (a, b) = (points[k], points[(k + 1) % points.len()]);
                out.push(OverlaySegment::line(a, b, [0, 0, 0, 170], 4.0 * ppp));
                out.push(OverlaySegment::line(a, b, colour.to_srgba_unmultiplied(), 2.0 * ppp));
            }
        }
    }

    /// The panel: the branch chooser, the stenosis in words, and the two plots.
    fn contents(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState, centrelines: Option<&Centrelines>) {
        let Some(c) = centrelines else {
            ui.label("The sections are taken across the centrelines.");
            if ui.button(Action::ComputeCentrelines.label()).clicked() {
                state.push(Action::ComputeCentrelines);
            }
            return;
        };
        let (mm, mm2) = (self.units.length(), self.units.area());
        ui.horizontal(|ui| {
            ui.label("Branch");
            egui::ComboBox::from_id_salt("sections branch").selected_text(format!("{}", self.branch)).show_ui(
                ui,
                |ui| {
                    for (i, b) in c.branches.iter().enumerate() {
                        let text = egui::RichText::new(format!("{i}  ({:.1} {mm})", b.length))
                            .color(crate::anatomy::branch_colour(i));
                        if ui.selectable_label(i == self.branch, text).clicked() {
                            state.push(Action::SectionsOf(i));
                        }
                    }
                },
            );
            if let Some((what, (stage, f))) = self.job.as_ref().map(|(_, j)| (j.label(), j.progress())) {
                ui.add(egui::ProgressBar::new(f).desired_width(120.0).text(format!("{stage}: {what}")));
            }
        });
        let Some(t) = self.taken.as_ref().filter(|t| t.branch == self.branch) else { return };
        ui.label(summary(t, mm, mm2));
        if t.sections.is_empty() {
            return;
        }
        let point = |f: fn(&Along) -> f32| -> PlotPoints<'static> {
            t.sections.iter().map(|a| [f64::from(a.at), f64::from(f(a))]).collect()
        };
        let narrowest = t.stenosis.as_ref().and_then(|s| t.sections.get(s.narrowest));
        let healthy: Vec<&Along> = t
            .stenosis
            .as_ref()
            .and_then(|s| s.both_sides.as_ref().or(s.distal.as_ref()))
            .map(|r| r.sections.iter().filter_map(|&k| t.sections.get(k)).collect())
            .unwrap_or_default();
        let marked = self.hovered.or(self.chosen).and_then(|k| t.sections.get(k)).map(|a| a.at);
        let link = egui::Id::unique("sections plots");
        let mut pointer: Option<(f64, bool)> = None;
        let marks = |plot_ui: &mut egui_plot::PlotUi<'_>, y: fn(&Along) -> f32| {
            if let Some(o) = t.over {
                plot_ui.span(
                    Span::new("", f64::from(o.from)..=f64::from(o.to))
                        .fill(egui::Color32::from_white_alpha(22))
                        .border_width(0.0),
                );
            }
            if let Some(a) = narrowest {
                plot_ui.vline(VLine::new("narrowest", a.at).color(NARROWEST).style(LineStyle::dashed_dense()));
                plot_ui.points(
                    Points::new("narrowest", vec![[f64::from(a.at), f64::from(y(a))]]).color(NARROWEST).radius(4.0),
                );
            }
            if !healthy.is_empty() {
                let at: Vec<[f64; 2]> = healthy.iter().map(|a| [f64::from(a.at), f64::from(y(a))]).collect();
                plot_ui.points(Points::new("healthy reference", at).color(HEALTHY).radius(2.5));
            }
            if let Some(at) = marked {
                plot_ui.vline(VLine::new("shown on the model", at).color(HOVERED));
            }
        };
        let plot = |id: &str, y_label: String| {
            Plot::new(id.to_owned())
                .height(150.0)
                .x_grid_spacer(egui_plot::uniform_grid_spacer(nice_steps))
                .x_axis_label(format!("along the branch ({mm})"))
                .y_axis_label(y_label)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false])
                .allow_drag(false)
                .allow_scroll(false)
        };
        let area = plot("sections area", format!("area ({mm2})")).show(ui, |plot_ui| {
            plot_ui
                .line(Line::new(format!("area ({mm2})"), point(|a| a.section.area)).color(egui::Color32::LIGHT_BLUE));
            marks(plot_ui, |a| a.section.area);
            plot_ui.pointer_coordinate()
        });
        if area.response.hovered() {
            pointer = area.inner.map(|p| (p.x, area.response.clicked()));
        }
        let diameter = plot("sections diameter", format!("diameter ({mm})")).show(ui, |plot_ui| {
            plot_ui.line(Line::new("equivalent", point(|a| a.section.diameter)).color(egui::Color32::LIGHT_BLUE));
            plot_ui.line(
                Line::new("least calliper", point(|a| a.section.min_diameter))
                    .color(egui::Color32::GRAY)
                    .style(LineStyle::dashed_dense()),
            );
            plot_ui.line(
                Line::new("greatest calliper", point(|a| a.section.max_diameter))
                    .color(egui::Color32::GRAY)
                    .style(LineStyle::Dotted { spacing: 4.0 }),
            );
            marks(plot_ui, |a| a.section.diameter);
            plot_ui.pointer_coordinate()
        });
        self.plot_rect = Some(*diameter.transform.frame());
        if diameter.response.hovered() {
            pointer = diameter.inner.map(|p| (p.x, diameter.response.clicked()));
        }
        self.hovered = pointer.and_then(|(x, _)| nearest(&t.sections, x as f32));
        if let Some((x, true)) = pointer
            && let Some(k) = nearest(&t.sections, x as f32)
        {
            self.chosen = Some(k);
            state.push(Action::LookAlongSection { branch: t.branch, at: t.sections[k].at });
        }
        ui.horizontal_wrapped(|ui| {
            ui.spacing_mut().item_spacing.x = 4.0;
            for (colour, what) in [
                (egui::Color32::LIGHT_BLUE, "equivalent diameter and area;"),
                (egui::Color32::GRAY, "least (dashed) and greatest (dotted) calliper;"),
                (NARROWEST, "the narrowest;"),
                (HEALTHY, "the healthy sections it is measured against;"),
                (HOVERED, "the section shown on the model; the band: where the stenosis is looked for."),
            ] {
                let (rect, _) = ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
                ui.painter().rect_filled(rect, 2.0, colour);
                ui.label(what);
            }
        });
        ui.label("Hover the plots to see a section on the model; click to look along the vessel there.");
    }
}

/// Grid steps of 1, 2 or 5 × 10ⁿ, about four across the plot: egui_plot's own steps are powers of
/// ten, and a branch 60 mm long in a narrow panel got no label but 0.
fn nice_steps(input: egui_plot::GridInput) -> [f64; 3] {
    let (lo, hi) = input.bounds;
    let wanted = ((hi - lo).abs() / 4.0).max(1e-9);
    let power = 10f64.powf(wanted.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * power).find(|&s| s >= wanted).unwrap_or(10.0 * power);
    [step / 10.0, step / 2.0, step]
}

/// The section nearest `at` along the branch.
fn nearest(sections: &[Along], at: f32) -> Option<usize> {
    (0..sections.len()).min_by(|&a, &b| (sections[a].at - at).abs().total_cmp(&(sections[b].at - at).abs()))
}

/// The stenosis in words, with the sections it was measured against.
fn summary(t: &Taken, mm: &str, mm2: &str) -> String {
    let mut s = format!("{} sections", t.sections.len());
    if let Some(o) = t.over {
        s.push_str(&format!("; the stenosis is looked for from {:.2} to {:.2} {mm} along the branch", o.from, o.to));
    }
    let Some(st) = &t.stenosis else {
        s.push_str(". No stenosis is given: no section lies where the branch's statistics are taken.");
        return s;
    };
    s.push_str(&format!(
        ".\nNarrowest: {:.3} {mm} across ({:.3} {mm2}), {:.2} {mm} along.",
        st.diameter, st.area, st.at
    ));
    for (what, r) in [("distal to it (NASCET)", &st.distal), ("on both sides", &st.both_sides)] {
        match r {
            Some(r) => s.push_str(&format!(
                "\nAgainst the {} healthy sections {what}: {:.1} % of the diameter, {:.1} % of the area \
                 (reference {:.3} {mm}, {:.3} {mm2}).",
                r.sections.len(),
                r.diameter_reduction_percent,
                r.area_reduction_percent,
                r.diameter,
                r.area
            )),
            None => s.push_str(&format!("\nNo healthy sections {what}: no reduction is given against them.")),
        }
    }
    s
}

impl crate::feature::Feature for Sections {
    fn model_opened(&mut self) {
        self.cancel();
        self.taken = None;
        self.hovered = None;
        self.chosen = None;
        self.branch = 0;
    }

    fn poll(&mut self, state: &mut crate::AppState, _ctx: &egui::Context) {
        let Some(outcome) = self.job.as_ref().and_then(|(_, j)| j.poll()) else { return };
        self.job = None;
        match outcome {
            Ok(t) => {
                if self.taken.as_ref().is_none_or(|old| old.branch != t.branch) {
                    self.hovered = None;
                    self.chosen = None;
                }
                self.taken = Some(t);
            }
            Err(JobError::Cancelled) => {}
            Err(e @ JobError::Failed(_)) => state.errors.push(e.to_string()),
        }
    }

    fn working(&self) -> Option<crate::feature::Working> {
        self.job.as_ref().map(|(_, j)| crate::feature::Working::of(j.label(), j.progress(), true))
    }

    fn cancel(&mut self) -> bool {
        Sections::cancel(self)
    }

    crate::feature::panel_shown_by!(crate::panels::PanelId::Sections, open);

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        let centrelines = self.centrelines.clone();
        self.contents(ui, state, centrelines.as_deref());
    }

    fn menus(&self) -> &'static [crate::feature::Menu] {
        &[crate::feature::Menu::Anatomy]
    }

    fn menu_ui(&mut self, _menu: crate::feature::Menu, ui: &mut egui::Ui, state: &mut crate::AppState) {
        let text = format!("Sections along a branch…    {}", crate::bindings::shortcut_text(Action::SectionsPanel));
        if ui.button(text).on_hover_text(Action::SectionsPanel.label()).clicked() {
            state.push(Action::ShowPanel(crate::panels::PanelId::Sections));
            ui.close();
        }
    }
}

//! Marks on the model: landmarks placed by clicking on the surface (labelled, commented, dragged
//! along it), measurements (straight and along-surface distances, diameters, angles) and saved
//! views, with undo and redo. Picking goes through vena-measure's hierarchy, built in a worker for
//! the model on screen; distances along the surface and diameters are measured in workers too.
//! Points are kept in the model file's own coordinates.

use std::sync::Arc;

use glam::Vec3;
use vena_cases::{Landmark, Measurement, MeasurementKind, SavedView};
use vena_measure::{Hit, Picker, Ray, Surface, SurfacePoint};
use vena_render::OverlaySegment;

use crate::loader::{Job, JobError};
use crate::model::Event;
use crate::model::Model;
use crate::scene::Scene;
pub use crate::tool::Tool;

/// The hierarchy and edge structure of one model (by generation).
struct Geometry {
    generation: u64,
    picker: Arc<Picker>,
    surface: Arc<Surface>,
}

/// One state of the marks, for undo.
#[derive(Clone, PartialEq, Default)]
struct Snapshot {
    landmarks: Vec<Landmark>,
    measurements: Vec<Measurement>,
    shapes: Vec<Vec<Vec3>>,
}

#[derive(Default)]
pub struct Annotations {
    /// What the view draws, for picking (set each frame by the view).
    pub drawn: vena_render::VisibleSurface,
    pub tool: Tool,
    pub landmarks: Vec<Landmark>,
    pub measurements: Vec<Measurement>,
    /// What each measurement draws: its path along the surface, its section, its segments.
    shapes: Vec<Vec<Vec3>>,
    pub views: Vec<SavedView>,
    /// The selected landmark.
    pub selected: Option<usize>,
    /// Points clicked so far for the measurement being made.
    pub pending: Vec<Vec3>,
    geometry: Option<Geometry>,
    /// What the model's lengths are in: the unit its distances and diameters are kept with.
    units: vena_mesh::units::Units,
    geometry_job: Option<(u64, Job<Geometry>)>,
    measure_job: Option<Job<(Measurement, Vec<Vec3>)>>,
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
    /// The landmark being dragged along the surface, and the marks before the drag.
    dragging: Option<(usize, Snapshot)>,
    /// Changes since the case was last saved.
    pub unsaved: bool,
    pub open: bool,
    /// The panel's path for Slicer markups.
    pub markups_path: String,
    /// The saved views' thumbnails as textures.
    pub(crate) thumbnails: crate::thumbnails::Thumbnails,
}

impl Annotations {
    /// Starts building the model's hierarchy when it has none yet.
    pub fn follow(&mut self, model: Option<&Model>, ctx: &egui::Context) {
        let Some(model) = model else { return };
        self.units = model.units;
        let generation = model.generation;
        if self.geometry.as_ref().is_some_and(|g| g.generation == generation)
            || self.geometry_job.as_ref().is_some_and(|(g, _)| *g == generation)
        {
            return;
        }
        if let Some((_, old)) = self.geometry_job.take() {
            old.cancel();
        }
        let mesh = model.mesh.clone();
        let job = Job::spawn("picking", "Building the picking hierarchy", ctx.clone(), move |_, progress| {
            let fail = |e: vena_measure::MeasureError| JobError::within(e, "The surface cannot be picked: ", ".");
            let picker = Picker::new(&mesh.positions, &mesh.triangles).map_err(fail)?;
            progress.report("Numbering the edges", 0.5);
            let surface = Surface::new(&mesh.positions, &mesh.triangles).map_err(fail)?;
            Ok(Geometry { generation, picker: Arc::new(picker), surface: Arc::new(surface) })
        });
        self.geometry_job = Some((generation, job));
    }

    /// Whether picking works for `model` now.
    pub fn ready(&self, model: &Model) -> bool {
        self.geometry.as_ref().is_some_and(|g| g.generation == model.generation)
    }

    pub fn job(&self) -> Option<(&str, (String, f32))> {
        match (&self.measure_job, &self.geometry_job) {
            (Some(j), _) => Some((j.label(), j.progress())),
            (None, Some((_, j))) => Some((j.label(), j.progress())),
            (None, None) => None,
        }
    }

    /// What finished since the last poll.
    pub fn finished(&mut self) -> Vec<Event> {
        let mut events = Vec::new();
        if let Some(result) = self.geometry_job.as_ref().and_then(|(_, j)| j.poll()) {
            self.geometry_job = None;
            match result {
                // A large surface's hierarchy takes tens of milliseconds to free.
                Ok(g) => crate::models::drop_in_worker(self.geometry.replace(g)),
                Err(JobError::Cancelled) => {}
                Err(e) => events.push(Event::Error(e.to_string())),
            }
        }
        if let Some(result) = self.measure_job.as_ref().and_then(Job::poll) {
            self.measure_job = None;
            match result {
                Ok((m, shape)) => {
                    self.remember();
                    self.measurements.push(m);
                    self.shapes.push(shape);
                }
                Err(JobError::Cancelled) => {}
                Err(e) => events.push(Event::Error(e.to_string())),
            }
        }
        events
    }

    /// Cancels a measurement in progress (Esc); whether there was one.
    pub fn cancel(&mut self) -> bool {
        let had = self.measure_job.is_some() || !self.pending.is_empty();
        if let Some(j) = self.measure_job.take() {
            j.cancel();
        }
        self.pending.clear();
        had
    }

    /// The surface drawn under a point of the view (in points), in the model's coordinates: not
    /// on the clipped side, nor on a hidden or fully transparent group.
    pub fn pick(&self, scene: &Scene, rect: egui::Rect, at: egui::Pos2) -> Option<Hit> {
        let g = self.geometry.as_ref()?;
        g.picker.cast_where(&view_ray(scene, rect, at)?, |t, p| self.drawn.shows(t, p))
    }

    fn remember(&mut self) {
        self.undo.push(self.snapshot());
        self.redo.clear();
        self.unsaved = true;
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            landmarks: self.landmarks.clone(),
            measurements: self.measurements.clone(),
            shapes: self.shapes.clone(),
        }
    }

    fn restore(&mut self, s: Snapshot) {
        (self.landmarks, self.measurements, self.shapes) = (s.landmarks, s.measurements, s.shapes);
        self.selected = self.selected.filter(|&k| k < self.landmarks.len());
        self.unsaved = true;
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    pub fn undo(&mut self) {
        if let Some(s) = self.undo.pop() {
            self.redo.push(self.snapshot());
            self.restore(s);
        }
    }

    pub fn redo(&mut self) {
        if let Some(s) = self.redo.pop() {
            self.undo.push(self.snapshot());
            self.restore(s);
        }
    }

    /// Replaces the marks (a case was opened); undo starts afresh.
    pub fn set(&mut self, landmarks: Vec<Landmark>, measurements: Vec<Measurement>, views: Vec<SavedView>) {
        self.cancel();
        self.shapes = measurements.iter().map(|m| m.points.iter().map(|p| vec3(*p)).collect()).collect();
        (self.landmarks, self.measurements, self.views) = (landmarks, measurements, views);
        (self.undo, self.redo, self.selected, self.unsaved) = (Vec::new(), Vec::new(), None, false);
    }

    pub fn rename(&mut self, k: usize, label: String, comment: String) {
        if let Some(l) = self.landmarks.get(k)
            && (l.label != label || l.comment != comment)
        {
            self.remember();
            (self.landmarks[k].label, self.landmarks[k].comment) = (label, comment);
        }
    }

    pub fn delete_landmark(&mut self, k: usize) {
        if k < self.landmarks.len() {
            self.remember();
            self.landmarks.remove(k);
            self.selected = None;
        }
    }

    pub fn delete_measurement(&mut self, k: usize) {
        if k < self.measurements.len() {
            self.remember();
            self.measurements.remove(k);
            self.shapes.remove(k);
        }
    }

    /// Writes the landmarks as a Slicer point list in `space` (the model file's coordinate system).
    pub fn export_markups(&self, path: &std::path::Path, space: vena_cases::space::Space) -> Result<(), String> {
        let json = vena_cases::markups::landmarks_json(&self.landmarks, space);
        let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
        std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Adds the points and lines of a Slicer markups file; returns how many, and what was left out.
    pub fn import_markups(
        &mut self,
        path: &std::path::Path,
        space: vena_cases::space::Space,
    ) -> Result<String, String> {
        let got = vena_cases::markups::read(path, space)?;
        self.remember();
        let (points, lines) = (got.landmarks.len(), got.lines.len());
        self.landmarks.extend(got.landmarks);
        for m in got.lines {
            self.shapes.push(m.points.iter().map(|p| vec3(*p)).collect());
            self.measurements.push(m);
        }
        let skipped =
            if got.skipped.is_empty() { String::new() } else { format!("; left out: {}", got.skipped.join("; ")) };
        Ok(format!("Read {points} landmarks and {lines} lines from {}{skipped}", path.display()))
    }

    /// A label not in use yet: `prefix` and the next number.
    fn next_label(&self, prefix: &str) -> String {
        let used =
            |s: &str| self.landmarks.iter().any(|l| l.label == s) || self.measurements.iter().any(|m| m.label == s);
        (1..).map(|n| format!("{prefix}{n}")).find(|s| !used(s)).unwrap_or_default()
    }

    /// A click at `at` in the view with the current tool; `centrelines` give diameters their plane.
    pub fn click(
        &mut self,
        scene: &Scene,
        rect: egui::Rect,
        at: egui::Pos2,
        centrelines: Option<Arc<vena_anatomy::Centrelines>>,
        ctx: &egui::Context,
    ) -> Option<String> {
        if self.tool == Tool::Look {
            self.selected = self.landmark_at(scene, rect, at);
            return None;
        }
        if self.geometry.is_none() {
            return Some("The surface is still being prepared for picking: try again in a moment.".to_owned());
        }
        let hit = self.pick(scene, rect, at)?;
        if self.measure_job.is_some() {
            return Some("A measurement is being made: wait for it, or press Esc.".to_owned());
        }
        self.pending.push(hit.point);
        if self.pending.len() < self.tool.points() {
            return None;
        }
        let points: Vec<Vec3> = std::mem::take(&mut self.pending);
        match self.tool {
            Tool::Look => {}
            Tool::Landmark => {
                self.remember();
                let label = self.next_label("L");
                self.landmarks.push(Landmark { label, comment: String::new(), position: as_f64(hit.point), file: 0 });
                self.selected = Some(self.landmarks.len() - 1);
            }
            Tool::Distance => {
                self.remember();
                let m = measurement(
                    MeasurementKind::Distance,
                    self.next_label("D"),
                    (points[1] - points[0]).length(),
                    self.units.length(),
                    &points,
                );
                self.measurements.push(m);
                self.shapes.push(points);
            }
            Tool::Angle => {
                let Some(a) = vena_measure::angle_degrees(points[0], points[1], points[2]) else {
                    return Some("Two of the angle's points are the same.".to_owned());
                };
                self.remember();
                self.measurements.push(measurement(MeasurementKind::Angle, self.next_label("A"), a, "deg", &points));
                self.shapes.push(points);
            }
            Tool::SurfaceDistance | Tool::Diameter => {
                let g = self.geometry.as_ref()?;
                let (surface, picker, tool, units) = (g.surface.clone(), g.picker.clone(), self.tool, self.units);
                let label = self.next_label(if tool == Tool::Diameter { "Ø" } else { "S" });
                let what = if tool == Tool::Diameter { "the diameter" } else { "the distance along the surface" };
                self.measure_job = Some(Job::spawn(what, "Measuring", ctx.clone(), move |cancel, progress| {
                    let at = |p: Vec3| {
                        let h = picker.closest(p);
                        SurfacePoint { point: h.point, triangle: h.triangle }
                    };
                    let fail = |e: vena_measure::MeasureError| match e {
                        vena_measure::MeasureError::Cancelled => JobError::Cancelled,
                        e => JobError::within(e, "No measurement: ", "."),
                    };
                    if tool == Tool::SurfaceDistance {
                        let path =
                            vena_measure::surface_distance(&surface, at(points[0]), at(points[1]), &cancel, &progress)
                                .map_err(fail)?;
                        let m =
                            measurement(MeasurementKind::SurfaceDistance, label, path.length, units.length(), &points);
                        return Ok((m, path.points));
                    }
                    let p = at(points[0]);
                    let axis = centrelines.as_ref().and_then(|c| c.tangent_near(p.point)).map(|(tangent, _)| tangent);
                    let section = vena_measure::diameter_section(&surface, p, axis).map_err(fail)?;
                    let mut m =
                        measurement(MeasurementKind::Diameter, label, section.diameter, units.length(), &points);
                    m.comment = format!(
                        "narrowest {:.2}, widest {:.2} {}, area {:.2} {}",
                        section.min_diameter,
                        section.max_diameter,
                        units.length(),
                        section.area,
                        units.area()
                    );
                    let mut ring = section.points;
                    ring.push(ring[0]);
                    Ok((m, ring))
                }));
            }
        }
        None
    }

    /// The landmark drawn within a few points of `at`.
    fn landmark_at(&self, scene: &Scene, rect: egui::Rect, at: egui::Pos2) -> Option<usize> {
        self.landmarks
            .iter()
            .enumerate()
            .filter_map(|(k, l)| to_screen(scene, rect, vec3(l.position)).map(|s| (k, s.distance(at))))
            .filter(|&(_, d)| d < 8.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// A drag starting at `at`: takes it (returns true) when it starts on a landmark, which then
    /// follows the pointer along the surface.
    pub fn begin_drag(&mut self, scene: &Scene, rect: egui::Rect, at: egui::Pos2) -> bool {
        let Some(k) = self.landmark_at(scene, rect, at) else { return false };
        self.dragging = Some((k, self.snapshot()));
        self.selected = Some(k);
        true
    }

    pub fn drag_to(&mut self, scene: &Scene, rect: egui::Rect, at: egui::Pos2) {
        if let (Some(k), Some(hit)) = (self.dragging.as_ref().map(|d| d.0), self.pick(scene, rect, at)) {
            self.landmarks[k].position = as_f64(hit.point);
        }
    }

    /// Ends a drag; one that moved the landmark can be undone.
    pub fn end_drag(&mut self) {
        if let Some((_, before)) = self.dragging.take()
            && before.landmarks != self.landmarks
        {
            self.undo.push(before);
            self.redo.clear();
            self.unsaved = true;
        }
    }

    pub fn dragging(&self) -> bool {
        self.dragging.is_some()
    }

    /// The measurements, landmarks and points clicked so far as lines and dots that the renderer
    /// draws in each eye (stereo), as [`Self::paint`] draws them in 2-D but for their labels;
    /// `ppp` is pixels per point.
    pub fn overlay(&self, ppp: f32, out: &mut Vec<OverlaySegment>) {
        for shape in &self.shapes {
            for w in shape.windows(2) {
                out.push(OverlaySegment::line(w[0], w[1], [0, 0, 0, 170], 3.0 * ppp));
                out.push(OverlaySegment::line(w[0], w[1], [255, 210, 80, 255], 1.5 * ppp));
            }
        }
        for (k, l) in self.landmarks.iter().enumerate() {
            let selected = self.selected == Some(k);
            let colour = if selected { [80, 200, 255, 255] } else { [240, 80, 60, 255] };
            let r = if selected { 6.5 } else { 5.0 };
            out.push(OverlaySegment::dot(vec3(l.position), [255, 255, 255, 255], (2.0 * r + 3.0) * ppp));
            out.push(OverlaySegment::dot(vec3(l.position), colour, 2.0 * r * ppp));
        }
        for &p in &self.pending {
            out.push(OverlaySegment::dot(p, [0, 0, 0, 255], 10.0 * ppp));
            out.push(OverlaySegment::dot(p, [255, 210, 80, 255], 8.0 * ppp));
        }
    }

    /// Draws the landmarks, the measurements and the points clicked so far over the view.
    /// Marks hidden behind the surface are drawn faint.
    pub fn paint(&self, painter: &egui::Painter, rect: egui::Rect, scene: &Scene) {
        let visible = |p: Vec3| -> bool {
            let (Some(g), Some(ray)) =
                (&self.geometry, to_screen(scene, rect, p).and_then(|s| view_ray(scene, rect, s)))
            else {
                return true;
            };
            g.picker
                .cast_where(&ray, |t, q| self.drawn.shows(t, q))
                .is_none_or(|h| h.distance >= (p - ray.origin).length() - scene.radius * 2e-3)
        };
        let font = egui::FontId::proportional(13.0);
        let outline = egui::Stroke::new(3.0, egui::Color32::from_black_alpha(170));
        for (m, shape) in self.measurements.iter().zip(&self.shapes) {
            let colour = egui::Color32::from_rgb(255, 210, 80);
            let screen: Vec<Option<egui::Pos2>> = shape.iter().map(|&p| to_screen(scene, rect, p)).collect();
            for w in screen.windows(2) {
                if let [Some(a), Some(b)] = w {
                    painter.line_segment([*a, *b], outline);
                    painter.line_segment([*a, *b], egui::Stroke::new(1.5, colour));
                }
            }
            let anchor = if m.kind == MeasurementKind::Angle { screen.get(1) } else { screen.get(screen.len() / 2) };
            if let Some(Some(at)) = anchor {
                let text = format!("{} {}", m.label, value_text(m));
                painter.text(*at + egui::vec2(7.0, -7.0), egui::Align2::LEFT_BOTTOM, text, font.clone(), colour);
            }
        }
        for (k, l) in self.landmarks.iter().enumerate() {
            let p = vec3(l.position);
            let Some(s) = to_screen(scene, rect, p) else { continue };
            let shown = visible(p);
            let selected = self.selected == Some(k);
            let colour = match (selected, shown) {
                (true, _) => egui::Color32::from_rgb(80, 200, 255),
                (false, true) => egui::Color32::from_rgb(240, 80, 60),
                (false, false) => egui::Color32::from_rgba_unmultiplied(240, 80, 60, 90),
            };
            painter.circle(s, if selected { 6.5 } else { 5.0 }, colour, egui::Stroke::new(1.5, egui::Color32::WHITE));
            painter.text(s + egui::vec2(8.0, -6.0), egui::Align2::LEFT_BOTTOM, &l.label, font.clone(), colour);
        }
        for &p in &self.pending {
            if let Some(s) = to_screen(scene, rect, p) {
                painter.circle(
                    s,
                    4.0,
                    egui::Color32::from_rgb(255, 210, 80),
                    egui::Stroke::new(1.0, egui::Color32::BLACK),
                );
            }
        }
    }
}

fn as_f64(p: Vec3) -> [f64; 3] {
    p.to_array().map(f64::from)
}

fn measurement(kind: MeasurementKind, label: String, value: f32, unit: &str, points: &[Vec3]) -> Measurement {
    Measurement {
        kind,
        label,
        comment: String::new(),
        points: points.iter().map(|&p| as_f64(p)).collect(),
        value: f64::from(value),
        unit: unit.to_owned(),
        file: 0,
    }
}

/// How a measurement reads.
pub fn value_text(m: &Measurement) -> String {
    match m.kind {
        MeasurementKind::Angle => format!("{:.1}°", m.value),
        _ => format!("{:.2} {}", m.value, m.unit),
    }
}

fn vec3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// Where a model point is drawn in the view, if in front of the camera.
fn to_screen(scene: &Scene, rect: egui::Rect, p: Vec3) -> Option<egui::Pos2> {
    let aspect = rect.width().max(1.0) / rect.height().max(1.0);
    let ndc = scene.project(p, aspect);
    (ndc.z > 0.0 && ndc.z < 1.0 && ndc.x.is_finite()).then(|| {
        egui::pos2(rect.min.x + (ndc.x + 1.0) * 0.5 * rect.width(), rect.min.y + (1.0 - ndc.y) * 0.5 * rect.height())
    })
}

/// The ray through a point of the view, in the model's coordinates (through the centre camera
/// in stereo).
fn view_ray(scene: &Scene, rect: egui::Rect, at: egui::Pos2) -> Option<Ray> {
    let aspect = rect.width().max(1.0) / rect.height().max(1.0);
    let f = scene.frame(aspect);
    let x = (at.x - rect.left()) / rect.width().max(1.0) * 2.0 - 1.0;
    let y = 1.0 - (at.y - rect.top()) / rect.height().max(1.0) * 2.0;
    Ray::through_ndc(f.projection * f.view * scene.model_matrix(), x, y)
}

impl crate::feature::Feature for Annotations {
    fn working(&self) -> Option<crate::feature::Working> {
        self.job().map(|(label, progress)| crate::feature::Working::of(label, progress, true))
    }

    fn cancel(&mut self) -> bool {
        Annotations::cancel(self)
    }

    fn poll(&mut self, state: &mut crate::AppState, ctx: &egui::Context) {
        self.follow(state.models.shown(), ctx);
        state.report(self.finished());
    }

    crate::feature::panel_shown_by!(crate::panels::PanelId::Annotations, open);

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        self.panel_contents(ui, state);
    }
    fn menus(&self) -> &'static [crate::feature::Menu] {
        &[crate::feature::Menu::Mark]
    }

    /// The tools, undo and redo, saving the view, and the panel.
    fn menu_ui(&mut self, _menu: crate::feature::Menu, ui: &mut egui::Ui, state: &mut crate::AppState) {
        use crate::bindings::{Action, shortcut_text};
        for t in Tool::ALL {
            let key = shortcut_text(Action::Tool(t));
            if ui.radio(self.tool == t, format!("{}    {key}", t.label())).clicked() {
                state.push(Action::Tool(t));
                ui.close();
            }
        }
        ui.separator();
        let items = [
            (self.can_undo(), "Undo", Action::Undo),
            (self.can_redo(), "Redo", Action::Redo),
            (state.scene.is_some(), "Save this view", Action::SaveView),
            (true, "Annotations…", Action::AnnotationsPanel),
        ];
        crate::feature::menu_items(ui, state, &items, 2);
    }
}

//! The Slices panel: a grey-level volume's axial, coronal and sagittal slices (vena-volume's
//! `slice`), as every radiology viewer shows them, beside the 3D view: the wheel moves through a
//! plane's slices, a drag sets the window (across) and level (up and down), presets set both, the
//! cursor reads out its LPS position in mm and the value there, a click puts the other two planes
//! through that point (their crosshairs drawn on each slice), and the model's surface is drawn
//! where it cuts each slice.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use vena_volume::Volume;
use vena_volume::slice::{self, Plane, Preset, Slice};

use crate::bindings::Action;

/// One plane's slice on screen, and what it was made for.
struct Shown {
    at: f64,
    slice: Slice,
    window: (f32, f32),
    texture: egui::TextureHandle,
    /// The model's surface where it cuts the slice, in pixels.
    cuts: Vec<[egui::Pos2; 2]>,
}

#[derive(Default)]
pub struct Slices {
    pub open: bool,
    /// The volume of the model as loaded (none for a mesh file or the sample).
    pub volume: Option<Arc<Volume>>,
    /// The surface the volume's model is, in the same LPS millimetres, for the cuts.
    surface: Option<Arc<vena_mesh::Mesh>>,
    /// Where each plane is along its axis (axial, coronal, sagittal), mm.
    pub at: [f64; 3],
    /// Window width and level.
    pub window: (f32, f32),
    pub preset: Option<Preset>,
    shown: [Option<Shown>; 3],
    /// The point under the cursor (LPS mm) and the value there, for the readout and the tests.
    pub hovered: Option<(DVec3, f32)>,
    /// Where each plane's slice was last drawn (tests point at them).
    pub rects: [Option<egui::Rect>; 3],
    /// Seeds and stoppers for segmenting the vessel (Shift+click and Alt+click on a slice), LPS mm.
    pub seeds: Vec<DVec3>,
    pub stops: Vec<DVec3>,
    /// A model opened since the last [`Self::follow`].
    reopened: bool,
}

impl Slices {
    /// Follows the model as loaded: its volume, when it has one (the app's glue, each frame).
    /// A model made from the same volume (its segmented vessel) keeps the slices where they
    /// are, with the new surface's cuts; another volume starts them afresh; a model without one
    /// (opened, not a level or regrouping of this one) clears them.
    pub fn follow(&mut self, base: Option<&crate::model::Model>) {
        let reopened = std::mem::take(&mut self.reopened);
        let Some(m) = base else { return };
        let Some(v) = &m.volume else {
            if reopened {
                *self = Slices { open: self.open, ..Default::default() };
            }
            return;
        };
        if self.volume.as_ref().is_some_and(|have| Arc::ptr_eq(have, v)) {
            if reopened {
                self.surface = Some(m.mesh.clone());
                self.shown = Default::default();
            }
            return;
        }
        self.seeds.clear();
        self.stops.clear();
        let (lo, hi) = slice::extent(v);
        let mid = (lo + hi) * 0.5;
        self.at = [mid.z, mid.y, mid.x];
        let preset = slice::default_preset(v);
        self.window = preset.window(v);
        self.preset = Some(preset);
        self.volume = Some(v.clone());
        self.surface = Some(m.mesh.clone());
        self.shown = Default::default();
    }

    /// The index of a plane in [`Self::at`], and the LPS axis it is across.
    fn index(plane: Plane) -> (usize, usize) {
        match plane {
            Plane::Axial => (0, 2),
            Plane::Coronal => (1, 1),
            Plane::Sagittal => (2, 0),
        }
    }

    /// The slice of `plane`, made again when its position or the window changed.
    fn refresh(&mut self, plane: Plane, ctx: &egui::Context) {
        let Some(volume) = &self.volume else { return };
        let (k, _) = Self::index(plane);
        let at = self.at[k];
        if self.shown[k].as_ref().is_some_and(|s| s.at == at && s.window == self.window) {
            return;
        }
        let same_slice = self.shown[k].as_ref().is_some_and(|s| s.at == at);
        let (slice, cuts) = match self.shown[k].take().filter(|_| same_slice) {
            Some(s) => (s.slice, s.cuts),
            None => {
                let slice = slice::slice(volume, plane, at);
                let cuts = self.surface.as_deref().map(|m| cuts(m, &slice)).unwrap_or_default();
                (slice, cuts)
            }
        };
        let image = egui::ColorImage::from_rgba_unmultiplied(
            [slice.width, slice.height],
            &slice.rgba(self.window.0, self.window.1),
        );
        let options = egui::TextureOptions::LINEAR;
        let texture = ctx.load_texture(format!("slice {}", plane.name()), image, options);
        self.at[k] = slice.at;
        self.shown[k] = Some(Shown { at: slice.at, slice, window: self.window, texture, cuts });
    }

    fn contents(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        let Some(volume) = self.volume.clone() else {
            ui.label("Open a CT or MR volume (a DICOM folder, NIfTI, NRRD, MetaImage or VTI) to see its slices here.");
            return;
        };
        ui.horizontal(|ui| {
            ui.label("Window");
            egui::ComboBox::from_id_salt("slices preset")
                .selected_text(self.preset.map_or("as set", Preset::name))
                .show_ui(ui, |ui| {
                    for (k, p) in Preset::ALL.into_iter().enumerate() {
                        if ui.selectable_label(self.preset == Some(p), p.name()).clicked() {
                            state.push(Action::SlicesPreset(k));
                        }
                    }
                });
            let (mut w, mut l) = self.window;
            let dw = ui.add(egui::DragValue::new(&mut w).speed(5.0).range(1.0..=1e6).prefix("W "));
            let dl = ui.add(egui::DragValue::new(&mut l).speed(5.0).prefix("L "));
            if dw.changed() || dl.changed() {
                self.window = (w, l);
                self.preset = None;
            }
        });
        let units = if volume.format == vena_volume::Format::Dicom {
            "the modality's units (HU for CT)"
        } else {
            "the file's units"
        };
        ui.label(format!("Values in {units}; positions in LPS mm."));
        let ctx = ui.ctx().clone();
        let mut hovered = None;
        for plane in Plane::ALL {
            self.refresh(plane, &ctx);
            let (k, _) = Self::index(plane);
            let Some(shown) = &self.shown[k] else { continue };
            ui.label(format!("{} — {} {:.2} mm", capitalised(plane.name()), plane.letter(), shown.at));
            let s = &shown.slice;
            let width = ui.available_width().max(60.0);
            let scale = (width / s.width as f32).min(260.0 / s.height as f32);
            let size = egui::vec2(s.width as f32 * scale, s.height as f32 * scale);
            let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
            self.rects[k] = Some(rect);
            let painter = ui.painter_at(rect);
            painter.rect_filled(rect, 0.0, egui::Color32::BLACK);
            painter.image(
                shown.texture.id(),
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
            // Pixel centres at whole numbers: pixel (c, r) is drawn around (c + 0.5, r + 0.5) × scale.
            let to_screen =
                |(c, r): (f64, f64)| rect.min + egui::vec2((c as f32 + 0.5) * scale, (r as f32 + 0.5) * scale);
            for [a, b] in &shown.cuts {
                let (a, b) = (to_screen((f64::from(a.x), f64::from(a.y))), to_screen((f64::from(b.x), f64::from(b.y))));
                painter.line_segment([a, b], egui::Stroke::new(1.5, egui::Color32::from_rgb(240, 70, 60)));
            }
            // The other planes' crosshairs.
            for other in Plane::ALL.into_iter().filter(|&p| p != plane) {
                let (ko, ao) = Self::index(other);
                let mut p = s.point(0.0, 0.0);
                p[ao] = self.at[ko];
                let (c, r) = s.pixel_of(p);
                let at = to_screen((c, r));
                let colour = egui::Color32::from_rgba_unmultiplied(255, 220, 60, 150);
                let stroke = egui::Stroke::new(1.0, colour);
                // An axis along the columns shows as a vertical line, along the rows a horizontal one.
                if s.step_column[ao] != 0.0 {
                    painter.line_segment([egui::pos2(at.x, rect.top()), egui::pos2(at.x, rect.bottom())], stroke);
                } else {
                    painter.line_segment([egui::pos2(rect.left(), at.y), egui::pos2(rect.right(), at.y)], stroke);
                }
            }
            let at_pointer = |pos: egui::Pos2| {
                let c = f64::from((pos.x - rect.min.x) / scale - 0.5);
                let r = f64::from((pos.y - rect.min.y) / scale - 0.5);
                (c, r, s.point(c, r))
            };
            if let Some(pos) = response.hover_pos() {
                let (c, r, p) = at_pointer(pos);
                let value = s.value(c.round().max(0.0) as usize, r.round().max(0.0) as usize);
                if let Some(v) = value {
                    hovered = Some((p, v));
                }
                let text = format!(
                    "L {:.1}  P {:.1}  S {:.1} mm: {}",
                    p.x,
                    p.y,
                    p.z,
                    value.map_or_else(|| "outside the volume".to_owned(), |v| format!("{v:.1}"))
                );
                painter.text(
                    rect.left_bottom() + egui::vec2(4.0, -4.0),
                    egui::Align2::LEFT_BOTTOM,
                    text,
                    egui::FontId::proportional(12.0),
                    egui::Color32::WHITE,
                );
                // The wheel moves through the slices (a pixel's side a notch), not the dock.
                let scroll = ui.input_mut(|i| std::mem::take(&mut i.smooth_scroll_delta).y);
                if scroll != 0.0 {
                    let steps = (scroll / 40.0).round().clamp(-10.0, 10.0);
                    let steps = if steps == 0.0 { scroll.signum() } else { steps };
                    state.push(Action::SlicesMove { plane: k, to: self.at[k] + f64::from(steps) * s.pixel });
                }
            }
            if response.dragged_by(egui::PointerButton::Primary) {
                let d = response.drag_delta();
                let (w, l) = self.window;
                let speed = (w / 200.0).max(0.5);
                self.window = ((w + d.x * speed).max(1.0), l - d.y * speed);
                self.preset = None;
            }
            if response.clicked()
                && let Some(pos) = response.interact_pointer_pos()
            {
                let (_, _, p) = at_pointer(pos);
                let modifiers = ui.input(|i| i.modifiers);
                state.push(if modifiers.shift {
                    Action::SegmentSeed { point: [p.x, p.y, p.z], stop: false }
                } else if modifiers.alt {
                    Action::SegmentSeed { point: [p.x, p.y, p.z], stop: true }
                } else {
                    Action::SlicesThrough([p.x, p.y, p.z])
                });
            }
            // The seeds (green) and stoppers (red) within a pixel of this slice.
            for (points, colour) in [
                (&self.seeds, egui::Color32::from_rgb(60, 220, 90)),
                (&self.stops, egui::Color32::from_rgb(240, 60, 60)),
            ] {
                for &q in points.iter() {
                    let normal = s.step_column.cross(s.step_row).normalize();
                    if (q - s.corner).dot(normal).abs() <= s.pixel {
                        painter.circle(
                            to_screen(s.pixel_of(q)),
                            4.0,
                            colour,
                            egui::Stroke::new(1.0, egui::Color32::BLACK),
                        );
                    }
                }
            }
        }
        self.hovered = hovered;
        ui.horizontal_wrapped(|ui| {
            let segment = egui::Button::new(format!("Segment the vessel ({} seeds, {} stoppers)", self.seeds.len(), self.stops.len()));
            if ui
                .add_enabled(!self.seeds.is_empty(), segment)
                .on_hover_text("Grow the vessel from the seeds (Shift+click on a slice; Alt+click for a stopper) and show its surface")
                .clicked()
            {
                state.push(Action::Segment);
            }
            if ui.add_enabled(!self.seeds.is_empty() || !self.stops.is_empty(), egui::Button::new("Clear the seeds")).clicked() {
                state.push(Action::SegmentClear);
            }
        });
        ui.label(
            "Wheel: the next slices; drag: window (across) and level (up, down); click: the other planes through that point; Shift+click: a seed, Alt+click: a stopper. Red lines: the surface.",
        );
    }

    /// The slice of `plane` on screen, and how many segments of the surface cut it.
    pub fn shown(&self, plane: Plane) -> Option<(&Slice, usize)> {
        self.shown[Self::index(plane).0].as_ref().map(|s| (&s.slice, s.cuts.len()))
    }

    /// Moves plane `k` (axial, coronal, sagittal) to `to` mm along its axis.
    pub fn move_plane(&mut self, k: usize, to: f64) {
        if let Some(v) = &self.volume
            && k < 3
        {
            let (lo, hi) = slice::extent(v);
            let axis = [2, 1, 0][k];
            self.at[k] = to.clamp(lo[axis], hi[axis]);
        }
    }

    /// Puts every plane through `p` (LPS mm).
    pub fn through(&mut self, p: DVec3) {
        for (k, axis) in [(0, 2), (1, 1), (2, 0)] {
            self.move_plane(k, p[axis]);
        }
    }

    pub fn set_preset(&mut self, p: Preset) {
        if let Some(v) = &self.volume {
            self.window = p.window(v);
            self.preset = Some(p);
        }
    }
}

/// Grows the vessel from `seeds` (avoiding `stops`) in the volume of the model as loaded, in a
/// worker, and makes its surface the model (the volume kept, for the slices).
pub fn segment_job(
    base: &crate::model::Model,
    volume: Arc<Volume>,
    seeds: Vec<DVec3>,
    stops: Vec<DVec3>,
    gpu: Option<vena_render::GpuContext>,
    repaint: egui::Context,
) -> crate::loader::LoadJob {
    use crate::loader::JobError;
    let path = base.path.clone();
    crate::loader::Job::spawn("the vessel", "Growing the region", repaint, move |cancel, progress| {
        let options = vena_volume::segment::SegmentOptions {
            seeds,
            stops,
            cancel: cancel.clone(),
            progress: progress.part(0.0, 0.5),
            ..Default::default()
        };
        let failed = |e: vena_volume::ErrorKind| match e {
            vena_volume::ErrorKind::Cancelled => JobError::Cancelled,
            e => JobError::within(e, "No vessel: ", "."),
        };
        let seg = vena_volume::segment::segment(&volume, &options).map_err(failed)?;
        if seg.voxels < 8 {
            return Err(JobError::failed(format!(
                "No vessel: only {} voxels grew from the seeds (values {:.1} to {:.1}): is a seed inside the vessel?",
                seg.voxels, seg.range.0, seg.range.1
            )));
        }
        let (field, level) = vena_volume::segment::wall_field(&volume, &seg);
        let surface = vena_volume::SurfaceOptions {
            level: Some(level),
            inside: vena_volume::Inside::Above,
            smooth: 10,
            cancel,
            progress: progress.part(0.5, 0.4),
            ..Default::default()
        };
        let mut mesh = vena_volume::surface(&field, &surface).map_err(failed)?.mesh;
        mesh.groups[0].name = "segmented vessel".to_owned();
        progress.report("Preparing the picture", 0.95);
        let mut model = crate::loader::finish(path, vena_mesh::units::Units::Millimetres, mesh, gpu.as_ref(), true, 0)?;
        model.volume = Some(volume);
        Ok(model)
    })
}

fn capitalised(s: &str) -> String {
    crate::bindings::capitalised(s)
}

/// Where the surface cuts the slice's plane: a segment per triangle that crosses it, in pixels.
fn cuts(mesh: &vena_mesh::Mesh, s: &Slice) -> Vec<[egui::Pos2; 2]> {
    let normal = s.step_column.cross(s.step_row).normalize();
    let d = |p: [f32; 3]| (DVec3::from(Vec3::from(p)) - s.corner).dot(normal);
    let mut out = Vec::new();
    for t in &mesh.triangles {
        let p = t.map(|i| mesh.positions[i as usize]);
        let h = p.map(d);
        let mut ends = Vec::with_capacity(2);
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            if (h[a] < 0.0) != (h[b] < 0.0) {
                let f = h[a] / (h[a] - h[b]);
                let q = DVec3::from(Vec3::from(p[a])).lerp(DVec3::from(Vec3::from(p[b])), f);
                let (c, r) = s.pixel_of(q);
                ends.push(egui::pos2(c as f32, r as f32));
            }
        }
        if let [a, b] = ends[..] {
            out.push([a, b]);
        }
    }
    out
}

impl crate::feature::Feature for Slices {
    fn model_opened(&mut self) {
        self.reopened = true;
        self.hovered = None;
    }

    crate::feature::panel_shown_by!(crate::panels::PanelId::Slices, open);

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        self.contents(ui, state);
    }
}

//! Colour by value in the viewer (View > Colour by): the field chosen is computed in a worker for
//! the model on screen (again for each level or model shown), its values go to the model's GPU
//! buffers, and a legend (colour bar, the field's name, the map's range and the values' true
//! range) is drawn over the view.

use std::sync::Arc;

use vena_anatomy::field::ColourSource;
use vena_render::{ColourBy, ColourMap, GpuContext};

use crate::anatomy::Known;
use crate::loader::{Job, JobError};
use crate::model::Event;
use crate::model::Model;

/// The values of a field on one model, and how they are mapped.
pub struct Applied {
    pub generation: u64,
    pub field: ColourSource,
    pub values: Arc<Vec<f32>>,
    /// Whether the values are labels.
    pub labels: bool,
    pub colour_by: ColourBy,
    /// The least and greatest value.
    pub full: [f32; 2],
}

/// The values of a source (and whether they are labels), being computed.
type ValuesJob = Job<(Vec<f32>, bool)>;

#[derive(Default)]
pub struct Colouring {
    /// The field chosen (None: the material colour).
    pub field: Option<ColourSource>,
    /// The map chosen (None: the field's default).
    pub map: Option<ColourMap>,
    job: Option<(u64, ColourSource, ValuesJob)>,
    pub applied: Option<Applied>,
    /// A field that failed on a model is not tried again on it.
    failed: Option<(u64, ColourSource)>,
    /// Which model's values of which field its GPU buffers hold.
    on_gpu: Option<(u64, ColourSource)>,
}

impl Colouring {
    pub fn choose(&mut self, field: Option<ColourSource>) {
        let off = field.is_none();
        self.field = field;
        if off {
            self.applied = None;
            if let Some((_, _, job)) = self.job.take() {
                job.cancel();
            }
        }
    }

    pub fn set_map(&mut self, map: Option<ColourMap>) {
        self.map = map;
        if let Some(a) = &mut self.applied
            && let Some((colour_by, _)) = ColourBy::automatic(&a.values, a.labels, map)
        {
            a.colour_by = colour_by;
        }
    }

    pub fn job(&self) -> Option<(&str, (String, f32))> {
        self.job.as_ref().map(|(_, _, j)| (j.label(), j.progress()))
    }

    pub fn cancel(&mut self) -> bool {
        match self.job.take() {
            Some((_, _, job)) => {
                job.cancel();
                self.field = None;
                true
            }
            None => false,
        }
    }

    /// Once a frame: starts the field's computation for the model on screen when it has not got
    /// it, attaches finished values to the model's GPU buffers (again, if they were uploaded anew).
    /// `centrelines`: what the Anatomy menu knows of the shown model's centrelines, so that the
    /// vessel fields do not compute them twice.
    pub fn update(
        &mut self,
        shown: Option<&mut Model>,
        gpu: Option<&GpuContext>,
        centrelines: impl FnOnce(u64) -> Known,
        ctx: &egui::Context,
    ) -> Vec<Event> {
        let mut events = Vec::new();
        let (Some(field), Some(model)) = (self.field.clone(), shown) else { return events };
        if let Some((generation, f, job)) = &self.job
            && let Some(result) = job.poll()
        {
            let (generation, f) = (*generation, f.clone());
            self.job = None;
            match result {
                Ok((values, labels)) => match ColourBy::automatic(&values, labels, self.map) {
                    Some((colour_by, full)) => {
                        self.applied =
                            Some(Applied { generation, field: f, values: Arc::new(values), labels, colour_by, full })
                    }
                    None => {
                        events.push(Event::Error(format!("The model has no value of {} anywhere.", f.label())));
                        self.failed = Some((generation, f));
                    }
                },
                Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => {
                    events.push(Event::Error(format!("Cannot colour by {}: {e}", f.label())));
                    self.failed = Some((generation, f));
                }
            }
        }
        let current = self.applied.as_ref().is_some_and(|a| a.generation == model.generation && a.field == field);
        let running = self.job.as_ref().is_some_and(|(g, f, _)| *g == model.generation && *f == field);
        let known = if field.needs_centrelines() { centrelines(model.shape) } else { Known::No };
        let waiting = matches!(known, Known::Coming);
        if !current && !running && !waiting && self.failed != Some((model.generation, field.clone())) {
            let known = match known {
                Known::Done(c) => Some(c),
                _ => None,
            };
            let mesh = model.mesh.clone();
            let source = field.clone();
            let job = Job::spawn(field.label(), "Computing", ctx.clone(), move |cancel, progress| {
                let options = vena_anatomy::Options { cancel, progress, ..vena_anatomy::Options::default() };
                source.values(&mesh, &options, known.as_deref()).map_err(|e| match e {
                    vena_anatomy::AnatomyError::Cancelled => JobError::Cancelled,
                    e => JobError::of(e),
                })
            });
            if let Some((_, _, old)) = self.job.replace((model.generation, field, job)) {
                old.cancel();
            }
        }
        if let (Some(a), Some(gpu_mesh), Some(ctx)) = (&self.applied, model.gpu.as_mut(), gpu)
            && a.generation == model.generation
            && (!gpu_mesh.has_scalars || self.on_gpu.as_ref() != Some(&(a.generation, a.field.clone())))
        {
            match gpu_mesh.set_scalars(ctx, &a.values) {
                Ok(()) => self.on_gpu = Some((a.generation, a.field.clone())),
                Err(e) => {
                    self.failed = Some((model.generation, a.field.clone()));
                    self.applied = None;
                    events.push(Event::Error(format!("Cannot colour this model by value: {e}")));
                }
            }
        }
        events
    }

    /// How the model with `generation` is coloured now, if it is.
    pub fn colour_by(&self, generation: u64) -> Option<ColourBy> {
        self.applied
            .as_ref()
            .filter(|a| a.generation == generation && Some(&a.field) == self.field.as_ref())
            .map(|a| a.colour_by)
    }

    /// The value the view is coloured by at a picked point of `model`, as the picture blends it
    /// between its triangle's corners (a label: the nearest corner's); NaN where there is none,
    /// `None` when the model is not coloured.
    pub fn value_at(&self, model: &Model, hit: &vena_measure::Hit) -> Option<f32> {
        let a = self
            .applied
            .as_ref()
            .filter(|a| a.generation == model.generation && Some(&a.field) == self.field.as_ref())?;
        let t = model.mesh.triangles.get(hit.triangle as usize)?;
        let corners = t.map(|v| glam::Vec3::from(model.mesh.positions[v as usize]));
        let value = |v: u32| a.values.get(v as usize).copied().unwrap_or(f32::NAN);
        let [u, v, w] = barycentric(hit.point, corners);
        Some(if a.labels {
            let nearest = [u, v, w].iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1)).map_or(0, |(k, _)| k);
            value(t[nearest])
        } else {
            u * value(t[0]) + v * value(t[1]) + w * value(t[2])
        })
    }

    /// The value under the cursor, read out beside it, with its unit.
    pub fn readout(&self, painter: &egui::Painter, at: egui::Pos2, model: &Model, hit: &vena_measure::Hit) {
        let (Some(value), Some(field)) = (self.value_at(model, hit), self.field.as_ref()) else { return };
        let unit = field.unit(model.units).map_or(String::new(), |u| format!(" {u}"));
        let text = if value.is_finite() {
            format!("{}: {}{unit}", field.label(), vena_render::legend::number(value))
        } else {
            format!("{}: no value here", field.label())
        };
        let galley = painter.layout_no_wrap(text, egui::FontId::proportional(13.0), egui::Color32::WHITE);
        let origin = at + egui::vec2(14.0, 10.0);
        let frame = egui::Rect::from_min_size(origin - egui::vec2(4.0, 2.0), galley.size() + egui::vec2(8.0, 4.0));
        painter.rect_filled(frame, 3.0, egui::Color32::from_black_alpha(200));
        painter.galley(origin, galley, egui::Color32::WHITE);
    }

    /// The legend, at the top left of `rect` (clear of the pads and the notices).
    /// `units`: the model's, which the field's unit is in.
    pub fn legend(&self, painter: &egui::Painter, rect: egui::Rect, generation: u64, units: vena_mesh::units::Units) {
        let Some(a) =
            self.applied.as_ref().filter(|a| a.generation == generation && Some(&a.field) == self.field.as_ref())
        else {
            return;
        };
        let font = egui::FontId::proportional(12.0);
        let white = egui::Color32::WHITE;
        let (w, h) = (220.0f32, 14.0);
        let origin = rect.left_top() + egui::vec2(20.0, 34.0);
        let said = vena_render::legend::Legend::of(&a.field.title(units), a.colour_by, a.full);
        let title = painter.layout_no_wrap(said.title.clone(), font.clone(), white);
        // As wide as the bar, or the title with its unit.
        let inner = w.max(title.size().x);
        let frame = egui::Rect::from_min_size(origin - egui::vec2(8.0, 22.0), egui::vec2(inner + 16.0, 72.0));
        painter.rect_filled(frame, 4.0, egui::Color32::from_black_alpha(170));
        painter.galley(origin - egui::vec2(0.0, 4.0 + title.size().y), title, white);
        let below = origin + egui::vec2(0.0, h + 3.0);
        match &said.bar {
            vena_render::legend::Bar::Key(entries) => {
                let step = w / entries.len().max(1) as f32;
                for (k, (label, [cr, cg, cb])) in entries.iter().enumerate() {
                    let r =
                        egui::Rect::from_min_size(origin + egui::vec2(k as f32 * step, 0.0), egui::vec2(step - 2.0, h));
                    painter.rect_filled(r, 1.0, egui::Color32::from_rgb(*cr, *cg, *cb));
                    let at = r.center_bottom() + egui::vec2(0.0, 3.0);
                    painter.text(at, egui::Align2::CENTER_TOP, label, font.clone(), white);
                }
            }
            vena_render::legend::Bar::Ramp { map, low, high } => {
                let steps = 64;
                for k in 0..steps {
                    let x0 = origin.x + w * k as f32 / steps as f32;
                    let r = egui::Rect::from_min_max(
                        egui::pos2(x0, origin.y),
                        egui::pos2(x0 + w / steps as f32 + 0.5, origin.y + h),
                    );
                    let [cr, cg, cb] = map.at((k as f32 + 0.5) / steps as f32);
                    painter.rect_filled(r, 0.0, egui::Color32::from_rgb(cr, cg, cb));
                }
                painter.text(below, egui::Align2::LEFT_TOP, low, font.clone(), white);
                painter.text(below + egui::vec2(w, 0.0), egui::Align2::RIGHT_TOP, high, font.clone(), white);
            }
        }
        if let Some(note) = &said.note {
            let at = below + egui::vec2(w / 2.0, 15.0);
            painter.text(at, egui::Align2::CENTER_TOP, note, font, egui::Color32::LIGHT_GRAY);
        }
    }
}

/// The weights of `p`'s nearest point in the triangle's plane on its corners (equal thirds for a
/// triangle with no area).
fn barycentric(p: glam::Vec3, [a, b, c]: [glam::Vec3; 3]) -> [f32; 3] {
    let (e0, e1, e2) = (b - a, c - a, p - a);
    let (d00, d01, d11, d20, d21) = (e0.dot(e0), e0.dot(e1), e1.dot(e1), e2.dot(e0), e2.dot(e1));
    let denom = d00 * d11 - d01 * d01;
    if denom.abs() <= f32::EPSILON * d00 * d11 {
        return [1.0 / 3.0; 3];
    }
    let v = ((d11 * d20 - d01 * d21) / denom).clamp(0.0, 1.0);
    let w = ((d00 * d21 - d01 * d20) / denom).clamp(0.0, 1.0 - v);
    [1.0 - v - w, v, w]
}

impl crate::feature::Feature for Colouring {
    fn menus(&self) -> &'static [crate::feature::Menu] {
        &[crate::feature::Menu::Anatomy]
    }

    /// Colour by branch, in the Anatomy menu (it computes the centrelines first when there are none).
    fn menu_ui(&mut self, _menu: crate::feature::Menu, ui: &mut egui::Ui, state: &mut crate::AppState) {
        use crate::bindings::Action;
        use vena_anatomy::field::{ColourSource, SurfaceField};
        let mut by_branch = self.field == Some(ColourSource::Computed(SurfaceField::Branch));
        let hint =
            format!("{}  ({})", Action::BranchColours.label(), crate::bindings::shortcut_text(Action::BranchColours));
        if ui.checkbox(&mut by_branch, "Colour the surface by branch").on_hover_text(hint).changed() {
            state.push(Action::BranchColours);
        }
    }

    fn working(&self) -> Option<crate::feature::Working> {
        self.job().map(|(label, progress)| crate::feature::Working::of(label, progress, true))
    }

    fn cancel(&mut self) -> bool {
        Colouring::cancel(self)
    }
}

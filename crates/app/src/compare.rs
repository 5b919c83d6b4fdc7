//! File ▸ Compare with… (Ctrl+D): the model as loaded measured against another surface, as
//! `vena compare` does, in a worker. The result is shown as one model: the first model's groups
//! and the other surface as one more group, drawn see-through; every vertex carries its signed
//! distance to the other surface as point data `Distance`, which the view is coloured by (the
//! diverging map, centred on 0, its legend in the model's units), and the distance under the
//! cursor is read out. The statistics come as a notice.

use std::path::PathBuf;
use std::sync::Arc;

use vena_measure::compare::{self, Target};
use vena_mesh::{Group, LoadOptions, Mesh, NormalsSource, Orientation, PointArray};
use vena_render::GpuContext;

use crate::app_state::AppState;
use crate::bindings::Action;
use crate::loader::{JobError, LoadJob};
use crate::model::{Compared, Model, display_name};

/// The point data a comparison colours by (VTK's name for it).
pub const DISTANCE: &str = "Distance";

/// Starts comparing the model as loaded (`base`) with the surface in `other`: loads it (turned
/// outward, checked edge by edge, as the sign needs), measures both ways, and makes the model
/// that shows both.
pub fn start(base: &Model, other: PathBuf, gpu: Option<GpuContext>, repaint: egui::Context) -> LoadJob {
    let mesh = base.mesh.clone();
    let (path, units, closed, oriented) = (base.path.clone(), base.units, base.closed, base.oriented);
    let name = display_name(&other);
    crate::loader::Job::spawn(format!("the distance to {name}"), "Reading", repaint, move |cancel, progress| {
        let options = LoadOptions {
            orientation: Orientation::Checked,
            normals: NormalsSource::Compute,
            cancel: cancel.clone(),
            progress: progress.part(0.0, 0.3),
            ..LoadOptions::default()
        };
        let loaded = vena_open::open(&other, &vena_open::OpenOptions { mesh: options, ..Default::default() })?;
        let (b_closed, b_checked) = (loaded.closed_outward(), loaded.unchecked.is_none());
        let b = loaded.mesh;
        let fail = |e: vena_measure::MeasureError| match e {
            vena_measure::MeasureError::Cancelled => JobError::Cancelled,
            e => JobError::within(e, format!("Cannot compare with {name}: "), "."),
        };
        progress.report("Building the hierarchies", 0.3);
        let (target_b, target_a) = (
            Target::new(&b.positions, &b.triangles).map_err(fail)?,
            Target::new(&mesh.positions, &mesh.triangles).map_err(fail)?,
        );
        let a_to_b =
            compare::distances(&mesh.positions, &target_b, true, &progress.part(0.35, 0.3), &cancel).map_err(fail)?;
        let b_to_a =
            compare::distances(&b.positions, &target_a, true, &progress.part(0.65, 0.2), &cancel).map_err(fail)?;
        let stats = |m: &Mesh, d: &[f64]| {
            compare::statistics(d, &compare::vertex_areas(&m.positions, &m.triangles), true)
                .ok_or_else(|| JobError::failed(format!("Cannot compare with {name}: no distance is a number.")))
        };
        let (to_other, from_other) = (stats(&mesh, &a_to_b)?, stats(&b, &b_to_a)?);
        let both = combined(&mesh, &b, &a_to_b, &b_to_a, &name);
        let group = both.groups.len() - 1;
        progress.report("Preparing the picture", 0.9);
        let mut model = crate::loader::finish(path, units, both, gpu.as_ref(), closed && b_closed, 0)?;
        model.oriented = oriented && b_checked;
        model.compared = Some(Arc::new(Compared { other: name, group, to_other, from_other }));
        Ok(model)
    })
}

/// `a` and `b` as one mesh: `a`'s groups, then `b` as one group; `a`'s own arrays (no value on
/// `b`), and `Distance`: each vertex's distance to the other surface.
pub fn combined(a: &Mesh, b: &Mesh, a_to_b: &[f64], b_to_a: &[f64], b_name: &str) -> Mesh {
    let (na, nb) = (a.positions.len(), b.positions.len());
    let offset = na as u32;
    let mut groups = a.groups.clone();
    if groups.is_empty() {
        groups.push(Group::new("model", 0..a.triangles.len() as u32));
    }
    let start = a.triangles.len() as u32;
    groups.push(Group::new(format!("{b_name} (compared)"), start..start + b.triangles.len() as u32));
    let widen = |arrays: &[PointArray], extra: usize| -> Vec<PointArray> {
        arrays
            .iter()
            .map(|x| {
                let mut values = x.values.clone();
                values.resize(values.len() + extra * x.components, f32::NAN);
                PointArray { name: x.name.clone(), components: x.components, values }
            })
            .collect()
    };
    let mut point_data: Vec<PointArray> = widen(&a.point_data, nb).into_iter().filter(|x| x.name != DISTANCE).collect();
    point_data.push(PointArray {
        name: DISTANCE.to_owned(),
        components: 1,
        values: a_to_b.iter().chain(b_to_a).map(|&d| d as f32).collect(),
    });
    let normals = match (&a.normals, &b.normals) {
        (Some(x), Some(y)) => Some(x.iter().chain(y).copied().collect()),
        _ => None,
    };
    let colours = match (&a.colours, &b.colours) {
        (Some(x), Some(y)) => Some(x.iter().chain(y).copied().collect()),
        _ => None,
    };
    Mesh {
        positions: a.positions.iter().chain(&b.positions).copied().collect(),
        triangles: a.triangles.iter().copied().chain(b.triangles.iter().map(|t| t.map(|v| v + offset))).collect(),
        normals,
        colours,
        groups,
        point_data,
        cell_data: widen(&a.cell_data, b.triangles.len()),
        warnings: Vec::new(),
    }
}

/// What the notice says of a comparison.
pub fn summary(c: &Compared, units: vena_mesh::units::Units) -> String {
    let mm = units.length();
    let f = |x: f64| format!("{x:.3} {mm}");
    format!(
        "Distance to {}: mean {} (over the area {}), median {}, 95th percentile {}, max {}; from it back: mean {}, max {}; Hausdorff {}. Negative is inside the other surface.",
        c.other,
        f(c.to_other.mean),
        f(c.to_other.area_weighted_mean),
        f(c.to_other.median),
        f(c.to_other.p95),
        f(c.to_other.max),
        f(c.from_other.mean),
        f(c.from_other.max),
        f(c.to_other.max.max(c.from_other.max)),
    )
}

/// Colours a newly shown comparison by its distance and says its statistics, once per model.
#[derive(Default)]
pub struct Comparison {
    /// The comparison model last taken up.
    seen: u64,
}

impl crate::feature::Feature for Comparison {
    fn poll(&mut self, state: &mut AppState, _ctx: &egui::Context) {
        let Some(base) = state.models.base.as_ref() else { return };
        if base.generation == self.seen {
            return;
        }
        self.seen = base.generation;
        if let Some(c) = base.compared.clone() {
            let units = base.units;
            state.push(Action::ColourBy(Some(vena_anatomy::field::ColourSource::File {
                name: DISTANCE.to_owned(),
                component: None,
                cell: false,
            })));
            state.notify(summary(&c, units));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_surfaces_make_one_model_with_the_other_as_its_last_group() {
        let mut a = vena_mesh::samples::icosphere(1);
        a.point_data.push(PointArray { name: "Thickness".into(), components: 1, values: vec![2.0; a.positions.len()] });
        let b = vena_mesh::samples::icosphere(0);
        let (da, db) = (vec![0.5; a.positions.len()], vec![-0.25; b.positions.len()]);
        let m = combined(&a, &b, &da, &db, "follow-up.stl");
        assert_eq!(m.positions.len(), a.positions.len() + b.positions.len());
        assert_eq!(m.triangles.len(), a.triangles.len() + b.triangles.len());
        let last = m.groups.last().unwrap();
        assert_eq!(last.name, "follow-up.stl (compared)");
        assert_eq!(last.triangles, a.triangles.len() as u32..m.triangles.len() as u32);
        assert!(m.triangles[a.triangles.len()..].iter().flatten().all(|&v| v as usize >= a.positions.len()));
        let d = m.point_data.iter().find(|x| x.name == DISTANCE).unwrap();
        assert_eq!(d.values[0], 0.5);
        assert_eq!(*d.values.last().unwrap(), -0.25);
        let t = m.point_data.iter().find(|x| x.name == "Thickness").unwrap();
        assert_eq!(t.values.len(), m.positions.len());
        assert!(t.values[a.positions.len()..].iter().all(|v| v.is_nan()));
    }
}

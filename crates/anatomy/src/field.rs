//! Values per vertex to colour a vessel by: the surface's curvature (from vena-mesh) and, from
//! the centrelines, the local radius and the branch; with the range a colour map should span.

use vena_mesh::Mesh;

use crate::{AnatomyError, Options, centerlines};

/// A value per vertex computed from the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceField {
    MeanCurvature,
    GaussianCurvature,
    /// The distance to the nearest centreline: the vessel's local radius.
    Radius,
    /// The nearest centreline's branch (a label).
    Branch,
}

impl SurfaceField {
    pub const ALL: [SurfaceField; 4] =
        [SurfaceField::MeanCurvature, SurfaceField::GaussianCurvature, SurfaceField::Radius, SurfaceField::Branch];

    /// The name on the command line (`--color-by`, `--fields`).
    pub fn name(self) -> &'static str {
        match self {
            SurfaceField::MeanCurvature => "curvature-mean",
            SurfaceField::GaussianCurvature => "curvature-gaussian",
            SurfaceField::Radius => "radius",
            SurfaceField::Branch => "branch",
        }
    }

    /// The name in a VTP file: what ParaView's own filters call it.
    pub fn array_name(self) -> &'static str {
        match self {
            SurfaceField::MeanCurvature => "Mean_Curvature",
            SurfaceField::GaussianCurvature => "Gauss_Curvature",
            SurfaceField::Radius => "Radius",
            SurfaceField::Branch => "BranchId",
        }
    }

    /// What a legend calls it.
    pub fn label(self) -> &'static str {
        match self {
            SurfaceField::MeanCurvature => "mean curvature",
            SurfaceField::GaussianCurvature => "Gaussian curvature",
            SurfaceField::Radius => "radius (distance to the centreline)",
            SurfaceField::Branch => "branch",
        }
    }

    pub fn parse(s: &str) -> Option<SurfaceField> {
        SurfaceField::ALL.into_iter().find(|f| f.name().eq_ignore_ascii_case(s))
    }

    /// Whether its values are labels (each integer its own colour) rather than amounts.
    pub fn is_categorical(self) -> bool {
        self == SurfaceField::Branch
    }

    pub fn needs_centerlines(self) -> bool {
        matches!(self, SurfaceField::Radius | SurfaceField::Branch)
    }
}

/// The values of `field` at each vertex of `mesh` (NaN where it has none). The centrelines the
/// vessel fields need are computed with `options`.
pub fn compute(mesh: &Mesh, field: SurfaceField, options: &Options) -> Result<Vec<f32>, AnatomyError> {
    Ok(match field {
        SurfaceField::MeanCurvature => vena_mesh::fields::curvatures(mesh).0,
        SurfaceField::GaussianCurvature => vena_mesh::fields::curvatures(mesh).1,
        SurfaceField::Radius => centerlines(mesh, options)?.vertex_fields(mesh).0,
        SurfaceField::Branch => {
            centerlines(mesh, options)?.vertex_fields(mesh).1.into_iter().map(|b| b as f32).collect()
        }
    })
}

/// The range of finite values: robust (the 2nd to the 98th percentile, so a few outliers do not
/// wash out the map) and true (least and greatest). `None` when no value is finite.
pub fn ranges(values: &[f32]) -> Option<([f32; 2], [f32; 2])> {
    let mut finite: Vec<f32> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return None;
    }
    finite.sort_unstable_by(f32::total_cmp);
    let at = |q: f64| finite[((finite.len() - 1) as f64 * q).round() as usize];
    let (lo, hi) = (at(0.02), at(0.98));
    let (lo, hi) = if hi > lo { (lo, hi) } else { (finite[0], finite[finite.len() - 1]) };
    Some(([lo, hi], [finite[0], finite[finite.len() - 1]]))
}

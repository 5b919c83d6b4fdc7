//! Values per vertex to colour a vessel by: the surface's curvature (from vena-mesh) and, from
//! the centrelines, the local radius and the branch.

use vena_mesh::Mesh;

use crate::{AnatomyError, Centrelines, Options, centrelines};

/// A value per vertex computed from the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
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

    /// The name on the command line (`--colour-by`, `--fields`).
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

    pub fn needs_centrelines(self) -> bool {
        matches!(self, SurfaceField::Radius | SurfaceField::Branch)
    }
}

/// The values of `field` at each vertex of `mesh` (NaN where it has none). The vessel fields use
/// `known` centrelines of this mesh when given, else compute them with `options`.
pub fn compute(
    mesh: &Mesh,
    field: SurfaceField,
    options: &Options,
    known: Option<&Centrelines>,
) -> Result<Vec<f32>, AnatomyError> {
    let vessel = |mesh: &Mesh| -> Result<(Vec<f32>, Vec<u32>), AnatomyError> {
        Ok(match known {
            Some(c) => c.vertex_fields(mesh),
            None => centrelines(mesh, options)?.vertex_fields(mesh),
        })
    };
    Ok(match field {
        SurfaceField::MeanCurvature => vena_mesh::fields::curvatures(mesh).0,
        SurfaceField::GaussianCurvature => vena_mesh::fields::curvatures(mesh).1,
        SurfaceField::Radius => vessel(mesh)?.0,
        SurfaceField::Branch => {
            vessel(mesh)?.1.into_iter().map(|b| if b == crate::NO_BRANCH { f32::NAN } else { b as f32 }).collect()
        }
    })
}

/// What to colour a model by: a field computed from it, or an array of its file's (one component,
/// or the length of its vectors), of values per vertex or, with `cell`, per triangle.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ColourSource {
    Computed(SurfaceField),
    File { name: String, component: Option<usize>, cell: bool },
}

impl ColourSource {
    /// `NAME`, `NAME:COMPONENT` (0, 1, 2 or x, y, z) or `NAME:magnitude`: the file's array of that
    /// name first, then the computed fields. The error lists what there is.
    /// Point data is found before cell data of the same name.
    pub fn parse(spec: &str, mesh: &Mesh) -> Result<ColourSource, String> {
        let arrays = || mesh.point_data.iter().map(|a| (a, false)).chain(mesh.cell_data.iter().map(|a| (a, true)));
        let (name, part) = match spec.rsplit_once(':') {
            Some((n, p)) if arrays().any(|(a, _)| a.name == n) => (n, Some(p)),
            _ => (spec, None),
        };
        if let Some((a, cell)) = arrays().find(|(a, _)| a.name == name) {
            let component = match part.map(str::to_ascii_lowercase).as_deref() {
                None | Some("magnitude") => None,
                Some("x") => Some(0),
                Some("y") => Some(1),
                Some("z") => Some(2),
                Some(p) => Some(p.parse::<usize>().map_err(|_| {
                    format!("'{p}' is not a component: use 0 to {}, x, y, z or magnitude", a.components - 1)
                })?),
            };
            if let Some(c) = component
                && c >= a.components
            {
                return Err(format!("'{name}' has {} component(s): {c} is not one of them", a.components));
            }
            return Ok(ColourSource::File { name: name.to_owned(), component, cell });
        }
        if let Some(f) = SurfaceField::parse(spec) {
            return Ok(ColourSource::Computed(f));
        }
        let mut known: Vec<String> = arrays().map(|(a, _)| a.name.clone()).collect();
        known.extend(SurfaceField::ALL.iter().map(|f| f.name().to_owned()));
        Err(format!("nothing to colour by is called '{spec}': use one of {}", known.join(", ")))
    }

    /// Every source a model offers: the computed fields, then the file's arrays (vectors by length).
    pub fn all(mesh: &Mesh) -> Vec<ColourSource> {
        let mut out: Vec<ColourSource> = SurfaceField::ALL.iter().map(|&f| ColourSource::Computed(f)).collect();
        out.extend(mesh.point_data.iter().map(|a| ColourSource::File {
            name: a.name.clone(),
            component: None,
            cell: false,
        }));
        out.extend(mesh.cell_data.iter().map(|a| ColourSource::File {
            name: a.name.clone(),
            component: None,
            cell: true,
        }));
        out
    }

    /// What a legend or menu calls it.
    pub fn label(&self) -> String {
        match self {
            ColourSource::Computed(f) => f.label().to_owned(),
            ColourSource::File { name, component, cell } => {
                let part = component.map_or(String::new(), |c| format!(" [{c}]"));
                let per = if *cell { " (cell data)" } else { "" };
                format!("{name}{part}{per}")
            }
        }
    }

    pub fn needs_centrelines(&self) -> bool {
        matches!(self, ColourSource::Computed(f) if f.needs_centrelines())
    }

    /// The unit of its values for a model in `units` (curvature in 1/mm, Gaussian curvature in
    /// 1/mm², radius in mm, or "model units"); `None` for branches and the file's own arrays.
    pub fn unit(&self, units: vena_mesh::units::Units) -> Option<&'static str> {
        match self {
            ColourSource::Computed(SurfaceField::MeanCurvature) => Some(units.per_length()),
            ColourSource::Computed(SurfaceField::GaussianCurvature) => Some(units.per_area()),
            ColourSource::Computed(SurfaceField::Radius) => Some(units.length()),
            // VTK's (and `vena compare`'s) distance to another surface, in the model's lengths.
            ColourSource::File { name, component: None, cell: false } if name == "Distance" => Some(units.length()),
            ColourSource::Computed(SurfaceField::Branch) | ColourSource::File { .. } => None,
        }
    }

    /// What a legend calls it: its label and its unit, if it has one.
    pub fn title(&self, units: vena_mesh::units::Units) -> String {
        match self.unit(units) {
            Some(unit) => format!("{} ({unit})", self.label()),
            None => self.label(),
        }
    }

    /// The values at each vertex, and whether they are labels: branches, and integer arrays of
    /// at most 16 distinct values.
    /// `known`: centrelines of this mesh already computed.
    pub fn values(
        &self,
        mesh: &Mesh,
        options: &Options,
        known: Option<&Centrelines>,
    ) -> Result<(Vec<f32>, bool), AnatomyError> {
        match self {
            ColourSource::Computed(f) => Ok((compute(mesh, *f, options, known)?, f.is_categorical())),
            ColourSource::File { name, component, cell } => {
                let arrays = if *cell { &mesh.cell_data } else { &mesh.point_data };
                let Some(a) = arrays.iter().find(|a| &a.name == name) else { return Ok((Vec::new(), false)) };
                let values = match component {
                    Some(c) => a.component(*c),
                    None if a.components == 1 => a.values.clone(),
                    None => a.magnitude(),
                };
                let mut distinct: Vec<f32> = Vec::new();
                let labels = values.iter().filter(|v| v.is_finite()).all(|&v| {
                    if v.fract() != 0.0 {
                        return false;
                    }
                    if !distinct.contains(&v) {
                        distinct.push(v);
                    }
                    distinct.len() <= 16
                }) && !distinct.is_empty();
                Ok((if *cell { at_vertices(mesh, &values, labels) } else { values }, labels))
            }
        }
    }
}

/// Values per triangle as values per vertex, which is what the renderer interpolates: labels give
/// each vertex the label of a triangle it is the first corner of (each triangle is drawn in its
/// first corner's label), so only triangles along a border between labels can show a neighbour's;
/// amounts give each vertex the mean of its triangles'. NaN where no triangle has a value.
fn at_vertices(mesh: &Mesh, per_triangle: &[f32], labels: bool) -> Vec<f32> {
    let n = mesh.positions.len();
    if labels {
        let mut out = vec![f32::NAN; n];
        // Any triangle's label first, then a triangle whose first corner the vertex is.
        for (t, v) in mesh.triangles.iter().zip(per_triangle) {
            for &c in t {
                if out[c as usize].is_nan() {
                    out[c as usize] = *v;
                }
            }
        }
        for (t, v) in mesh.triangles.iter().zip(per_triangle) {
            out[t[0] as usize] = *v;
        }
        return out;
    }
    let (mut sum, mut count) = (vec![0.0f64; n], vec![0u32; n]);
    for (t, v) in mesh.triangles.iter().zip(per_triangle).filter(|(_, v)| v.is_finite()) {
        for &c in t {
            sum[c as usize] += f64::from(*v);
            count[c as usize] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &k)| if k == 0 { f32::NAN } else { (s / f64::from(k)) as f32 }).collect()
}

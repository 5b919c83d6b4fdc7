//! `vena-volume` owns segmentation volumes: it reads label maps and grey-level images from NIfTI-1/2
//! (`.nii`, `.nii.gz`), NRRD (`.nrrd`, `.nhdr`, Slicer's `.seg.nrrd` with its segment names and
//! colours), MetaImage (`.mha`, `.mhd`), VTK ImageData (`.vti`) and DICOM series (a folder, a
//! DICOMDIR or a file of one; [`dicom`]) into one [`Volume`] whose voxels
//! are placed in physical LPS coordinates (as 3D Slicer and ITK place them), and turns it into a
//! smooth surface per label ([`surface`]), a [`vena_mesh::Mesh`] with one group per label. Headers
//! are checked before any large allocation. It depends on vena-mesh only.

pub mod dicom;
pub mod error;
pub mod meta;
pub mod nifti;
pub mod nrrd;
mod samples;
pub mod segment;
pub mod slice;
pub mod surface;
pub mod vti;

use std::path::Path;

use glam::{DMat4, DVec3};
use rayon::prelude::*;

pub use error::{ErrorKind, VolumeError};
pub use samples::{Samples, ScalarType};
pub use surface::{Inside, SurfaceOptions, surface};

/// The farthest from the origin (mm) a volume's grid may reach.
pub const MAX_REACH_MM: f64 = 1e6;

/// The most voxels a volume may have (1 GiB of 8-bit values, 4 GiB of float32).
pub const MAX_VOXELS: u64 = 1 << 30;

/// A 3-D image: values on a grid, and where each voxel centre is in the patient.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    /// Voxels along i, j, k; i varies fastest in `values`.
    pub dims: [usize; 3],
    /// Each voxel's value (after the file's scaling, e.g. NIfTI's scl_slope), in the file's own
    /// type where that is narrower than float32.
    pub values: Samples,
    /// Voxel index (i, j, k) to physical LPS millimetres (voxel centres at whole indices).
    pub ijk_to_lps: DMat4,
    /// The file's sample type.
    pub scalar: ScalarType,
    /// Named labels from the file (Slicer's segments), if it has any.
    pub segments: Vec<Segment>,
    /// Why the file itself says its values are labels (Slicer's segments, a NIfTI label intent).
    pub says_labels: Option<String>,
    /// What the reader noticed and the user should know (a data file outside the header's
    /// folder); never fatal.
    pub warnings: Vec<String>,
    /// Where the placement came from, for `vena info` (e.g. "NIfTI sform (scanner), RAS → LPS").
    pub placement: String,
    pub format: Format,
}

/// Labels are below this: float32 samples hold whole numbers exactly only up to 2²⁴, and a
/// sample of 2²⁴ may be a rounded 2²⁴ + 1.
pub const MAX_LABEL: u32 = 1 << 24;
/// The most labels a label map may have (its surfaces are told apart by 16-bit indices).
pub const MAX_LABELS: usize = 65_535;
/// The most distinct values a volume may have to be taken as a label map without being asked.
pub const AUTO_LABELS: usize = 255;

/// How to read a volume's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reading {
    /// As the file and its values say ([`Volume::kind`]).
    #[default]
    Auto,
    /// One surface per label.
    Labels,
    /// One surface at a level.
    Grey,
}

/// What a volume's values were taken as, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Kind {
    pub labels: bool,
    pub why: String,
}

/// A named label of a segmentation.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub value: u32,
    pub name: String,
    /// sRGB, 0–1.
    pub colour: Option<[f32; 3]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Nifti,
    Nrrd,
    MetaImage,
    Vti,
    Dicom,
}

impl Format {
    /// The format a file's name says, if it is a volume's.
    pub fn from_path(path: &Path) -> Option<Format> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        let ends = |s: &str| name.ends_with(s);
        if ends(".nii") || ends(".nii.gz") {
            Some(Format::Nifti)
        } else if ends(".nrrd") || ends(".nhdr") {
            Some(Format::Nrrd)
        } else if ends(".mha") || ends(".mhd") {
            Some(Format::MetaImage)
        } else if ends(".vti") {
            Some(Format::Vti)
        } else {
            None
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Format::Nifti => "NIfTI",
            Format::Nrrd => "NRRD",
            Format::MetaImage => "MetaImage",
            Format::Vti => "VTK ImageData (VTI)",
            Format::Dicom => "DICOM series",
        }
    }
}

/// Whether `path` names a volume (by its extension), or is DICOM (a folder, a DICOMDIR, a file
/// that says it is).
pub fn is_volume(path: &Path) -> bool {
    Format::from_path(path).is_some() || dicom::is_dicom(path)
}

/// Reads a volume file, or the largest series of a DICOM folder.
pub fn read(path: &Path) -> Result<Volume, VolumeError> {
    read_with(path, &dicom::DicomOptions::default())
}

/// [`read`], with the DICOM series to read (and progress and cancel while its slices decode).
pub fn read_with(path: &Path, options: &dicom::DicomOptions) -> Result<Volume, VolumeError> {
    if Format::from_path(path).is_none() && dicom::is_dicom(path) {
        let volume = dicom::read(path, options)?;
        return checked(volume, path);
    }
    regular_file(path, "the file").map_err(|k| k.at(path))?;
    read_input(&Input::File(path))
}

/// Refuses what is not a regular file (a device such as /dev/zero, a FIFO, a directory, or a
/// link to one) before it is opened: reading one never ends, or never starts.
pub(crate) fn regular_file(path: &Path, what: &str) -> Result<(), ErrorKind> {
    let meta = std::fs::metadata(path)
        .map_err(|e| ErrorKind::Io(std::io::Error::new(e.kind(), format!("{what} {}: {e}", path.display()))))?;
    if meta.is_file() {
        Ok(())
    } else {
        let kind = if meta.is_dir() { "a directory" } else { "a device, FIFO or socket" };
        Err(ErrorKind::Unsupported(format!("{what} {} is {kind}, not a regular file", path.display())))
    }
}

/// Opens the data file a header names (NRRD `data file`, MetaImage `ElementDataFile`), beside
/// the header; only a regular file. A file outside the header's folder (an absolute path, `..`,
/// a link out of it) is read with a warning: a header from elsewhere can name any file.
pub(crate) fn open_data_file(
    header: &Path,
    name: &str,
    warnings: &mut Vec<String>,
) -> Result<std::fs::File, ErrorKind> {
    let folder = header.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let at = folder.join(name);
    regular_file(&at, "the data file")?;
    let inside = match (folder.canonicalize(), at.canonicalize()) {
        (Ok(f), Ok(a)) => a.starts_with(f),
        _ => false,
    };
    if !inside {
        warnings.push(format!(
            "the data file {} is outside the header's folder: check that the header is the one you meant",
            vena_mesh::text::printable(&at.display().to_string(), 300)
        ));
    }
    std::fs::File::open(&at)
        .map_err(|e| ErrorKind::Io(std::io::Error::new(e.kind(), format!("the data file {}: {e}", at.display()))))
}

/// Reads a volume from bytes in memory; `name` gives its format (by extension) and stands for
/// the file in messages (a detached data file is looked for beside it).
pub fn read_bytes(bytes: &[u8], name: &Path) -> Result<Volume, VolumeError> {
    read_input(&Input::Bytes(bytes, name))
}

fn read_input(input: &Input<'_>) -> Result<Volume, VolumeError> {
    let path = input.path();
    let format = Format::from_path(path).ok_or_else(|| {
        ErrorKind::Unsupported("not a volume file (.nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .vti)".into()).at(path)
    })?;
    let result = match format {
        Format::Nifti => nifti::read(input),
        Format::Nrrd => nrrd::read(input),
        Format::MetaImage => meta::read(input),
        Format::Vti => vti::read(input),
        Format::Dicom => {
            return Err(
                ErrorKind::Unsupported("a DICOM series is read from its files, not from memory".into()).at(path)
            );
        }
    };
    checked(result.map_err(|k| k.at(path))?, path)
}

/// A volume whose placement is usable and within reach.
fn checked(volume: Volume, path: &Path) -> Result<Volume, VolumeError> {
    // Every corner of the grid must lie well within single precision, where surfaces are kept.
    let m = volume.ijk_to_lps;
    let reach = m.w_axis.truncate().abs()
        + m.x_axis.truncate().abs() * (volume.dims[0] as f64 + 1.0)
        + m.y_axis.truncate().abs() * (volume.dims[1] as f64 + 1.0)
        + m.z_axis.truncate().abs() * (volume.dims[2] as f64 + 1.0);
    let reach = reach.max_element();
    if !spans_space(m) {
        return Err(
            error::header(format!("{}: the voxel placement is not a usable transform", volume.placement)).at(path)
        );
    }
    // No scanner places a voxel a kilometre out: such an origin or spacing is a broken header,
    // and its surface (in float32) would be rounded to nothing.
    if reach > MAX_REACH_MM {
        return Err(error::header(format!(
            "{}: the grid reaches {reach:.3e} mm from the origin, more than {MAX_REACH_MM:.0e} mm: its origin or spacing is wrong",
            volume.placement
        ))
        .at(path));
    }
    Ok(volume)
}

/// Where a reader's bytes come from.
pub(crate) enum Input<'a> {
    File(&'a Path),
    Bytes(&'a [u8], &'a Path),
}

impl<'a> Input<'a> {
    pub fn path(&self) -> &'a Path {
        match self {
            Input::File(p) | Input::Bytes(_, p) => p,
        }
    }

    pub fn open(&self) -> std::io::Result<Box<dyn std::io::BufRead + 'a>> {
        Ok(match self {
            Input::File(p) => Box::new(std::io::BufReader::new(std::fs::File::open(p)?)),
            Input::Bytes(b, _) => Box::new(*b),
        })
    }

    pub fn len(&self) -> std::io::Result<u64> {
        match self {
            Input::File(p) => Ok(std::fs::metadata(p)?.len()),
            Input::Bytes(b, _) => Ok(b.len() as u64),
        }
    }

    pub fn bytes(&self) -> std::io::Result<std::borrow::Cow<'a, [u8]>> {
        match self {
            Input::File(p) => Ok(std::fs::read(p)?.into()),
            Input::Bytes(b, _) => Ok((*b).into()),
        }
    }
}

impl Volume {
    /// A float32 image of `values` on a grid placed by `ijk_to_lps`, made here (a derived field,
    /// a test's phantom), with nothing read from a file.
    pub fn made(dims: [usize; 3], values: Vec<f32>, ijk_to_lps: DMat4, placement: &str) -> Volume {
        Volume {
            dims,
            values: Samples::from(values).in_rows(dims[0]),
            ijk_to_lps,
            scalar: ScalarType::F32,
            segments: Vec::new(),
            says_labels: None,
            warnings: Vec::new(),
            placement: placement.to_owned(),
            format: Format::Nifti,
        }
    }

    pub fn voxel_count(&self) -> usize {
        self.dims.iter().product()
    }

    /// The volume of one voxel, in mm³.
    pub fn voxel_volume(&self) -> f64 {
        let m = self.ijk_to_lps;
        m.x_axis.truncate().cross(m.y_axis.truncate()).dot(m.z_axis.truncate()).abs()
    }

    /// The spacing along i, j and k, in mm.
    pub fn spacing(&self) -> [f64; 3] {
        let m = self.ijk_to_lps;
        [m.x_axis.truncate().length(), m.y_axis.truncate().length(), m.z_axis.truncate().length()]
    }

    /// The physical LPS position of voxel coordinates (i, j, k), whole or not.
    pub fn position(&self, ijk: DVec3) -> DVec3 {
        self.ijk_to_lps.transform_point3(ijk)
    }

    /// Each non-zero whole value below [`MAX_LABEL`] and its voxel count, in increasing
    /// order of value; counting stops past [`MAX_LABELS`] distinct values.
    pub fn labels(&self) -> Vec<(u32, u64)> {
        const SMALL: usize = 1 << 16;
        // Chunks of 1 MB of float32 at most, decoded one at a time on each thread.
        let (small, large) = self
            .values
            .par_chunks(1 << 18, |_, values| {
                let mut small = vec![0u64; SMALL];
                let mut large = std::collections::BTreeMap::new();
                for &v in values {
                    if v > 0.0 && v.fract() == 0.0 && v < MAX_LABEL as f32 {
                        if (v as usize) < SMALL {
                            small[v as usize] += 1;
                        } else if large.len() <= MAX_LABELS {
                            *large.entry(v as u32).or_insert(0u64) += 1;
                        }
                    }
                }
                (small, large)
            })
            .reduce(
                || (vec![0u64; SMALL], std::collections::BTreeMap::new()),
                |(mut a, mut x), (b, y)| {
                    a.iter_mut().zip(&b).for_each(|(a, b)| *a += b);
                    for (k, v) in y {
                        *x.entry(k).or_insert(0) += v;
                    }
                    (a, x)
                },
            );
        let mut out: Vec<(u32, u64)> =
            small.iter().enumerate().filter(|(_, n)| **n > 0).map(|(v, &n)| (v as u32, n)).collect();
        out.extend(large);
        out.truncate(MAX_LABELS + 1);
        out
    }

    /// Whether the values are labels (one surface each) or a grey-level image (one surface at a
    /// level), and why, as `reading` asks or (`Auto`) as the file and its values say: the file's
    /// own word (segments, a NIfTI label intent) first; else labels are whole numbers from 0,
    /// at most [`AUTO_LABELS`] of them, and neighbouring labelled voxels mostly share a value
    /// (an image's change from voxel to voxel).
    pub fn kind(&self, reading: Reading) -> Result<Kind, ErrorKind> {
        let labels = |why: String| Ok(Kind { labels: true, why });
        let grey = |why: String| Ok(Kind { labels: false, why });
        match reading {
            Reading::Grey => return grey("read as a grey-level image, as asked".into()),
            Reading::Labels => {
                if let Some(v) = self.values.find_any(|v| !(v >= 0.0 && v.fract() == 0.0)) {
                    return Err(ErrorKind::Unsupported(format!(
                        "read as labels, but it has the value {v}: labels are whole numbers from 0"
                    )));
                }
                if let Some(v) = self.values.find_any(|v| v >= MAX_LABEL as f32) {
                    return Err(ErrorKind::Unsupported(format!(
                        "label {v} is 2²⁴ ({MAX_LABEL}) or more, where float32 samples cannot tell \
                         labels apart: renumber the labels below it"
                    )));
                }
                return labels("read as labels, as asked".into());
            }
            Reading::Auto => {}
        }
        if let Some(why) = &self.says_labels {
            return labels(format!("a label map: {why}"));
        }
        // One pass for both: a value that is no label, or one float32 cannot keep apart.
        let unfit = |v: f32| !(v >= 0.0 && v.fract() == 0.0) || v >= MAX_LABEL as f32;
        if let Some(v) = self.values.find_any(unfit) {
            return grey(if v.is_finite() && v >= MAX_LABEL as f32 {
                format!("an image: it has the value {v}, at or above 2²⁴ where float32 cannot keep labels apart")
            } else {
                format!("an image: it has the value {v}, which is no label (give --labels to insist)")
            });
        }
        let found = self.labels();
        if found.len() > AUTO_LABELS {
            return grey(format!(
                "an image: it has {} distinct values, more than the {AUTO_LABELS} a label map is taken to have \
                 (give --labels to make one surface for each)",
                if found.len() > MAX_LABELS { format!("over {MAX_LABELS}") } else { found.len().to_string() }
            ));
        }
        let changing = self.neighbours_that_differ();
        if changing > 0.3 {
            return grey(format!(
                "an image: {:.0} % of neighbouring non-zero voxels differ, as an image's values do \
                 (give --labels to make one surface for each of its {} values)",
                100.0 * changing,
                found.len()
            ));
        }
        labels(format!("a label map: {} distinct whole values", found.len()))
    }

    /// Of pairs of neighbouring voxels (along i) that are both non-zero, the fraction whose values
    /// differ: near 0 in a label map (only where labels meet), high in an image (noise, gradients).
    fn neighbours_that_differ(&self) -> f64 {
        let nx = self.dims[0];
        if nx < 2 {
            return 0.0;
        }
        let rows = self.values.len() / nx;
        let step = (rows / 200_000).max(1);
        let (both, differ) = (0..rows)
            .into_par_iter()
            .step_by(step)
            .map(|r| {
                let mut buf = Vec::new();
                let row = self.values.slice_into(r * nx..(r + 1) * nx, &mut buf);
                let mut out = (0u64, 0u64);
                for w in row.windows(2) {
                    if w[0] != 0.0 && w[1] != 0.0 {
                        out.0 += 1;
                        out.1 += u64::from(w[0] != w[1]);
                    }
                }
                out
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        if both == 0 { 0.0 } else { differ as f64 / both as f64 }
    }

    /// The segment's name for a label, or "label N".
    pub fn label_name(&self, value: u32) -> String {
        self.segments.iter().find(|s| s.value == value).map_or_else(|| format!("label {value}"), |s| s.name.clone())
    }

    /// The least and greatest finite value (an Inf or NaN voxel would poison every default made
    /// from it).
    pub fn range(&self) -> [f32; 2] {
        self.values
            .par_chunks(1 << 18, |_, values| {
                values
                    .iter()
                    .filter(|v| v.is_finite())
                    .fold([f32::INFINITY, f32::NEG_INFINITY], |[lo, hi], &v| [lo.min(v), hi.max(v)])
            })
            .reduce(|| [f32::INFINITY, f32::NEG_INFINITY], |[a, b], [c, d]| [a.min(c), b.max(d)])
    }
}

/// What a volume is and what its surfaces are of, for `vena info`: the grid, its placement, and
/// each label's voxels and volume in mm³.
pub fn describe(volume: &Volume, made: &surface::Made) -> String {
    let [sx, sy, sz] = volume.spacing();
    let [nx, ny, nz] = volume.dims;
    let kind = if made.level.is_some() { "image" } else { "label map" };
    let mut out = format!(
        "{} {kind}, {nx} × {ny} × {nz} voxels of {sx:.4} × {sy:.4} × {sz:.4} mm ({}, {} byte{} a voxel, {} in memory with rows of one value kept as one), placed by {}; read as {}; surfaces in LPS mm",
        volume.format.name(),
        volume.scalar.name(),
        volume.values.bytes_per_voxel(),
        if volume.values.bytes_per_voxel() == 1 { "" } else { "s" },
        vena_mesh::stats::byte_size(volume.values.bytes() as u64),
        volume.placement,
        made.why
    );
    let cubic = volume.voxel_volume();
    for &(value, voxels) in &made.labels {
        let what = match made.level {
            Some(l) => match made.below {
                Some((true, why)) => format!("below {l} ({why}; --inside above for the other)"),
                Some((false, why)) => format!("at or above {l} ({why}; --inside below for the other)"),
                None => format!("at or above {l}"),
            },
            None if volume.segments.iter().any(|s| s.value == value) => {
                format!("{} (label {value})", volume.label_name(value))
            }
            None => volume.label_name(value),
        };
        out.push_str(&format!("; {what}: {voxels} voxels, {:.1} mm³", voxels as f64 * cubic));
    }
    for w in &volume.warnings {
        out.push_str(&format!("; warning: {w}"));
    }
    if made.mended > 0 {
        out.push_str(&format!(
            "; {} voxels joined a label where two of its voxels touched along an edge only",
            made.mended
        ));
    }
    out
}

/// Checks a header's grid before anything is allocated for it.
pub(crate) fn check_dims(dims: &[i64]) -> Result<[usize; 3], ErrorKind> {
    if dims.is_empty() || dims.len() > 3 {
        return Err(error::header(format!("{} dimensions: Vena reads 3-D volumes (or 2-D, as one slice)", dims.len())));
    }
    let mut out = [1usize; 3];
    for (k, &d) in dims.iter().enumerate() {
        if d < 1 {
            return Err(error::header(format!("size {d} along axis {}: sizes must be at least 1", k + 1)));
        }
        out[k] = usize::try_from(d).map_err(|_| error::header(format!("size {d} is too large")))?;
    }
    let voxels = out.iter().try_fold(1u64, |a, &d| a.checked_mul(d as u64));
    match voxels {
        Some(n) if n <= MAX_VOXELS => Ok(out),
        _ => Err(error::header(format!(
            "{} × {} × {} voxels: more than Vena opens ({MAX_VOXELS})",
            out[0], out[1], out[2]
        ))),
    }
}

/// Whether a voxel-to-patient transform is finite and its three axes span 3-D space, whatever
/// their size (1e-4 mm voxels have a determinant of 1e-12 and are fine): the volume of the
/// axes' box against the product of their lengths.
pub(crate) fn spans_space(m: DMat4) -> bool {
    let [x, y, z] = [m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate()];
    let lengths = x.length() * y.length() * z.length();
    m.is_finite() && lengths > 0.0 && lengths.is_finite() && (x.cross(y).dot(z).abs() / lengths) > 1e-6
}

/// RAS (NIfTI's space) to LPS: x and y change sign.
pub(crate) fn ras_to_lps(m: DMat4) -> DMat4 {
    DMat4::from_scale(DVec3::new(-1.0, -1.0, 1.0)) * m
}

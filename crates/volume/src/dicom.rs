//! DICOM series: a folder (read recursively), a DICOMDIR or one file of a series, its files
//! grouped by SeriesInstanceUID; one series read into a [`Volume`] placed as ITK (GDCM's
//! IPPSorter) and SimpleITK's ImageSeriesReader place it. The slices are ordered by
//! ImagePositionPatient projected on the normal of ImageOrientationPatient (never by file name or
//! InstanceNumber), the spacing between them comes from those positions (not SliceThickness),
//! Rescale Slope and Intercept give the modality's units (Hounsfield units for CT), and an
//! enhanced multi-frame object gives one slice per frame from its functional groups. Unevenly
//! spaced slices (a missing one) are resampled to the usual spacing, and the warning names the
//! gap. Pixel data is decoded by dicom-rs in pure Rust: uncompressed (implicit and explicit VR),
//! deflate, RLE, JPEG baseline, extended and lossless, JPEG 2000; what it cannot decode is named.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use dicom_dictionary_std::tags;
use dicom_object::{DefaultDicomObject, InMemDicomObject, OpenFileOptions};
use dicom_pixeldata::{ConvertOptions, ModalityLutOption, PixelDecoder};
use glam::{DMat4, DVec3, DVec4};
use rayon::prelude::*;

use crate::error::{ErrorKind, VolumeError};
use crate::{Format, Samples, ScalarType, Volume};

/// The most files a folder may hold for a scan (a folder of 100 000 files is not a series).
pub const MAX_FILES: usize = 100_000;
/// The largest file that is read (a CT slice is under 1 MB; an enhanced CT of 1 000 frames of
/// 512² int16 is 0.5 GB).
pub const MAX_FILE_BYTES: u64 = 4 << 30;
/// Slices closer than this fraction of the usual spacing are at one position.
const SAME_POSITION: f64 = 1e-3;
/// A spacing that differs from the usual one by more than this fraction is a gap.
const UNEVEN: f64 = 0.01;

/// What a folder holds.
#[derive(Debug, Clone, Default)]
pub struct Scan {
    pub series: Vec<Series>,
    /// Files that are not DICOM images, with why (the first 20), and how many there were.
    pub skipped: Vec<(PathBuf, String)>,
    pub skipped_count: usize,
}

/// One series of a scan.
#[derive(Debug, Clone)]
pub struct Series {
    /// Its SeriesInstanceUID.
    pub uid: String,
    /// SeriesNumber, when the files give one.
    pub number: Option<i64>,
    pub modality: String,
    pub description: String,
    pub rows: u32,
    pub columns: u32,
    /// The slices: one per single-frame file, one per frame of a multi-frame one.
    pub slices: usize,
    pub files: usize,
    /// PixelSpacing (between rows, between columns), mm.
    pub pixel_spacing: Option<[f64; 2]>,
    /// The transfer syntaxes of its files, by name.
    pub transfer_syntaxes: Vec<String>,
    /// Why it cannot be read as a volume, when it cannot (a transfer syntax without a decoder,
    /// colour images, no positions).
    pub unsupported: Option<String>,
    frames: Vec<Frame>,
}

impl Series {
    /// Voxels when read whole.
    pub fn voxels(&self) -> u64 {
        u64::from(self.rows) * u64::from(self.columns) * self.slices as u64
    }

    /// The spacing between slices its positions give (the median), if they give one.
    pub fn slice_spacing(&self) -> Option<f64> {
        let o = self.frames.first()?.orientation?;
        let normal = normal(&o);
        let mut at: Vec<f64> = self.frames.iter().filter_map(|f| f.position.map(|p| p.dot(normal))).collect();
        at.sort_by(f64::total_cmp);
        let gaps: Vec<f64> = at.windows(2).map(|w| w[1] - w[0]).collect();
        usual_gap(&gaps)
    }

    /// How it is named in messages: its number and description, or its UID.
    pub fn name(&self) -> String {
        match (self.number, self.description.is_empty()) {
            (Some(n), false) => format!("series {n} ({})", self.description),
            (Some(n), true) => format!("series {n}"),
            (None, _) => format!("series {}", self.uid),
        }
    }
}

/// The median of the gaps between sorted slice positions that are above 0 (the usual spacing).
fn usual_gap(gaps: &[f64]) -> Option<f64> {
    let mut g: Vec<f64> = gaps.iter().copied().filter(|g| *g > 0.0).collect();
    g.sort_by(f64::total_cmp);
    g.get(g.len() / 2).copied()
}

/// One slice: a frame of a file, with where it is.
#[derive(Debug, Clone)]
struct Frame {
    path: PathBuf,
    frame: u32,
    position: Option<DVec3>,
    orientation: Option<[f64; 6]>,
    pixel_spacing: Option<[f64; 2]>,
    /// Rescale slope and intercept.
    rescale: (f64, f64),
}

/// Whether `path` is read as DICOM: a folder, a DICOMDIR, a `.dcm` file, or a file that starts
/// with DICOM's preamble and "DICM".
pub fn is_dicom(path: &Path) -> bool {
    if path.is_dir() {
        return true;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if name == "dicomdir" || name.ends_with(".dcm") || name.ends_with(".dicom") {
        return true;
    }
    let mut head = [0u8; 132];
    std::fs::File::open(path).and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head)).is_ok()
        && &head[128..] == b"DICM"
}

/// How to read a series.
#[derive(Clone, Default)]
pub struct DicomOptions {
    /// `N` (SeriesNumber), the SeriesInstanceUID, or `None` for the largest volume series.
    pub series: Option<String>,
    pub progress: vena_mesh::Progress,
    pub cancel: vena_mesh::Cancel,
}

/// The folder a path stands for: a folder itself, or the folder of a DICOMDIR or a file.
fn folder_of(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.to_path_buf()
    } else {
        path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf()
    }
}

/// Every series under `path` (a folder, read recursively; a DICOMDIR or a file stands for its
/// folder), from the files' headers only.
pub fn scan(path: &Path) -> Result<Scan, VolumeError> {
    scan_with(path, &vena_mesh::Progress::none(), &vena_mesh::Cancel::never())
}

fn scan_with(path: &Path, progress: &vena_mesh::Progress, cancel: &vena_mesh::Cancel) -> Result<Scan, VolumeError> {
    let root = folder_of(path);
    let files = list_files(&root).map_err(|k| k.at(&root))?;
    let mut by_series: BTreeMap<String, Series> = BTreeMap::new();
    let mut scan = Scan::default();
    let headers: Vec<(PathBuf, Result<Header, String>)> = files
        .par_iter()
        .map(|p| {
            if cancel.is_cancelled() {
                return (p.clone(), Err("cancelled".to_owned()));
            }
            (p.clone(), header_of(p))
        })
        .collect();
    if cancel.is_cancelled() {
        return Err(ErrorKind::Cancelled.at(&root));
    }
    progress.report("Reading the DICOM headers", 0.1);
    for (p, h) in headers {
        match h {
            Ok(h) => {
                let s = by_series.entry(h.series_uid.clone()).or_insert_with(|| Series {
                    uid: h.series_uid.clone(),
                    number: h.series_number,
                    modality: h.modality.clone(),
                    description: h.description.clone(),
                    rows: h.rows,
                    columns: h.columns,
                    slices: 0,
                    files: 0,
                    pixel_spacing: h.frames.first().and_then(|f| f.pixel_spacing),
                    transfer_syntaxes: Vec::new(),
                    unsupported: None,
                    frames: Vec::new(),
                });
                s.files += 1;
                s.slices += h.frames.len();
                if !s.transfer_syntaxes.contains(&h.transfer_syntax) {
                    s.transfer_syntaxes.push(h.transfer_syntax.clone());
                }
                if s.unsupported.is_none() {
                    s.unsupported = h.unsupported.clone();
                }
                if h.rows != s.rows || h.columns != s.columns {
                    s.unsupported.get_or_insert_with(|| {
                        format!(
                            "{} is {}×{} where the series' first file is {}×{}: not one volume",
                            shown(&p),
                            h.columns,
                            h.rows,
                            s.columns,
                            s.rows
                        )
                    });
                }
                s.frames.extend(h.frames);
            }
            Err(why) => {
                scan.skipped_count += 1;
                if scan.skipped.len() < 20 {
                    scan.skipped.push((p, why));
                }
            }
        }
    }
    scan.series = by_series.into_values().collect();
    for s in &mut scan.series {
        if s.unsupported.is_none() && s.frames.iter().any(|f| f.position.is_none() || f.orientation.is_none()) {
            if s.slices > 1 {
                s.unsupported = Some(
                    "its slices have no ImagePositionPatient or ImageOrientationPatient: they cannot be placed"
                        .to_owned(),
                );
            }
        }
    }
    for s in &mut scan.series {
        if s.unsupported.is_none()
            && let Err((path, why)) = layout(s)
        {
            s.unsupported = Some(format!("{}: {why}", shown(&path)));
        }
    }
    // Largest first, then by number.
    scan.series.sort_by(|a, b| b.voxels().cmp(&a.voxels()).then(a.number.cmp(&b.number)));
    Ok(scan)
}

/// The files under `root`, recursively, in name order (at most [`MAX_FILES`]); hidden files and
/// DICOMDIR itself (an index, not an image) are left out.
fn list_files(root: &Path) -> Result<Vec<PathBuf>, ErrorKind> {
    let mut out = Vec::new();
    let mut stack = vec![(root.to_path_buf(), 0usize)];
    while let Some((dir, depth)) = stack.pop() {
        let entries = std::fs::read_dir(&dir)
            .map_err(|e| ErrorKind::Io(std::io::Error::new(e.kind(), format!("the folder {}: {e}", dir.display()))))?;
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().to_string();
            if name.starts_with('.') || name.eq_ignore_ascii_case("DICOMDIR") {
                continue;
            }
            // Links are followed to files only: a link to a folder above would never end.
            let Ok(kind) = entry.file_type() else { continue };
            if kind.is_dir() {
                if depth < 16 {
                    stack.push((path, depth + 1));
                }
            } else if path.is_file() {
                out.push(path);
                if out.len() > MAX_FILES {
                    return Err(ErrorKind::TooLarge(format!(
                        "{} holds over {MAX_FILES} files: give the folder of one study",
                        root.display()
                    )));
                }
            }
        }
    }
    out.sort();
    Ok(out)
}

/// What a file's header says.
struct Header {
    series_uid: String,
    series_number: Option<i64>,
    modality: String,
    description: String,
    rows: u32,
    columns: u32,
    transfer_syntax: String,
    unsupported: Option<String>,
    frames: Vec<Frame>,
}

fn shown(path: &Path) -> String {
    vena_mesh::text::printable(&path.display().to_string(), 200)
}

fn open(path: &Path, pixels: bool) -> Result<DefaultDicomObject, String> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > MAX_FILE_BYTES {
        return Err(format!("{size} bytes, over the {MAX_FILE_BYTES} read"));
    }
    let options = OpenFileOptions::new();
    let options = if pixels { options } else { options.read_until(tags::PIXEL_DATA) };
    options.open_file(path).map_err(|e| vena_mesh::text::printable(&e.to_string(), 200))
}

fn text(obj: &InMemDicomObject, tag: dicom_object::Tag) -> Option<String> {
    let e = obj.element_opt(tag).ok()??;
    let s = e.to_str().ok()?;
    let s = s.trim_matches(|c: char| c == '\0' || c.is_whitespace());
    (!s.is_empty()).then(|| vena_mesh::text::printable(s, 200))
}

fn int(obj: &InMemDicomObject, tag: dicom_object::Tag) -> Option<i64> {
    obj.element_opt(tag).ok()??.to_int::<i64>().ok()
}

fn floats(obj: &InMemDicomObject, tag: dicom_object::Tag) -> Option<Vec<f64>> {
    let v = obj.element_opt(tag).ok()??.to_multi_float64().ok()?;
    v.iter().all(|x| x.is_finite()).then_some(v)
}

fn float(obj: &InMemDicomObject, tag: dicom_object::Tag) -> Option<f64> {
    floats(obj, tag)?.first().copied()
}

/// The first item of a sequence.
fn item(obj: &InMemDicomObject, tag: dicom_object::Tag) -> Option<&InMemDicomObject> {
    obj.element_opt(tag).ok()??.items()?.first()
}

fn position(obj: &InMemDicomObject) -> Option<DVec3> {
    let p = floats(obj, tags::IMAGE_POSITION_PATIENT)?;
    (p.len() >= 3).then(|| DVec3::new(p[0], p[1], p[2]))
}

fn orientation(obj: &InMemDicomObject) -> Option<[f64; 6]> {
    let o = floats(obj, tags::IMAGE_ORIENTATION_PATIENT)?;
    if o.len() < 6 {
        return None;
    }
    let (r, c) = (DVec3::new(o[0], o[1], o[2]), DVec3::new(o[3], o[4], o[5]));
    // Two unit vectors at right angles, within what files write (six decimals).
    let unit = |v: DVec3| (v.length() - 1.0).abs() < 1e-3;
    (unit(r) && unit(c) && r.dot(c).abs() < 1e-3).then(|| {
        let (r, c) = (r.normalize(), c.normalize());
        [r.x, r.y, r.z, c.x, c.y, c.z]
    })
}

fn pixel_spacing(obj: &InMemDicomObject) -> Option<[f64; 2]> {
    let s = floats(obj, tags::PIXEL_SPACING)?;
    (s.len() >= 2 && s[0] > 0.0 && s[1] > 0.0).then(|| [s[0], s[1]])
}

fn rescale(obj: &InMemDicomObject) -> (f64, f64) {
    (float(obj, tags::RESCALE_SLOPE).unwrap_or(1.0), float(obj, tags::RESCALE_INTERCEPT).unwrap_or(0.0))
}

fn normal(o: &[f64; 6]) -> DVec3 {
    DVec3::new(o[0], o[1], o[2]).cross(DVec3::new(o[3], o[4], o[5]))
}

/// The transfer syntaxes dicom-rs decodes here, and what the others are.
fn transfer_syntax(uid: &str) -> (String, Option<String>) {
    let uid = uid.trim_end_matches('\0').trim();
    match dicom_transfer_syntax(uid) {
        Some((name, true)) => (name.to_owned(), None),
        Some((name, false)) => (
            name.to_owned(),
            Some(format!("its pixel data is {name}, which Vena cannot decode (no pure-Rust decoder)")),
        ),
        None => (uid.to_owned(), Some(format!("its transfer syntax {uid} is not known"))),
    }
}

/// A transfer syntax's name and whether its pixel data is decoded.
fn dicom_transfer_syntax(uid: &str) -> Option<(&'static str, bool)> {
    Some(match uid {
        "1.2.840.10008.1.2" => ("Implicit VR Little Endian", true),
        "1.2.840.10008.1.2.1" => ("Explicit VR Little Endian", true),
        "1.2.840.10008.1.2.1.99" => ("Deflated Explicit VR Little Endian", true),
        "1.2.840.10008.1.2.2" => ("Explicit VR Big Endian", true),
        "1.2.840.10008.1.2.5" => ("RLE Lossless", true),
        "1.2.840.10008.1.2.4.50" => ("JPEG Baseline", true),
        "1.2.840.10008.1.2.4.51" => ("JPEG Extended", true),
        "1.2.840.10008.1.2.4.57" => ("JPEG Lossless", true),
        "1.2.840.10008.1.2.4.70" => ("JPEG Lossless, first-order prediction", true),
        "1.2.840.10008.1.2.4.80" => ("JPEG-LS Lossless", false),
        "1.2.840.10008.1.2.4.81" => ("JPEG-LS Near-Lossless", false),
        "1.2.840.10008.1.2.4.90" => ("JPEG 2000 Lossless", true),
        "1.2.840.10008.1.2.4.91" => ("JPEG 2000", true),
        "1.2.840.10008.1.2.4.201" | "1.2.840.10008.1.2.4.202" | "1.2.840.10008.1.2.4.203" => ("HTJ2K", true),
        "1.2.840.10008.1.2.4.100"
        | "1.2.840.10008.1.2.4.101"
        | "1.2.840.10008.1.2.4.102"
        | "1.2.840.10008.1.2.4.103"
        | "1.2.840.10008.1.2.4.104"
        | "1.2.840.10008.1.2.4.105"
        | "1.2.840.10008.1.2.4.106"
        | "1.2.840.10008.1.2.4.107"
        | "1.2.840.10008.1.2.4.108" => ("MPEG video", false),
        "1.2.840.10008.1.2.4.110" | "1.2.840.10008.1.2.4.111" | "1.2.840.10008.1.2.4.112" => ("JPEG XL", false),
        _ => return None,
    })
}

/// A file's header: its series, its slices and where they are. Not an image (a DICOMDIR, a
/// report, a file of another kind) is an `Err` with why.
fn header_of(path: &Path) -> Result<Header, String> {
    let obj = open(path, false)?;
    let Some(series_uid) = text(&obj, tags::SERIES_INSTANCE_UID) else {
        return Err("no SeriesInstanceUID (0020,000E)".to_owned());
    };
    let (Some(rows), Some(columns)) = (int(&obj, tags::ROWS), int(&obj, tags::COLUMNS)) else {
        return Err("not an image: no Rows (0028,0010) or Columns (0028,0011)".to_owned());
    };
    if !(1..=65535).contains(&rows) || !(1..=65535).contains(&columns) {
        return Err(format!("Rows (0028,0010) {rows} or Columns (0028,0011) {columns} out of 1 to 65535"));
    }
    let (transfer_syntax, mut unsupported) = transfer_syntax(obj.meta().transfer_syntax());
    let samples = int(&obj, tags::SAMPLES_PER_PIXEL).unwrap_or(1);
    if samples != 1 {
        unsupported.get_or_insert(format!("its images have {samples} samples a pixel (colour), not one value a voxel"));
    }
    let frames_n = int(&obj, tags::NUMBER_OF_FRAMES).unwrap_or(1).max(1);
    if frames_n > 100_000 {
        return Err(format!("NumberOfFrames (0028,0008) {frames_n} is over 100000"));
    }
    let modality = text(&obj, tags::MODALITY).unwrap_or_default();
    if modality == "SEG" {
        unsupported.get_or_insert("a DICOM SEG (segmentation) object, which Vena does not read yet".to_owned());
    }
    let base = Frame {
        path: path.to_path_buf(),
        frame: 0,
        position: position(&obj),
        orientation: orientation(&obj),
        pixel_spacing: pixel_spacing(&obj),
        rescale: rescale(&obj),
    };
    let mut frames = Vec::new();
    if frames_n > 1 {
        // Enhanced multi-frame: each frame's position in its functional groups, the rest shared
        // or per frame.
        let shared = item(&obj, tags::SHARED_FUNCTIONAL_GROUPS_SEQUENCE);
        let per_frame = obj
            .element_opt(tags::PER_FRAME_FUNCTIONAL_GROUPS_SEQUENCE)
            .ok()
            .flatten()
            .and_then(|e| e.items())
            .unwrap_or(&[]);
        let from_groups = |groups: Option<&InMemDicomObject>, f: &mut Frame| {
            let Some(g) = groups else { return };
            if let Some(p) = item(g, tags::PLANE_POSITION_SEQUENCE).and_then(position) {
                f.position = Some(p);
            }
            if let Some(o) = item(g, tags::PLANE_ORIENTATION_SEQUENCE).and_then(orientation) {
                f.orientation = Some(o);
            }
            if let Some(s) = item(g, tags::PIXEL_MEASURES_SEQUENCE).and_then(pixel_spacing) {
                f.pixel_spacing = Some(s);
            }
            if let Some(t) = item(g, tags::PIXEL_VALUE_TRANSFORMATION_SEQUENCE) {
                f.rescale = rescale(t);
            }
        };
        for k in 0..frames_n as usize {
            let mut f = Frame { frame: k as u32, ..base.clone() };
            if !per_frame.is_empty() || shared.is_some() {
                // A frame's own position, not the file's.
                f.position = None;
            }
            from_groups(shared, &mut f);
            from_groups(per_frame.get(k), &mut f);
            frames.push(f);
        }
        if frames.iter().any(|f| f.position.is_none()) {
            unsupported.get_or_insert(format!(
                "it is a file of {frames_n} frames without a position for each (PerFrameFunctionalGroupsSequence > PlanePositionSequence): not a volume"
            ));
        }
    } else {
        frames.push(base);
    }
    Ok(Header {
        series_uid,
        series_number: int(&obj, tags::SERIES_NUMBER),
        modality,
        description: text(&obj, tags::SERIES_DESCRIPTION).unwrap_or_default(),
        rows: rows as u32,
        columns: columns as u32,
        transfer_syntax,
        unsupported,
        frames,
    })
}

/// The series `choice` names (its number or UID), or the largest volume series, and what was
/// chosen and why (for a warning when there was a choice).
pub fn choose<'a>(scan: &'a Scan, choice: Option<&str>) -> Result<(&'a Series, Option<String>), ErrorKind> {
    let list = || {
        scan.series
            .iter()
            .map(|s| format!("{} ({}, {} slices)", s.name(), s.modality, s.slices))
            .collect::<Vec<_>>()
            .join("; ")
    };
    if scan.series.is_empty() {
        let why = match scan.skipped.first() {
            Some((p, why)) => format!(" ({} files skipped; {}: {why})", scan.skipped_count, shown(p)),
            None => String::new(),
        };
        return Err(ErrorKind::Unsupported(format!("no DICOM image series here{why}")));
    }
    if let Some(c) = choice {
        let c = c.trim();
        let found: Vec<&Series> =
            scan.series.iter().filter(|s| s.uid == c || s.number.is_some_and(|n| n.to_string() == c)).collect();
        let s = match found[..] {
            [s] => s,
            [] => return Err(ErrorKind::Unsupported(format!("--series {c}: no such series; there are {}", list()))),
            _ => {
                let uids: Vec<String> = found.iter().map(|s| format!("{} ({})", s.uid, s.description)).collect();
                return Err(ErrorKind::Unsupported(format!(
                    "--series {c}: {} series have that number: give the UID of one ({})",
                    found.len(),
                    uids.join(", ")
                )));
            }
        };
        if let Some(why) = &s.unsupported {
            return Err(ErrorKind::Unsupported(format!("{} cannot be read: {why}", s.name())));
        }
        return Ok((s, None));
    }
    let readable: Vec<&Series> = scan.series.iter().filter(|s| s.unsupported.is_none()).collect();
    let Some(&first) = readable.first() else {
        let s = &scan.series[0];
        return Err(ErrorKind::Unsupported(format!(
            "no series here can be read as a volume: {} cannot, {}",
            s.name(),
            s.unsupported.clone().unwrap_or_default()
        )));
    };
    let note = (scan.series.len() > 1).then(|| {
        format!(
            "{} of {} series read: {} ({} slices), the largest volume; --series N or UID reads another (vena info lists them)",
            1,
            scan.series.len(),
            first.name(),
            first.slices
        )
    });
    Ok((first, note))
}

/// Reads the series `options.series` names under `path`: by default the series of the file
/// `path` names, or the largest volume series of a folder or DICOMDIR.
pub fn read(path: &Path, options: &DicomOptions) -> Result<Volume, VolumeError> {
    let scan = scan_with(path, &options.progress, &options.cancel)?;
    let own = match (&options.series, path.is_file(), path.file_name()) {
        (None, true, Some(name)) if !name.eq_ignore_ascii_case("DICOMDIR") => {
            Some(header_of(path).map_err(|why| ErrorKind::Header(why).at(path))?.series_uid)
        }
        _ => None,
    };
    let choice = options.series.as_deref().or(own.as_deref());
    let (series, note) = choose(&scan, choice).map_err(|k| k.at(path))?;
    let mut volume = read_series(series, options)?;
    if let Some(n) = note {
        volume.warnings.insert(0, n);
    }
    if scan.skipped_count > 0 {
        volume.warnings.push(format!("{} files that are not DICOM images were skipped", scan.skipped_count));
    }
    Ok(volume)
}

/// The stored values of every slice, in one of the types a volume keeps.
enum Stored {
    U8,
    I16,
    U16,
    F32,
}

/// How a series' slices lie: their orientation and pixel spacing (the same for all), their order
/// along the normal, and the usual spacing between them.
struct Layout<'a> {
    orientation: [f64; 6],
    pixel_spacing: Option<[f64; 2]>,
    normal: DVec3,
    /// Each slice's position along the normal, in that order.
    order: Vec<(f64, &'a Frame)>,
    gaps: Vec<f64>,
    spacing: f64,
}

/// The series' slices laid out, or why they are not one volume (with the file it is about).
fn layout(series: &Series) -> Result<Layout<'_>, (PathBuf, String)> {
    let first = &series.frames[0];
    let orientation = first.orientation.unwrap_or([1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    for f in &series.frames {
        if let Some(o) = f.orientation
            && o.iter().zip(&orientation).any(|(a, b)| (a - b).abs() > 1e-4)
        {
            return Err((
                f.path.clone(),
                format!(
                    "ImageOrientationPatient (0020,0037) differs from the series' first file ({}): slices of several orientations (a localizer?) are not one volume",
                    shown(&first.path)
                ),
            ));
        }
    }
    let pixel_spacing = first.pixel_spacing;
    if let Some(rc) = pixel_spacing {
        for f in &series.frames {
            if let Some(s) = f.pixel_spacing
                && ((s[0] - rc[0]).abs() > 1e-4 * rc[0] || (s[1] - rc[1]).abs() > 1e-4 * rc[1])
            {
                return Err((
                    f.path.clone(),
                    format!(
                        "PixelSpacing (0028,0030) {}\\{} differs from the series' first file's {}\\{}",
                        s[0], s[1], rc[0], rc[1]
                    ),
                ));
            }
        }
    }
    let n = normal(&orientation);
    // Sorted along the normal, as ITK's IPP sorter does.
    let mut order: Vec<(f64, &Frame)> =
        series.frames.iter().map(|f| (f.position.unwrap_or(DVec3::ZERO).dot(n), f)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let gaps: Vec<f64> = order.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let spacing = match usual_gap(&gaps) {
        Some(u) => u,
        None if series.frames.len() == 1 => 1.0,
        None => {
            return Err((
                first.path.clone(),
                "every slice is at the same position: not a volume (several phases or echoes in one series?)"
                    .to_owned(),
            ));
        }
    };
    for (k, g) in gaps.iter().enumerate() {
        if *g < SAME_POSITION * spacing {
            return Err((
                order[k + 1].1.path.clone(),
                format!(
                    "{} and {} are at the same position ({:.3} mm along the slices' normal): several phases, echoes or a repeated slice in one series are not one volume",
                    shown(&order[k].1.path),
                    shown(&order[k + 1].1.path),
                    order[k].0
                ),
            ));
        }
    }
    Ok(Layout { orientation, pixel_spacing, normal: n, order, gaps, spacing })
}

fn read_series(series: &Series, options: &DicomOptions) -> Result<Volume, VolumeError> {
    let first = &series.frames[0];
    let at = |f: &Frame| f.path.clone();
    let Layout { orientation, pixel_spacing, normal: n, order, gaps, spacing: spacing_k } =
        layout(series).map_err(|(path, why)| ErrorKind::Unsupported(why).at(path))?;
    let mut warnings = Vec::new();
    let spacing_rc = pixel_spacing.unwrap_or_else(|| {
        warnings.push("no PixelSpacing (0028,0030): the pixels are taken as 1 mm apart".to_owned());
        [1.0, 1.0]
    });
    let uneven: Vec<usize> = (0..gaps.len()).filter(|&k| (gaps[k] - spacing_k).abs() > UNEVEN * spacing_k).collect();
    let (rows, columns) = (series.rows as usize, series.columns as usize);
    let plane = rows * columns;
    let total = plane as u64 * order.len() as u64;
    if total > crate::MAX_VOXELS {
        return Err(ErrorKind::TooLarge(format!(
            "{columns}×{rows}×{} voxels, over the {} a volume may have",
            order.len(),
            crate::MAX_VOXELS
        ))
        .at(at(first)));
    }
    // Decoded in parallel, a slice at a time, into one buffer.
    let rescales: Vec<(f64, f64)> = order.iter().map(|(_, f)| f.rescale).collect();
    let one_rescale = rescales.iter().all(|r| *r == rescales[0]);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let decode = |f: &Frame| -> Result<Decoded, VolumeError> {
        if options.cancel.is_cancelled() {
            return Err(ErrorKind::Cancelled.at(at(f)));
        }
        let d = decode_frame(f, rows, columns).map_err(|k| k.at(at(f)))?;
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        options.progress.report("Decoding the slices", 0.1 + 0.9 * k as f32 / order.len() as f32);
        Ok(d)
    };
    let decoded: Vec<Decoded> = order.par_iter().map(|(_, f)| decode(f)).collect::<Result<_, _>>()?;
    let stored = match (&decoded[0], one_rescale) {
        (Decoded::U8(_), true) => Stored::U8,
        (Decoded::I16(_), true) => Stored::I16,
        (Decoded::U16(_), true) => Stored::U16,
        _ => Stored::F32,
    };
    let same_kind = decoded.iter().all(|d| std::mem::discriminant(d) == std::mem::discriminant(&decoded[0]));
    let stored = if same_kind { stored } else { Stored::F32 };
    let (slope, inter) = rescales[0];
    let mut scalar = decoded[0].scalar();
    let values: Samples = if uneven.is_empty() {
        match stored {
            Stored::U8 => Samples::from(concat(&decoded, |d| match d {
                Decoded::U8(v) => Some(v),
                _ => None,
            })),
            Stored::I16 => Samples::from(concat(&decoded, |d| match d {
                Decoded::I16(v) => Some(v),
                _ => None,
            })),
            Stored::U16 => Samples::from(concat(&decoded, |d| match d {
                Decoded::U16(v) => Some(v),
                _ => None,
            })),
            Stored::F32 => {
                scalar = ScalarType::F32;
                let mut all = Vec::with_capacity(total as usize);
                for (d, (s, i)) in decoded.iter().zip(&rescales) {
                    all.extend(d.values().map(|v| (f64::from(v) * s + i) as f32));
                }
                Samples::from(all)
            }
        }
        .in_rows(columns)
    } else {
        // Resampled to the usual spacing, from the first slice to the last.
        let names: Vec<String> = uneven
            .iter()
            .take(5)
            .map(|&k| {
                format!("{:.3} mm between {} and {}", gaps[k], shown(&order[k].1.path), shown(&order[k + 1].1.path))
            })
            .collect();
        let span = order.last().map_or(0.0, |l| l.0) - order[0].0;
        let count = (span / spacing_k).round() as usize + 1;
        warnings.push(format!(
            "the slices are unevenly spaced where they are usually {spacing_k:.3} mm apart ({}{}): resampled to {count} slices {spacing_k:.3} mm apart, each value interpolated along the normal between the two nearest slices",
            names.join("; "),
            if uneven.len() > 5 { format!("; {} gaps in all", uneven.len()) } else { String::new() },
        ));
        scalar = ScalarType::F32;
        let at_k: Vec<f64> = order.iter().map(|o| o.0).collect();
        let step = span / (count.max(2) - 1) as f64;
        let mut all = vec![0f32; count * plane];
        all.par_chunks_mut(plane).enumerate().for_each(|(j, out)| {
            let t = at_k[0] + step * j as f64;
            let hi = at_k.partition_point(|&a| a < t).clamp(1, at_k.len() - 1);
            let lo = hi - 1;
            let f = ((t - at_k[lo]) / (at_k[hi] - at_k[lo])).clamp(0.0, 1.0);
            // Where a slice is (within what the positions' decimals say), it is copied as it is.
            let f = if f < 1e-4 {
                0.0
            } else if f > 1.0 - 1e-4 {
                1.0
            } else {
                f
            };
            let (a, b) = (&decoded[lo], &decoded[hi]);
            let ((sa, ia), (sb, ib)) = (rescales[lo], rescales[hi]);
            for ((o, x), y) in out.iter_mut().zip(a.values()).zip(b.values()) {
                let (x, y) = (f64::from(x) * sa + ia, f64::from(y) * sb + ib);
                *o = (x + (y - x) * f) as f32;
            }
        });
        Samples::from(all).in_rows(columns)
    };
    let values = if matches!(stored, Stored::F32) || !uneven.is_empty() {
        values
    } else {
        values.scaled(slope as f32, inter as f32)
    };
    let slices = values.len() / plane.max(1);
    let (row_dir, col_dir) = (
        DVec3::new(orientation[0], orientation[1], orientation[2]),
        DVec3::new(orientation[3], orientation[4], orientation[5]),
    );
    let origin = order[0].1.position.unwrap_or_else(|| {
        warnings.push("no ImagePositionPatient (0020,0032): the first voxel is put at the origin".to_owned());
        DVec3::ZERO
    });
    let spacing_k = if uneven.is_empty() || slices < 2 {
        spacing_k
    } else {
        (order.last().map_or(0.0, |l| l.0) - order[0].0) / (slices - 1) as f64
    };
    // DICOM's PixelSpacing is (between rows, between columns): i runs along a row, so its step
    // is the column spacing.
    let ijk_to_lps = DMat4::from_cols(
        (row_dir * spacing_rc[1]).extend(0.0),
        (col_dir * spacing_rc[0]).extend(0.0),
        (n * spacing_k).extend(0.0),
        DVec4::new(origin.x, origin.y, origin.z, 1.0),
    );
    if scalar.is_integer() && (slope != 1.0 || inter != 0.0) && !one_rescale {
        scalar = ScalarType::F32;
    }
    Ok(Volume {
        dims: [columns, rows, slices],
        values,
        ijk_to_lps,
        scalar,
        segments: Vec::new(),
        says_labels: None,
        warnings,
        placement: format!(
            "DICOM {} ({}), slices ordered by ImagePositionPatient along the normal of ImageOrientationPatient, LPS",
            series.name(),
            if series.modality.is_empty() { "no modality" } else { &series.modality }
        ),
        format: Format::Dicom,
    })
}

/// One slice's stored values.
enum Decoded {
    U8(Vec<u8>),
    I16(Vec<i16>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

impl Decoded {
    fn scalar(&self) -> ScalarType {
        match self {
            Decoded::U8(_) => ScalarType::U8,
            Decoded::I16(_) => ScalarType::I16,
            Decoded::U16(_) => ScalarType::U16,
            Decoded::F32(_) => ScalarType::F32,
        }
    }

    fn values(&self) -> Box<dyn Iterator<Item = f32> + '_> {
        match self {
            Decoded::U8(v) => Box::new(v.iter().map(|&x| f32::from(x))),
            Decoded::I16(v) => Box::new(v.iter().map(|&x| f32::from(x))),
            Decoded::U16(v) => Box::new(v.iter().map(|&x| f32::from(x))),
            Decoded::F32(v) => Box::new(v.iter().copied()),
        }
    }
}

fn concat<T: Copy>(decoded: &[Decoded], get: impl Fn(&Decoded) -> Option<&Vec<T>>) -> Vec<T> {
    let mut all = Vec::with_capacity(decoded.iter().filter_map(&get).map(Vec::len).sum());
    for d in decoded {
        if let Some(v) = get(d) {
            all.extend_from_slice(v);
        }
    }
    all
}

/// Uncompressed pixel data read as it is stored, without dicom-pixeldata's per-value conversion
/// (most of a CT's reading time went there): 8- and 16-bit single-sample frames, the bits above
/// BitsStored masked off, or sign-extended from it when signed, as the standard says.
/// `None` for anything else (compressed, colour, other widths), which takes the general path.
fn stored_pixels(obj: &InMemDicomObject, frame: u32, n: usize) -> Option<Decoded> {
    use dicom_core::PrimitiveValue;
    if int(obj, tags::SAMPLES_PER_PIXEL).unwrap_or(1) != 1 {
        return None;
    }
    let bits = int(obj, tags::BITS_ALLOCATED)?;
    let stored = int(obj, tags::BITS_STORED).unwrap_or(bits).clamp(1, bits.max(1)) as u32;
    let signed = int(obj, tags::PIXEL_REPRESENTATION) == Some(1);
    let value = obj.element(tags::PIXEL_DATA).ok()?.value().primitive()?;
    let start = frame as usize * n;
    let widen = |r: u16| -> u16 { if stored < 16 { r & ((1u16 << stored) - 1) } else { r } };
    let sign = |r: u16| -> i16 {
        let shift = 16 - stored.min(16);
        ((r << shift) as i16) >> shift
    };
    let words: Vec<u16> = match (bits, value) {
        (16, PrimitiveValue::U16(v)) => v.get(start..start + n)?.to_vec(),
        (16, PrimitiveValue::U8(b)) => {
            b.get(2 * start..2 * (start + n))?.chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])).collect()
        }
        (8, PrimitiveValue::U8(b)) if !signed => {
            let mask = if stored < 8 { (1u8 << stored) - 1 } else { 0xff };
            return Some(Decoded::U8(b.get(start..start + n)?.iter().map(|&x| x & mask).collect()));
        }
        _ => return None,
    };
    Some(if signed {
        Decoded::I16(words.into_iter().map(sign).collect())
    } else {
        Decoded::U16(words.into_iter().map(widen).collect())
    })
}

/// One frame's stored values (before rescaling), checked to be `rows × columns` of them.
fn decode_frame(f: &Frame, rows: usize, columns: usize) -> Result<Decoded, ErrorKind> {
    let obj = open(&f.path, true).map_err(ErrorKind::Header)?;
    if let Some(d) = stored_pixels(&obj, f.frame, rows * columns) {
        return Ok(d);
    }
    let failed = |e: dicom_pixeldata::Error| {
        ErrorKind::Unsupported(format!(
            "its pixel data (7FE0,0010) could not be decoded: {}",
            vena_mesh::text::printable(&e.to_string(), 200)
        ))
    };
    let pixels = obj.decode_pixel_data_frame(f.frame).map_err(failed)?;
    if pixels.samples_per_pixel() != 1 {
        return Err(ErrorKind::Unsupported("colour pixels (SamplesPerPixel is not 1)".to_owned()));
    }
    let raw = ConvertOptions::new().with_modality_lut(ModalityLutOption::None);
    let signed = matches!(pixels.pixel_representation(), dicom_pixeldata::PixelRepresentation::Signed);
    let decoded = match (pixels.bits_allocated(), signed) {
        (8, false) => Decoded::U8(pixels.to_vec_frame_with_options(0, &raw).map_err(failed)?),
        (16, true) => Decoded::I16(pixels.to_vec_frame_with_options(0, &raw).map_err(failed)?),
        (16, false) => Decoded::U16(pixels.to_vec_frame_with_options(0, &raw).map_err(failed)?),
        _ => Decoded::F32(pixels.to_vec_frame_with_options(0, &raw).map_err(failed)?),
    };
    let n = match &decoded {
        Decoded::U8(v) => v.len(),
        Decoded::I16(v) => v.len(),
        Decoded::U16(v) => v.len(),
        Decoded::F32(v) => v.len(),
    };
    if n != rows * columns {
        return Err(ErrorKind::Header(format!(
            "frame {} has {n} pixels where Rows × Columns (0028,0010 × 0028,0011) say {}",
            f.frame,
            rows * columns
        )));
    }
    Ok(decoded)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The straight read of uncompressed pixels gives what dicom-pixeldata's general path gives
    /// (12 bits stored of 16 unsigned, 16 signed), and leaves compressed data to it.
    #[test]
    fn stored_pixels_agree_with_the_general_decoder() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/dicom");
        let first = |dir: &str| {
            std::fs::read_dir(root.join(dir)).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).min().unwrap()
        };
        for dir in ["syntax/implicit", "syntax/deflate", "study"] {
            let path = first(dir);
            let obj = open(&path, true).unwrap();
            let (rows, columns) = (int(&obj, tags::ROWS).unwrap() as usize, int(&obj, tags::COLUMNS).unwrap() as usize);
            let fast = stored_pixels(&obj, 0, rows * columns).expect("uncompressed: the straight read");
            let pixels = obj.decode_pixel_data_frame(0).unwrap();
            let raw = ConvertOptions::new().with_modality_lut(ModalityLutOption::None);
            let general: Vec<f32> = pixels.to_vec_frame_with_options(0, &raw).unwrap();
            let fast: Vec<f32> = fast.values().collect();
            assert_eq!(fast, general, "{dir}");
        }
        let rle = open(&first("syntax/rle"), true).unwrap();
        assert!(stored_pixels(&rle, 0, 48).is_none(), "compressed data takes the general path");
    }

    #[test]
    fn transfer_syntaxes_are_named_and_the_undecodable_said() {
        assert_eq!(transfer_syntax("1.2.840.10008.1.2.1\0"), ("Explicit VR Little Endian".to_owned(), None));
        let (name, why) = transfer_syntax("1.2.840.10008.1.2.4.80");
        assert_eq!(name, "JPEG-LS Lossless");
        assert!(why.unwrap().contains("cannot decode"));
        assert!(transfer_syntax("1.2.3.4").1.unwrap().contains("not known"));
    }
}

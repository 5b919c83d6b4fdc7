//! `vena-open` owns opening a model, the one way the command line and the viewer both take: a
//! surface mesh (vena-mesh's readers), the surfaces of a segmentation volume (vena-volume), or
//! the built-in sample, chosen from one table of readers ([`READERS`]: extensions, description,
//! kind) that also gives the file dialog its filters. Errors stay typed ([`OpenError`]) until
//! they are shown.

use std::path::Path;
use std::time::Instant;

use vena_mesh::{LoadError, LoadOptions, Loaded, Origin};
use vena_volume::{SurfaceOptions, VolumeError};

/// What a reader makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A surface mesh.
    Mesh,
    /// A segmentation volume, whose surfaces are made.
    Volume,
}

/// One reader: the extensions it takes (lower case, without the dot) and what it reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reader {
    pub extensions: &'static [&'static str],
    pub description: &'static str,
    pub kind: Kind,
}

/// Every file Vena opens.
pub const READERS: &[Reader] = &[
    Reader { extensions: &["obj"], description: "Wavefront OBJ", kind: Kind::Mesh },
    Reader { extensions: &["stl"], description: "STL, binary or ASCII", kind: Kind::Mesh },
    Reader { extensions: &["ply"], description: "PLY", kind: Kind::Mesh },
    Reader { extensions: &["vtk"], description: "VTK legacy polydata", kind: Kind::Mesh },
    Reader { extensions: &["vtp"], description: "VTK XML polydata", kind: Kind::Mesh },
    Reader { extensions: &["nii", "nii.gz"], description: "NIfTI-1 and NIfTI-2", kind: Kind::Volume },
    Reader {
        extensions: &["nrrd", "nhdr", "seg.nrrd"],
        description: "NRRD, 3D Slicer segmentations",
        kind: Kind::Volume,
    },
    Reader { extensions: &["mha", "mhd"], description: "MetaImage", kind: Kind::Volume },
    Reader { extensions: &["vti"], description: "VTK XML image data", kind: Kind::Volume },
    Reader {
        extensions: &["dcm"],
        description: "DICOM series (a folder, a DICOMDIR, or a file of one)",
        kind: Kind::Volume,
    },
];

/// The reader for `path`, by its name.
pub fn reader_for(path: &Path) -> Option<&'static Reader> {
    let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
    // The longest extension that fits: `.nii.gz` before `.gz`.
    READERS
        .iter()
        .flat_map(|r| r.extensions.iter().map(move |e| (r, *e)))
        .filter(|(_, e)| name.ends_with(&format!(".{e}")))
        .max_by_key(|(_, e)| e.len())
        .map(|(r, _)| r)
}

/// The extensions of one kind, for a file dialog's filter (a dialog matches the last part of a
/// name, so `nii.gz` is offered as `gz`).
pub fn dialog_extensions(kind: Kind) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = READERS
        .iter()
        .filter(|r| r.kind == kind)
        .flat_map(|r| r.extensions.iter().map(|e| e.rsplit('.').next().unwrap_or(e)))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// How to open: how to read a mesh, and how to make a volume's surfaces.
#[derive(Clone, Default)]
pub struct OpenOptions {
    /// Orientation, normals, progress and cancellation; the progress and cancellation serve a
    /// volume too.
    pub mesh: LoadOptions,
    /// Labels, level, smoothing and decimation of a volume's surfaces (its progress and
    /// cancellation are taken from `mesh`).
    pub volume: SurfaceOptions,
    /// The DICOM series to read (its number or UID; the largest when `None`).
    pub series: Option<String>,
}

/// Why a model could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(transparent)]
    Mesh(#[from] LoadError),
    #[error(transparent)]
    Volume(#[from] VolumeError),
}

impl OpenError {
    pub fn is_cancelled(&self) -> bool {
        match self {
            OpenError::Mesh(e) => matches!(e.kind, vena_mesh::ErrorKind::Cancelled),
            OpenError::Volume(e) => matches!(e.kind, vena_volume::ErrorKind::Cancelled),
        }
    }
}

/// Opens `path`: the built-in sample by its name, a volume's surfaces by a volume reader, or a
/// mesh file (whose format is sniffed when its name says nothing).
pub fn open(path: &Path, options: &OpenOptions) -> Result<Loaded, OpenError> {
    open_keeping_volume(path, options).map(|(loaded, _)| loaded)
}

/// [`open`], and the volume a volume's surfaces were made from (for its slices).
pub fn open_keeping_volume(
    path: &Path,
    options: &OpenOptions,
) -> Result<(Loaded, Option<std::sync::Arc<vena_volume::Volume>>), OpenError> {
    let start = Instant::now();
    if let Some(mesh) = vena_mesh::samples::named(path) {
        let made = made(mesh, "built-in sample".to_owned(), true, 0, start, vec![("generate", start.elapsed())]);
        return Ok((made, None));
    }
    let volume = match reader_for(path) {
        Some(r) => r.kind == Kind::Volume,
        // A folder, a DICOMDIR, a DICOM file without an extension.
        None => vena_volume::dicom::is_dicom(path),
    };
    if volume {
        return open_volume(path, options, start).map(|(l, v)| (l, Some(std::sync::Arc::new(v))));
    }
    Ok((vena_mesh::load_with(path, &options.mesh)?, None))
}

fn open_volume(path: &Path, options: &OpenOptions, start: Instant) -> Result<(Loaded, vena_volume::Volume), OpenError> {
    let progress = &options.mesh.progress;
    progress.report("Reading the volume", 0.0);
    let dicom = vena_volume::dicom::DicomOptions {
        series: options.series.clone(),
        progress: progress.part(0.0, 0.1),
        cancel: options.mesh.cancel.clone(),
    };
    let volume = vena_volume::read_with(path, &dicom)?;
    let read = start.elapsed();
    let surface_options = SurfaceOptions {
        progress: progress.part(0.1, 0.9),
        cancel: options.mesh.cancel.clone(),
        ..options.volume.clone()
    };
    let surfaces = vena_volume::surface(&volume, &surface_options).map_err(|k| k.at(path))?;
    let size = std::fs::metadata(path).map_or(0, |m| m.len());
    let what = vena_volume::describe(&volume, &surfaces);
    let timings = vec![("read the volume", read), ("surfaces", start.elapsed() - read)];
    Ok((made(surfaces.mesh, what, true, size, start, timings), volume))
}

fn made(
    mesh: vena_mesh::Mesh,
    what: String,
    closed: bool,
    file_size: u64,
    start: Instant,
    timings: Vec<(&'static str, std::time::Duration)>,
) -> Loaded {
    Loaded {
        mesh,
        origin: Origin::Made { what, closed },
        // A volume's grid is placed in millimetres by its reader; the sample is made in them.
        units: vena_mesh::units::Units::Millimetres,
        file_size,
        elapsed: start.elapsed(),
        orientation: Default::default(),
        timings,
        topology: None,
        unchecked: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_table_knows_every_file() {
        let kind = |name: &str| reader_for(Path::new(name)).map(|r| r.kind);
        assert_eq!(kind("a/vessel.OBJ"), Some(Kind::Mesh));
        assert_eq!(kind("brain.nii.gz"), Some(Kind::Volume));
        assert_eq!(kind("seg.seg.nrrd"), Some(Kind::Volume));
        assert_eq!(kind("notes.gz"), None);
        assert_eq!(kind("x.txt"), None);
        // The table agrees with each crate's own reader.
        for r in READERS {
            for e in r.extensions {
                let p = std::path::PathBuf::from(format!("x.{e}"));
                match r.kind {
                    Kind::Mesh => assert!(vena_mesh::Format::from_extension(&p).is_some(), "{e}"),
                    Kind::Volume => assert!(vena_volume::is_volume(&p), "{e}"),
                }
            }
        }
        for f in vena_mesh::Format::ALL {
            assert_eq!(kind(&format!("x.{}", f.extension())), Some(Kind::Mesh));
        }
        assert_eq!(dialog_extensions(Kind::Volume), ["dcm", "gz", "mha", "mhd", "nhdr", "nii", "nrrd", "vti"]);
        assert_eq!(dialog_extensions(Kind::Mesh), ["obj", "ply", "stl", "vtk", "vtp"]);
    }

    #[test]
    fn the_sample_and_a_volume_say_what_they_were_made_from() {
        let sample = open(Path::new(vena_mesh::samples::SAMPLE_NAME), &OpenOptions::default()).unwrap();
        assert!(matches!(&sample.origin, Origin::Made { what, closed: true } if what == "built-in sample"));
        let nii = Path::new(env!("CARGO_MANIFEST_DIR")).join("../volume/tests/fixtures/nibabel_sform.nii");
        let volume = open(&nii, &OpenOptions::default()).unwrap();
        assert!(volume.origin.describe().starts_with("NIfTI label map"), "{}", volume.origin.describe());
        assert!(volume.closed_outward());
        let e = open(Path::new("/no/such/file.nii"), &OpenOptions::default()).unwrap_err();
        assert!(matches!(e, OpenError::Volume(_)), "{e}");
    }
}

//! Reading and writing mesh files: format detection, the shared load pipeline, progress and
//! cancellation. Each format's parser lives in its own module and produces a [`RawMesh`]; everything
//! after parsing (cleaning, groups, orientation, normals) is shared by [`finish`].

mod build;
mod mtl;
mod number;
pub(crate) mod obj;
mod ply;
pub(crate) mod source;
mod stl;
mod values;
mod vtk;
pub mod vtp;
pub mod vtp_write;
mod weld;
pub mod write;

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

pub(crate) use build::RawMesh;

use crate::error::{ErrorKind, LoadError, ParseError};
use crate::mesh::Mesh;
use crate::orient::Orientation;
use crate::warning::Location;
use source::Source;

/// The file formats Vena reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Obj,
    Stl,
    Ply,
    /// VTK legacy `.vtk` polydata.
    Vtk,
    /// VTK XML polydata.
    Vtp,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Format::Obj => "OBJ",
            Format::Stl => "STL",
            Format::Ply => "PLY",
            Format::Vtk => "VTK legacy",
            Format::Vtp => "VTK XML (VTP)",
        }
    }

    /// Every format, in the order they are listed to users.
    pub const ALL: [Format; 5] = [Format::Obj, Format::Stl, Format::Ply, Format::Vtk, Format::Vtp];

    /// The file name extension (lower case, without the dot).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Stl => "stl",
            Format::Ply => "ply",
            Format::Vtk => "vtk",
            Format::Vtp => "vtp",
        }
    }

    pub fn from_extension(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Format::ALL.into_iter().find(|f| f.extension() == ext)
    }

    /// Guesses the format from the first bytes, for files with a wrong or missing extension.
    pub fn sniff(bytes: &[u8]) -> Option<Format> {
        let head = &bytes[..bytes.len().min(512)];
        let text = String::from_utf8_lossy(head);
        let trimmed = text.trim_start();
        if trimmed.starts_with("ply") {
            Some(Format::Ply)
        } else if trimmed.starts_with("# vtk DataFile") {
            Some(Format::Vtk)
        } else if trimmed.starts_with("<?xml") || trimmed.starts_with("<VTKFile") {
            Some(Format::Vtp)
        } else if trimmed.starts_with("solid") || stl::looks_binary(bytes) {
            Some(Format::Stl)
        } else if head.iter().all(|b| b.is_ascii_graphic() || b.is_ascii_whitespace())
            && trimmed.lines().any(|l| l.starts_with("v ") || l.starts_with('#'))
        {
            Some(Format::Obj)
        } else {
            None
        }
    }
}

/// Where normals come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalsSource {
    /// Computed from the (re-oriented) triangles per SPEC §2.1 — consistent whatever the file says.
    #[default]
    Compute,
    /// The file's own normals where they are one per vertex; computed otherwise (with a warning).
    File,
}

/// A stage of loading, for progress displays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Reading,
    Orienting,
    Normals,
}

impl Stage {
    pub fn label(self) -> &'static str {
        match self {
            Stage::Reading => "Reading",
            Stage::Orienting => "Orienting faces",
            Stage::Normals => "Computing normals",
        }
    }
}

/// How to load a file.
#[derive(Clone, Default)]
pub struct LoadOptions {
    pub orientation: Orientation,
    pub normals: NormalsSource,
    /// Forces a format instead of going by the extension.
    pub format: Option<Format>,
    /// Each stage is reported by [`Stage::label`].
    pub progress: crate::Progress,
    /// Raised from another thread, loading stops with [`ErrorKind::Cancelled`].
    pub cancel: crate::Cancel,
}

impl std::fmt::Debug for LoadOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadOptions")
            .field("orientation", &self.orientation)
            .field("normals", &self.normals)
            .field("format", &self.format)
            .finish_non_exhaustive()
    }
}

/// Where a loaded mesh came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// Read from a mesh file of this format.
    File(Format),
    /// Made from something that is not a mesh file (a volume's surfaces, the built-in sample):
    /// what, in words, and whether it is closed and outward by construction.
    Made { what: String, closed: bool },
}

impl Origin {
    /// What it is, for people: the format's name, or what it was made from.
    pub fn describe(&self) -> &str {
        match self {
            Origin::File(f) => f.name(),
            Origin::Made { what, .. } => what,
        }
    }
}

/// A loaded mesh and what is known about the load.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub mesh: Mesh,
    pub origin: Origin,
    /// What its lengths are in: a mesh file's are unknown (none of the formats says).
    pub units: crate::units::Units,
    pub file_size: u64,
    pub elapsed: Duration,
    pub orientation: crate::orient::OrientReport,
    /// Time spent in each step of the load, in order (for `vena info --timings` and benchmarks).
    pub timings: Vec<(&'static str, Duration)>,
    /// The adjacency of the final triangles, when orienting built it (saves building it again).
    pub topology: Option<crate::topology::Topology>,
    /// What [`crate::Orientation::Outward`] left to check edge by edge: [`Loaded::confirm`], or
    /// [`crate::orient::orient_loaded_with`] in a worker. `None` once checked, or when not asked.
    pub unchecked: Option<crate::orient::Unchecked>,
}

impl Loaded {
    /// Whether the mesh is known to be closed and outward facing (its back faces can be culled):
    /// only when orientation ran and every surface patch could be oriented.
    pub fn closed_outward(&self) -> bool {
        if let Origin::Made { closed, .. } = &self.origin {
            return *closed;
        }
        self.topology.as_ref().is_some_and(|t| crate::orient::closed_outward(&self.orientation, t))
    }

    /// Finishes what [`crate::Orientation::Outward`] left: checks every edge, makes each patch
    /// consistent and outward where the load's turn could not, and keeps the topology. Afterwards
    /// the mesh, its report and warnings are those of [`crate::Orientation::Checked`].
    pub fn confirm(&mut self) {
        let Some(unchecked) = self.unchecked.take() else { return };
        let start = Instant::now();
        let mut topology = crate::Topology::build(self.mesh.positions.len(), &self.mesh.triangles);
        self.timings.push(("topology", start.elapsed()));
        let oriented = Instant::now();
        self.orientation = crate::orient::orient_loaded_in_place(&mut self.mesh, &mut topology, Some(&unchecked));
        self.timings.push(("orient", oriented.elapsed()));
        self.topology = Some(topology);
        self.elapsed += start.elapsed();
    }
}

/// Progress and cancellation shared by the parsing threads.
pub(crate) struct Ctx<'a> {
    options: &'a LoadOptions,
    total: u64,
    done: AtomicU64,
    last_report: AtomicU64,
    timings: std::sync::Mutex<(Instant, Vec<(&'static str, Duration)>)>,
}

/// Reading takes this share of the progress bar; orienting and normals the rest.
const READ_SHARE: f32 = 0.85;

impl<'a> Ctx<'a> {
    pub fn new(options: &'a LoadOptions, total: u64) -> Self {
        Ctx {
            options,
            total: total.max(1),
            done: AtomicU64::new(0),
            last_report: AtomicU64::new(0),
            timings: std::sync::Mutex::new((Instant::now(), Vec::new())),
        }
    }

    /// Records the time since the previous mark under `step`.
    pub fn mark(&self, step: &'static str) {
        if let Ok(mut t) = self.timings.lock() {
            let now = Instant::now();
            let since = now - t.0;
            t.0 = now;
            t.1.push((step, since));
        }
    }

    fn take_timings(&self) -> Vec<(&'static str, Duration)> {
        self.timings.lock().map(|mut t| std::mem::take(&mut t.1)).unwrap_or_default()
    }

    /// Records `bytes` more parsed; reports at most every 1% to keep callbacks cheap.
    pub fn advance(&self, bytes: usize) {
        let done = self.done.fetch_add(bytes as u64, Ordering::Relaxed) + bytes as u64;
        if !self.options.progress.is_none() {
            let step = self.total / 100 + 1;
            let last = self.last_report.load(Ordering::Relaxed);
            if done >= last + step
                && self.last_report.compare_exchange(last, done, Ordering::Relaxed, Ordering::Relaxed).is_ok()
            {
                let fraction = READ_SHARE * (done.min(self.total) as f32 / self.total as f32);
                self.options.progress.report(Stage::Reading.label(), fraction);
            }
        }
    }

    pub fn stage(&self, stage: Stage, fraction: f32) {
        self.options.progress.report(stage.label(), fraction);
    }

    pub fn check(&self) -> Result<(), ErrorKind> {
        self.options.cancel.check().map_err(|_| ErrorKind::Cancelled)
    }

    pub fn options(&self) -> &LoadOptions {
        self.options
    }
}

/// Loads a mesh file with default options, its orientation checked edge by edge.
pub fn load(path: impl AsRef<Path>) -> Result<Mesh, LoadError> {
    let options = LoadOptions { orientation: Orientation::Checked, ..LoadOptions::default() };
    load_with(path, &options).map(|l| l.mesh)
}

/// Loads a mesh file: detects the format, parses, cleans, orients and computes normals.
pub fn load_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let path = path.as_ref();
    let start = Instant::now();
    let source = Source::open(path).map_err(|k| k.at(path, Location::None))?;
    load_source(source, path, options, start)
}

/// Reads a mesh from bytes in memory; `name` stands in for the file name in messages (and an
/// OBJ's material libraries are looked for beside it).
pub fn load_bytes(bytes: &[u8], name: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let path = name.as_ref();
    if bytes.is_empty() {
        return Err(ErrorKind::Empty.at(path, Location::None));
    }
    load_source(Source::Owned(bytes.to_vec()), path, options, Instant::now())
}

fn load_source(source: Source, path: &Path, options: &LoadOptions, start: Instant) -> Result<Loaded, LoadError> {
    let format = match options.format.or_else(|| Format::from_extension(path)) {
        Some(f) => f,
        None => Format::sniff(&source).ok_or_else(|| {
            let extension = path.extension().map(|e| e.to_string_lossy().into_owned());
            ErrorKind::UnknownFormat { extension }.at(path, Location::None)
        })?,
    };
    let ctx = Ctx::new(options, source.len() as u64);
    ctx.mark("open");
    let (raw, locate) = parse(format, &source, path, &ctx)?;
    if matches!(locate, Locate::Bytes) {
        // A binary file's bytes are not needed after parsing: a 1.5 GB file no longer stays
        // resident while the topology is built.
        source.release(0..source.len());
    }
    let (mesh, orientation, topology, unchecked) =
        build::finish(raw, &ctx, &locate).map_err(|e| locate_error(path, e, &locate))?;
    ctx.stage(Stage::Normals, 1.0);
    let timings = ctx.take_timings();
    Ok(Loaded {
        mesh,
        origin: Origin::File(format),
        units: crate::units::Units::Unknown,
        file_size: source.len() as u64,
        elapsed: start.elapsed(),
        orientation,
        timings,
        topology,
        unchecked,
    })
}

/// Turns a parser's byte offsets into what the user should see: lines for text, bytes for binary.
pub(crate) enum Locate<'a> {
    Lines(std::borrow::Cow<'a, [u8]>),
    Bytes,
}

impl Locate<'_> {
    pub fn locate(&self, offset: u64) -> Location {
        match self {
            Locate::Lines(text) => source::line_of(text, offset),
            Locate::Bytes => Location::Byte(offset),
        }
    }
}

fn locate_error(path: &Path, e: ParseError, locate: &Locate<'_>) -> LoadError {
    let location = e.offset.map_or(Location::None, |o| locate.locate(o));
    e.kind.at(path, location)
}

fn parse<'s>(
    format: Format,
    source: &'s Source,
    path: &Path,
    ctx: &Ctx<'_>,
) -> Result<(RawMesh, Locate<'s>), LoadError> {
    let result = match format {
        Format::Obj => {
            let text = source::decode_text(source);
            let borrowed = matches!(text, std::borrow::Cow::Borrowed(_));
            // Borrowed text starts at most 3 bytes (a UTF-8 mark) into the map.
            let shift = if borrowed { source.len() - text.len() } else { 0 };
            let release = |r: std::ops::Range<usize>| {
                if borrowed {
                    source.release(r.start + shift..r.end + shift);
                }
            };
            let result = obj::read(&text, path, ctx, &release);
            let locate = Locate::Lines(text);
            match result {
                Ok(raw) => Ok((raw, locate)),
                Err(e) => Err((e, locate)),
            }
        }
        Format::Stl => stl::read(source, ctx),
        Format::Ply => ply::read(source, ctx),
        Format::Vtk => vtk::read(source, ctx),
        Format::Vtp => vtp::read(source, ctx),
    };
    result.map_err(|(e, locate)| locate_error(path, e, &locate))
}

/// What every reader returns: the mesh so far and how to name places in the file, or an error and
/// how to name its place.
pub(crate) type ReadResult<'s> = Result<(RawMesh, Locate<'s>), (ParseError, Locate<'s>)>;

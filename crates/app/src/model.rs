//! One model ready to show (the file's mesh, its buffers on the GPU, its stand-in, where its
//! groups come from) and what the models' work says to the app: [`Event`]. Every other module
//! of the viewer names these; they name none of its modules.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use vena_mesh::{Bounds, Mesh};
use vena_render::GpuMesh;

/// What finished since the last poll, for the app to act on.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A new model replaced the old one: frame it.
    Opened,
    /// A problem to show until dismissed.
    Error(String),
    /// Something to mention in passing.
    Notice(String),
}

/// Every model made gets the next number, so that caches can tell models apart for certain
/// (an address can be reused once a model is dropped).
static GENERATION: AtomicU64 = AtomicU64::new(1);

/// A number no other model has.
pub fn next_generation() -> u64 {
    GENERATION.fetch_add(1, Ordering::Relaxed)
}

/// Where the groups of the model on screen come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Grouping {
    /// The file's groups (OBJ groups, STL solids, the sample's vessels).
    #[default]
    File,
    /// The connected parts, largest first.
    Parts,
    /// The branches of the centrelines (each triangle in its nearest branch's group).
    Branches,
}

impl Grouping {
    pub const ALL: [Grouping; 3] = [Grouping::File, Grouping::Parts, Grouping::Branches];

    pub fn label(self) -> &'static str {
        match self {
            Grouping::File => "The file's groups",
            Grouping::Parts => "Connected parts",
            Grouping::Branches => "Branches (centrelines)",
        }
    }
}

/// What a model made by File > Compare with… knows of it (`crate::compare` makes it).
#[derive(Debug, Clone)]
pub struct Compared {
    /// The other surface's file name.
    pub other: String,
    /// The group that is the other surface.
    pub group: usize,
    pub to_other: vena_measure::compare::DistanceStats,
    pub from_other: vena_measure::compare::DistanceStats,
}

impl Compared {
    /// The other surface's opacity at first: seen through.
    pub const OPACITY: f32 = 0.3;
}

/// A model ready to show.
pub struct Model {
    /// `None` for the built-in sample.
    pub path: Option<PathBuf>,
    /// What its lengths are in (a mesh file does not say; a volume's and the sample's are mm).
    pub units: vena_mesh::units::Units,
    pub mesh: Arc<Mesh>,
    pub gpu: Option<GpuMesh>,
    /// A coarse stand-in drawn while the view moves, for models too large to move smoothly.
    pub proxy: Option<GpuMesh>,
    pub proxy_triangles: usize,
    /// Whether the surface is closed and outward, so back faces can be culled (kept for uploading
    /// it again).
    pub closed: bool,
    /// Whether its faces are known to be consistent and outward. A file is shown as loading
    /// turned it (outward by its volume, right for a consistently wound file) and checked edge
    /// by edge in a worker afterwards ([`crate::loader::orient`]); until then nothing is culled.
    pub oriented: bool,
    /// What loading left to check, for [`crate::loader::orient`].
    pub unchecked: Option<vena_mesh::orient::Unchecked>,
    pub bounds: Bounds,
    /// Its levels of detail once made (none for a small model), kept to attach again to buffers
    /// uploaded again.
    pub levels: Option<Arc<Vec<vena_mesh::lod::Level>>>,
    /// Subdivision level (0: as loaded).
    pub level: u32,
    /// Unique among every model made in this process.
    pub generation: u64,
    /// The generation of the model whose vertices these are: a model reoriented or regrouped
    /// keeps its shape (and the centrelines found for it).
    pub shape: u64,
    /// Where its groups come from.
    pub grouping: Grouping,
    /// While not in the file's groups: each triangle's index in the file's order, and the file's
    /// groups, to go back to them.
    pub file_order: Option<Arc<(Vec<u32>, Vec<vena_mesh::Group>)>>,
    /// Made by File > Compare with…: the model and another surface, and their distances.
    pub compared: Option<Arc<Compared>>,
    /// The volume its surfaces were made from (the model as loaded; not its levels or regroupings).
    pub volume: Option<Arc<vena_volume::Volume>>,
}

impl Model {
    /// The bytes the model and its stand-in hold on the GPU.
    pub fn gpu_bytes(&self) -> u64 {
        self.gpu.iter().chain(&self.proxy).map(GpuMesh::gpu_bytes).sum()
    }
}

impl Model {
    pub fn name(&self) -> String {
        let name = self.path.as_deref().map_or_else(|| "built-in sample: neck veins".to_owned(), display_name);
        if self.level > 0 { format!("{name}, subdivided ×{}", self.level) } else { name }
    }
}

/// A file name for messages.
pub fn display_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}

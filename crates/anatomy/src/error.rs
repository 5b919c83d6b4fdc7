use thiserror::Error;

/// Why centrelines could not be computed. Each says what the user can change.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnatomyError {
    #[error("the model has no triangles")]
    Empty,
    #[error("the surface index could not be built: {0}")]
    Surface(String),
    #[error("found {found} vessel end(s); centrelines need at least 2 (give them with --ends x,y,z;x,y,z)")]
    TooFewEnds { found: usize },
    #[error(
        "the surface encloses no volume at a {voxel} voxel: it is not closed even with its open ends capped, or it is thinner than the grid"
    )]
    NoInterior { voxel: f32 },
    #[error("no other end can be reached from the source through the inside of the surface")]
    Unreachable,
    #[error(
        "the grid would need voxels of {} for a smallest vessel radius of {}: paths could jump \
         between walls closer than a voxel. The grid is limited to {limit} voxels (about 14 bytes each), \
         and the model's bounding box is large for its vessels; raise the limit with --max-voxels",
        g(*voxel), g(*radius)
    )]
    TooCoarse { voxel: f32, radius: f32, limit: usize },
    #[error(
        "the model's float32 coordinates are {} apart where it lies, more than a fiftieth of its \
         smallest vessel radius ({}): its shape is lost in rounding. Move it nearer the origin",
        g(*quantum), g(*radius)
    )]
    Imprecise { quantum: f32, radius: f32 },
    #[error(
        "the surface is closed, has no open ends or caps, and has {genus} handle(s) (like a torus): it has no \
         tree of vessels to follow; give the ends with --ends x,y,z;x,y,z"
    )]
    NoTree { genus: u32 },
    #[error("given ends {first} and {second} both snap to the open end at {at}: give each end once")]
    SameEnd { first: usize, second: usize, at: String },
    #[error("cancelled")]
    Cancelled,
}

/// Four significant digits, whatever the model's units.
pub(crate) fn g(x: f32) -> String {
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    let digits = vena_mesh::stats::decimals(f64::from(x), 4, 0, 20);
    format!("{x:.digits$}")
}

impl From<vena_mesh::Cancelled> for AnatomyError {
    fn from(_: vena_mesh::Cancelled) -> AnatomyError {
        AnatomyError::Cancelled
    }
}

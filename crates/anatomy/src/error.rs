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
    #[error("cancelled")]
    Cancelled,
}

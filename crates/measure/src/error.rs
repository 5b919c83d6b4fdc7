use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeasureError {
    #[error("the model has no triangles to measure on")]
    Empty,
    #[error("the surface's hierarchy could not be built: {0}")]
    Hierarchy(String),
    #[error("triangle {triangle} is not in the model ({count} triangles)")]
    NoTriangle { triangle: u32, count: usize },
    #[error("the two points lie on parts of the surface that do not touch: no path along it joins them")]
    NotConnected,
    #[error("no closed section of the surface goes through that point{0}")]
    NoSection(String),
    #[error("cancelled")]
    Cancelled,
}

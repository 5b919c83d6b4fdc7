//! `vena-mesh` owns Vena's CPU geometry: the [`Mesh`] type, the readers (OBJ, STL, PLY, VTK legacy,
//! VTP) and writers, vertex normals, curvature, edge topology and connected components, regrouping by parts or labels, face orientation, levels
//! of detail (meshoptimizer's simplifier) and the built-in sample model. It depends on no other Vena crate and on nothing that draws: no GPU,
//! no window, no UI, so the command line and tests can use it alone.

pub mod contour;
pub mod error;
pub mod fields;
pub mod io;
pub mod lod;
pub mod mesh;
pub mod normals;
pub mod orient;
pub mod regroup;
pub mod samples;
pub mod section;
pub mod simplify;
pub mod stats;
pub mod subdivide;
pub mod text;
pub mod topology;
pub mod triangulate;
pub mod units;
pub mod warning;
pub mod work;

pub use error::{ErrorKind, LoadError};
pub use io::write::{WriteFormat, save};
pub use io::{Format, LoadOptions, Loaded, NormalsSource, Origin, Stage, load, load_bytes, load_with};
pub use mesh::{Bounds, Group, Mesh, PointArray};
pub use normals::compute_normals;
pub use orient::{OrientReport, Orientation};
pub use stats::MeshStats;
pub use topology::{Topology, VertexFans};
pub use warning::{Location, Warning};
pub use work::{Cancel, Cancelled, Progress};

//! `vena-camera` owns the camera maths: framing a model (SPEC §1.5), projections, standard views,
//! and later the arcball, the free camera and the stereo rig. It depends only on glam: plain
//! matrices and quaternions that the renderer consumes, with no knowledge of meshes, GPUs or windows.

pub mod camera;
pub mod framing;
pub mod projection;
pub mod views;

pub use camera::Camera;
pub use framing::{Framing, fit_distance};
pub use projection::{Projection, clip_planes};
pub use views::{StandardView, orbit};

//! `vena-camera` owns the camera maths: framing a model (SPEC §1.5), projections, and later the
//! arcball, the free camera and the stereo rig. It depends only on glam: plain matrices and
//! quaternions that the renderer consumes, with no knowledge of meshes, GPUs or windows.

pub mod framing;

pub use framing::{Framing, fit_distance};

//! `vena-camera` owns the camera maths: framing a model (SPEC §1.5), projections, standard views,
//! the arcball (§4.1), the free camera (§4.2) and the stereo rig (§5). It depends only on glam (and serde for the rig's settings): plain
//! matrices and quaternions that the renderer consumes, with no knowledge of meshes, GPUs or windows.

pub mod arcball;
pub mod camera;
pub mod fly;
pub mod framing;
pub mod projection;
pub mod stereo;
pub mod views;

pub use arcball::{Arcball, Ray};
pub use camera::Camera;
pub use fly::FlyInput;
pub use framing::{Framing, fit_distance};
pub use projection::{Projection, clip_planes};
pub use stereo::{Eye, FrameCamera, RigParams, StereoRig};

/// The perspective camera's vertical field of view unless the user picks another, in degrees.
pub const DEFAULT_FOV_Y_DEGREES: f32 = 30.0;
pub use views::{StandardView, orbit};

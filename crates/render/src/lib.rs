//! `vena-render` owns drawing: the GPU context, meshes on the GPU, the pipelines of every shading
//! mode, colour by value through a colour-map texture, per-group styles (hidden, coloured,
//! transparent), the clipping plane, order-independent transparency, offscreen targets with depth
//! and MSAA, post-process anti-aliasing (FXAA), jittered pictures averaged over frames, the stereo compositor, readback to images, and the
//! one [`RenderOptions`] type. It uses wgpu only — no window, no UI toolkit, no camera maths (vena-camera makes the matrices it takes) — so the
//! command line renders exactly what the viewer shows, without linking either.

pub mod accumulate;
mod blit;
mod context;
mod fxaa;
mod gpu_mesh;
pub mod gpu_types;
pub mod legend;
pub mod offscreen;
pub mod options;
mod overlay;
mod renderer;
pub mod shaders;
mod stereo;
mod visible;

pub use accumulate::Accumulation;
pub use blit::Blit;
pub use context::{AdapterRequest, GpuContext, device_limits};
pub use gpu_mesh::{GpuMesh, Levels, Wireframe};
pub use offscreen::{OffscreenTarget, Part};
pub use options::{
    AntiAliasing, Background, CATEGORICAL, COLOUR_MAP_TEXELS, ClipPlane, ColourBy, ColourMap, GroupStyle, Light,
    LightKind, Material, RenderOptions, ShadingMode, Srgb, Stereo, StereoMode, group_colour, own_group_colour,
};
pub use overlay::OverlaySegment;
pub use renderer::{
    DrawProgress, FrameCamera, LOD_PIXELS, PASS_TRIANGLES_PER_PIXEL, PartBudget, PartDrawn, Renderer, picture_level,
};
pub use visible::VisibleSurface;

/// What can go wrong while rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter found: install a Vulkan driver (without a GPU on Debian or Ubuntu: \
         apt-get install mesa-vulkan-drivers), or choose a backend with WGPU_BACKEND=vulkan|gl"
    )]
    NoAdapter,
    #[error("no adapter's name contains '{name}'; available: {}", if available.is_empty() { "none".to_owned() } else { available.join(", ") })]
    AdapterNotFound { name: String, available: Vec<String> },
    #[error("the graphics device could not be opened: {0}")]
    Device(String),
    #[error("the graphics device failed while drawing, so no picture was made: {0}")]
    Failed(String),
    #[error("a {width}×{height} picture is not possible: each side must be 1 to {max} pixels")]
    Size { width: u32, height: u32, max: u32 },
    #[error("{samples}× MSAA is not supported by {adapter}: use one of {}", list(.allowed))]
    Msaa { samples: u32, allowed: Vec<u32>, adapter: String },
    #[error(
        "the model is too large for this graphics device: its {what} need {} MB in one buffer, and the \
         device allows at most {} MB",
        bytes >> 20, max >> 20
    )]
    TooLarge { what: &'static str, bytes: u64, max: u64 },
    #[error("the graphics device ran out of memory while {0}")]
    OutOfMemory(&'static str),
    #[error("the wireframe was asked for, but its edges were not prepared for this model")]
    WireframeNotPrepared,
}

fn list(values: &[u32]) -> String {
    values.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
}

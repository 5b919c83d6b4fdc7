//! Data shared with the shaders. Each struct is `#[repr(C)]` and Pod, and names the WGSL struct
//! whose layout it must match.

use bytemuck::{Pod, Zeroable};

/// Matches `Uniforms` in shaders/uniforms.wgsl (tests/shaders.rs checks size and offsets).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Uniforms {
    pub model_view: [[f32; 4]; 4],
    pub projection: [[f32; 4]; 4],
    /// Inverse transpose of the model-view's upper 3×3, padded to 4×4.
    pub normal_matrix: [[f32; 4]; 4],
    /// Material colour, linear RGB; w unused.
    pub colour: [f32; 4],
    /// View-space light position (w = 1) or direction towards the light (w = 0).
    pub light: [f32; 4],
    /// x ambient, y specular strength, z Phong exponent, w light intensity.
    pub params: [f32; 4],
    pub wire_colour: [f32; 4],
    /// Background: top and bottom colours, linear RGB.
    pub background_top: [f32; 4],
    pub background_bottom: [f32; 4],
    /// x shading mode, y use vertex colours, z orthographic projection, w flags: 1 cut along
    /// `clip`, 2 fill the cut (back faces of a closed model show the cut face).
    pub mode: [u32; 4],
    /// Colour by the per-vertex scalar: x the value at the colour map's start, y at its end, z 1
    /// when on, w 1 for labels (each triangle its first vertex's, not interpolated).
    pub scalar: [f32; 4],
    /// The clipping plane in model space, (n, d): fragments with n·p + d < 0 are cut away.
    pub clip: [f32; 4],
}

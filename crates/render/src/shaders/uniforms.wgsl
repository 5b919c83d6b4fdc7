// The per-draw uniform block of the mesh and background shaders, put before each of them (one
// definition; gpu_types.rs's `Uniforms` matches it, and tests/shaders.rs checks the layout).

struct Uniforms {
    model_view: mat4x4<f32>,
    projection: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
    colour: vec4<f32>,
    light: vec4<f32>,
    params: vec4<f32>,
    wire_colour: vec4<f32>,
    background_top: vec4<f32>,
    background_bottom: vec4<f32>,
    mode: vec4<u32>,
    scalar: vec4<f32>,
    clip: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

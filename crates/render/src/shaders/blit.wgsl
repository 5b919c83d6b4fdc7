// Copies a texture into part of another target: each target pixel loads exactly one source texel
// (no filtering, no colour conversion), so at scale 1 what was rendered reaches the screen
// unchanged; at scale 2 each texel covers 2 × 2 pixels (the quick picture drawn while moving).

@group(0) @binding(0) var source: texture_2d<f32>;
// xy: the target pixel where the source's top-left texel goes; z: target pixels per texel.
@group(0) @binding(1) var<uniform> origin: vec4<f32>;

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(source)) - vec2<i32>(1);
    let texel = clamp(vec2<i32>(floor((p.xy - origin.xy) / origin.z)), vec2<i32>(0), size);
    return textureLoad(source, texel, 0);
}

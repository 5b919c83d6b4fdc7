// Adds one jittered picture to the running mean of the pictures before it (a box filter over the
// pixel: supersampling spread over frames). The sum is kept in linear light at half-float
// precision; the mean is written both to the next sum and, encoded as sRGB by the target, to the
// picture shown.

@group(0) @binding(0) var picture: texture_2d<f32>;
@group(0) @binding(1) var sum: texture_2d<f32>;
// x: the new picture's weight, 1 / (the pictures in the mean, itself included).
@group(0) @binding(2) var<uniform> weight: vec4<f32>;

struct Out {
    @location(0) sum: vec4<f32>,
    @location(1) shown: vec4<f32>,
}

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> Out {
    let texel = vec2<i32>(p.xy);
    let latest = textureLoad(picture, texel, 0);
    let old = textureLoad(sum, texel, 0);
    let mean = mix(old, latest, weight.x);
    return Out(mean, mean);
}

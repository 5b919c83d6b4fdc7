// The last step of weighted blended order-independent transparency (McGuire and Bavoil, 2013):
// the transparent surfaces' weighted colours and their coverage were summed (accum) and their
// transmittance multiplied (reveal), in any order; here their average colour goes over the opaque
// picture by the coverage. TEXTURE and SAMPLE are filled in for single- or multisampled targets
// (each sample is composed on its own, so MSAA edges stay).

@group(0) @binding(0) var accum_texture: TEXTURE;
@group(0) @binding(1) var reveal_texture: TEXTURE;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) p: vec4<f32>/*SAMPLE_INPUT*/) -> @location(0) vec4<f32> {
    let at = vec2<i32>(p.xy);
    let reveal = textureLoad(reveal_texture, at, SAMPLE).r;
    if reveal >= 0.9999 {
        discard;
    }
    let accum = textureLoad(accum_texture, at, SAMPLE);
    return vec4<f32>(accum.rgb / max(accum.a, 1.0e-5), 1.0 - reveal);
}

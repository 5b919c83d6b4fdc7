// The vertex stage of every pass over a whole picture (the blit, FXAA, the stereo compositor, the
// accumulation): one triangle that covers the target, from three vertex indices and no buffer.

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

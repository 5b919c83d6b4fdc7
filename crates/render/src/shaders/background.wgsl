// The background: one triangle over the whole view, coloured from top to bottom.

// `Uniforms` and its binding `u` come from uniforms.wgsl, which the renderer puts first.

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) t: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> Out {
    // (-1, -1), (3, -1), (-1, 3): covers the view.
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    var out: Out;
    out.clip = vec4<f32>(x, y, 1.0, 1.0);
    out.t = (y + 1.0) * 0.5;
    return out;
}

@fragment
fn fs_main(in: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(mix(u.background_bottom.rgb, u.background_top.rgb, clamp(in.t, 0.0, 1.0)), 1.0);
}

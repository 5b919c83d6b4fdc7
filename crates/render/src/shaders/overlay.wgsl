// Lines and dots drawn over the finished picture of each eye (centrelines, landmarks,
// measurements), so that in stereo they stand at their depth in both eyes. Each instance is a
// segment from `a` to `b` (model space), `width` pixels wide, expanded here into a quad in screen
// pixels; a negative width draws a round dot of that diameter at `a`. Edges are smoothed over
// one pixel. Colours are sRGB bytes blended as bytes, as the 2-D overlay of the mono view is.

struct Overlay {
    clip: mat4x4<f32>,
    viewport: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> u: Overlay;

struct Segment {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) colour: vec4<f32>,
    @location(3) width: f32,
};

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) colour: vec4<f32>,
    // Pixels from the segment's middle line (across) and from its middle (along, for dots).
    @location(1) offset: vec2<f32>,
    @location(2) half: f32,
    @location(3) dot: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) v: u32, s: Segment) -> Out {
    var out: Out;
    let ca = u.clip * vec4<f32>(s.a, 1.0);
    let cb = u.clip * vec4<f32>(s.b, 1.0);
    out.colour = s.colour;
    let dot = s.width < 0.0;
    out.dot = select(0.0, 1.0, dot);
    let half = abs(s.width) * 0.5 + 0.5;
    out.half = half;
    // Behind the eye: nothing (a degenerate quad).
    if ca.w <= 0.0 || cb.w <= 0.0 {
        out.position = vec4<f32>(2.0, 2.0, 0.0, 1.0);
        out.offset = vec2<f32>(0.0);
        return out;
    }
    let pa = ca.xy / ca.w * 0.5 * u.viewport;
    let pb = cb.xy / cb.w * 0.5 * u.viewport;
    var dir = vec2<f32>(1.0, 0.0);
    let len = length(pb - pa);
    if !dot && len > 1e-4 {
        dir = (pb - pa) / len;
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    // Corners 0..5 of two triangles: which end, which side.
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let end = select(ends[v], 0.0, dot);
    let side = sides[v];
    let out_along = (ends[v] * 2.0 - 1.0) * half;
    let c = mix(ca, cb, end);
    let p = mix(pa, pb, end) + normal * side * half + dir * out_along;
    out.offset = vec2<f32>(side * half, select(0.0, out_along, dot));
    out.position = vec4<f32>(p / (0.5 * u.viewport) * c.w, 0.0, c.w);
    return out;
}

@fragment
fn fs_main(in: Out) -> @location(0) vec4<f32> {
    let d = select(abs(in.offset.x), length(in.offset), in.dot > 0.5);
    let cover = clamp(in.half - d, 0.0, 1.0);
    return vec4<f32>(in.colour.rgb, in.colour.a * cover);
}

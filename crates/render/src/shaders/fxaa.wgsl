// Fast approximate anti-aliasing (after Timothy Lottes' FXAA, its "console" form): where the
// luma of a pixel's neighbourhood changes sharply, blend along the edge's direction, found from
// the four diagonal neighbours. It reads the finished single-sample picture as its encoded bytes
// (so luma is perceptual) and writes bytes; flat areas are copied unchanged.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var linear_clamp: sampler;

// Contrast below max(EDGE_MIN, EDGE_THRESHOLD × the brightest luma) is no edge.
const EDGE_THRESHOLD: f32 = 0.125;
const EDGE_MIN: f32 = 0.0312;
// How far along the edge to blend, in pixels, and how much a weak direction is damped.
const SPAN_MAX: f32 = 8.0;
const REDUCE_MUL: f32 = 0.125;
const REDUCE_MIN: f32 = 0.0078125;

fn luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.299, 0.587, 0.114));
}

fn at(uv: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(source, linear_clamp, uv, 0.0).rgb;
}

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(p.xy);
    let size = vec2<i32>(textureDimensions(source));
    let m = textureLoad(source, texel, 0).rgb;
    let last = size - vec2<i32>(1);
    let nw = luma(textureLoad(source, clamp(texel + vec2<i32>(-1, -1), vec2<i32>(0), last), 0).rgb);
    let ne = luma(textureLoad(source, clamp(texel + vec2<i32>(1, -1), vec2<i32>(0), last), 0).rgb);
    let sw = luma(textureLoad(source, clamp(texel + vec2<i32>(-1, 1), vec2<i32>(0), last), 0).rgb);
    let se = luma(textureLoad(source, clamp(texel + vec2<i32>(1, 1), vec2<i32>(0), last), 0).rgb);
    let lm = luma(m);
    let lo = min(lm, min(min(nw, ne), min(sw, se)));
    let hi = max(lm, max(max(nw, ne), max(sw, se)));
    if hi - lo < max(EDGE_MIN, hi * EDGE_THRESHOLD) {
        return vec4<f32>(m, 1.0);
    }
    var dir = vec2<f32>(-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
    let reduce = max((nw + ne + sw + se) * (0.25 * REDUCE_MUL), REDUCE_MIN);
    let scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    let inv = 1.0 / vec2<f32>(size);
    dir = clamp(dir * scale, vec2<f32>(-SPAN_MAX), vec2<f32>(SPAN_MAX)) * inv;
    let uv = p.xy * inv;
    let a = 0.5 * (at(uv + dir * (1.0 / 3.0 - 0.5)) + at(uv + dir * (2.0 / 3.0 - 0.5)));
    let b = a * 0.5 + 0.25 * (at(uv - dir * 0.5) + at(uv + dir * 0.5));
    let lb = luma(b);
    if lb < lo || lb > hi {
        return vec4<f32>(a, 1.0);
    }
    return vec4<f32>(b, 1.0);
}

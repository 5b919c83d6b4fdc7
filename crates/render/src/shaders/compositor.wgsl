// The stereo compositor (SPEC §5): one pass that makes the stereo picture from the two eyes'
// pictures. Every output pixel takes whole texels (textureLoad, no filtering), so the interlaced
// modes are pixel exact. Sources and target are the pictures' plain Rgba8Unorm views, so bytes are
// copied as they are — except for the Dubois anaglyph, which mixes colours in linear light: for it
// the Rust side binds the sRGB views, and the texture units decode and encode.

@group(0) @binding(0) var left: texture_2d<f32>;
@group(0) @binding(1) var right: texture_2d<f32>;

struct Params {
    // The mode's index in StereoMode::ALL.
    mode: u32,
    pad: u32,
    // Where the picture's top-left pixel is on the screen: rows and columns count from there.
    screen_offset: vec2<i32>,
    // The part of the output each eye fills (half of it in the side-by-side and top-bottom modes).
    eye_size: vec2<i32>,
    // Output pixels per eye pixel: 2 along the interlacing when the eyes were drawn at half
    // resolution (the preview while moving), else 1.
    eye_scale: vec2<i32>,
};
@group(0) @binding(2) var<uniform> params: Params;

const LEFT: u32 = 1u;
const RIGHT: u32 = 2u;
const ROWS: u32 = 3u;
const COLUMNS: u32 = 4u;
const CHECKERBOARD: u32 = 5u;
const ANAGLYPH: u32 = 6u;
const ANAGLYPH_DUBOIS: u32 = 7u;
const SIDE_BY_SIDE: u32 = 8u;
const SIDE_BY_SIDE_HALF: u32 = 9u;
const TOP_BOTTOM: u32 = 10u;
const TOP_BOTTOM_HALF: u32 = 11u;

fn load_left(p: vec2<i32>) -> vec4<f32> {
    return textureLoad(left, clamp(p, vec2<i32>(0), vec2<i32>(textureDimensions(left)) - vec2<i32>(1)), 0);
}

fn load_right(p: vec2<i32>) -> vec4<f32> {
    return textureLoad(right, clamp(p, vec2<i32>(0), vec2<i32>(textureDimensions(right)) - vec2<i32>(1)), 0);
}

// Even (two's complement: also for negative offsets) screen coordinate: the left eye's.
fn even(v: i32) -> bool {
    return (v & 1) == 0;
}

// Eric Dubois' least-squares red–cyan matrices (2001), for linear light; columns are the
// source's r, g and b.
fn dubois(l: vec3<f32>, r: vec3<f32>) -> vec3<f32> {
    let ml = mat3x3<f32>(
        vec3<f32>(0.456, -0.040, -0.015),
        vec3<f32>(0.500, -0.038, -0.021),
        vec3<f32>(0.176, -0.016, -0.005),
    );
    let mr = mat3x3<f32>(
        vec3<f32>(-0.043, 0.378, -0.072),
        vec3<f32>(-0.088, 0.734, -0.113),
        vec3<f32>(-0.002, -0.018, 1.226),
    );
    return clamp(ml * l + mr * r, vec3<f32>(0.0), vec3<f32>(1.0));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(floor(frag.xy));
    let screen = p + params.screen_offset;
    // Where p is in a full-size eye picture (the interlaced and anaglyph modes).
    let e = p / params.eye_scale;
    switch params.mode {
        case LEFT: {
            return load_left(e);
        }
        case RIGHT: {
            return load_right(e);
        }
        case ROWS: {
            return select(load_right(e), load_left(e), even(screen.y));
        }
        case COLUMNS: {
            return select(load_right(e), load_left(e), even(screen.x));
        }
        case CHECKERBOARD: {
            return select(load_right(e), load_left(e), even(screen.x + screen.y));
        }
        case ANAGLYPH: {
            return vec4<f32>(load_left(e).r, load_right(e).gb, 1.0);
        }
        case ANAGLYPH_DUBOIS: {
            return vec4<f32>(dubois(load_left(e).rgb, load_right(e).rgb), 1.0);
        }
        case SIDE_BY_SIDE, SIDE_BY_SIDE_HALF: {
            if p.x < params.eye_size.x {
                return load_left(p);
            }
            return load_right(p - vec2<i32>(params.eye_size.x, 0));
        }
        case TOP_BOTTOM, TOP_BOTTOM_HALF: {
            if p.y < params.eye_size.y {
                return load_left(p);
            }
            return load_right(p - vec2<i32>(0, params.eye_size.y));
        }
        default: {
            return load_left(p);
        }
    }
}

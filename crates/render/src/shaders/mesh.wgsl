// The surface in every shading mode of SPEC §3.2, and the wireframe overlay.
// One lighting function, `shade`, serves all modes; each mode picks which of its terms to use and
// whether it runs per vertex (0, 1) or per fragment (2-5, flat). Lighting is two-sided: the back of
// a surface (seen through an open vessel end) is lit with its normal turned towards the viewer.

// `Uniforms` and its binding `u` come from uniforms.wgsl, which the renderer puts first.

const MODE_GOURAUD: u32 = 0u;
const MODE_DIFFUSE_VERTEX: u32 = 1u;
const MODE_DIFFUSE: u32 = 2u;
const MODE_AMBIENT: u32 = 3u;
const MODE_BLINN_PHONG: u32 = 4u;
const MODE_PHONG: u32 = 5u;
const MODE_FLAT: u32 = 6u;

const SPECULAR_NONE: u32 = 0u;
// Half vector with the viewer at infinity (0, 0, 1), as fixed-function OpenGL did.
const SPECULAR_BLINN: u32 = 1u;
// Reflection vector against the direction to the viewer from the fragment's own position.
const SPECULAR_PHONG: u32 = 2u;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
    // The value to colour by (u.scalar.z = 1), interpolated before the colour-map lookup.
    @location(3) scalar: f32,
};

// The colour map's 256 entries, start to end (sRGB, read as linear).
@group(0) @binding(1) var colour_map: texture_2d<f32>;

// The colour of `s` in the colour map over u.scalar.x..u.scalar.y; grey where there is no value.
fn mapped(s: f32) -> vec3<f32> {
    // NaN by its bits: compilers may assume `s != s` is false.
    if (bitcast<u32>(s) & 0x7fffffffu) > 0x7f800000u {
        return vec3<f32>(0.25, 0.25, 0.25);
    }
    let t = clamp((s - u.scalar.x) / (u.scalar.y - u.scalar.x), 0.0, 1.0);
    let texels = i32(textureDimensions(colour_map).x);
    let i = clamp(i32(floor(t * f32(texels))), 0, texels - 1);
    return textureLoad(colour_map, vec2<i32>(i, 0), 0).rgb;
}

// Modes 2-5 and flat light each fragment; they interpolate its position, normal and colour.
struct FragmentLitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
    @location(3) scalar: f32,
    // Labels are not interpolated: each triangle takes its first vertex's.
    @location(4) @interpolate(flat) label: f32,
    // Which side of the clipping plane (u.clip) the fragment is on.
    @location(5) side: f32,
};

// Modes 0 and 1 light each vertex and interpolate the results, for the front and the back.
struct VertexLitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) front: vec3<f32>,
    @location(1) back: vec3<f32>,
    @location(2) side: f32,
    @location(3) view_position: vec3<f32>,
};

const CLIP_ON: u32 = 1u;
const CLIP_FILL: u32 = 2u;

fn side_of(position: vec3<f32>) -> f32 {
    return dot(u.clip.xyz, position) + u.clip.w;
}

// The cut face of a closed model: where its back faces show through the cut, the section lies in
// front of them, so they are lit as the plane (facing the viewer) in the draw's colour.
fn cut_face(view_position: vec3<f32>) -> vec3<f32> {
    var n = normalize((u.normal_matrix * vec4<f32>(u.clip.xyz, 0.0)).xyz);
    if dot(n, to_viewer(view_position)) < 0.0 {
        n = -n;
    }
    return shade(n, view_position, u.colour.rgb * 0.8, true, SPECULAR_NONE);
}

fn to_light(p: vec3<f32>) -> vec3<f32> {
    if u.light.w > 0.5 {
        return normalize(u.light.xyz - p);
    }
    return normalize(u.light.xyz);
}

fn to_viewer(p: vec3<f32>) -> vec3<f32> {
    if u.mode.z == 1u {
        return vec3<f32>(0.0, 0.0, 1.0);
    }
    return normalize(-p);
}

// Ambient + diffuse + specular at view-space position `p` with unit normal `n`.
fn shade(n: vec3<f32>, p: vec3<f32>, albedo: vec3<f32>, ambient: bool, specular: u32) -> vec3<f32> {
    let l = to_light(p);
    let intensity = u.params.w;
    let n_dot_l = max(dot(n, l), 0.0);
    var c = albedo * n_dot_l * intensity;
    if ambient {
        c += albedo * u.params.x;
    }
    if n_dot_l > 0.0 {
        if specular == SPECULAR_BLINN {
            let h = normalize(l + vec3<f32>(0.0, 0.0, 1.0));
            c += vec3<f32>(u.params.y * pow(max(dot(n, h), 0.0), 4.0 * u.params.z) * intensity);
        } else if specular == SPECULAR_PHONG {
            let r = reflect(-l, n);
            c += vec3<f32>(u.params.y * pow(max(dot(r, to_viewer(p)), 0.0), u.params.z) * intensity);
        }
    }
    return c;
}

fn albedo_of(v: VertexIn) -> vec3<f32> {
    if u.scalar.z > 0.5 {
        return mapped(v.scalar);
    }
    if u.mode.y == 1u {
        return v.colour.rgb;
    }
    return u.colour.rgb;
}

// The vertex in view space and its unit normal (the normal matrix keeps it perpendicular).
fn view_normal(v: VertexIn) -> vec3<f32> {
    let n = (u.normal_matrix * vec4<f32>(v.normal, 0.0)).xyz;
    let len = length(n);
    if len > 0.0 {
        return n / len;
    }
    return vec3<f32>(0.0, 0.0, 1.0);
}

@vertex
fn vs_fragment_lit(v: VertexIn) -> FragmentLitOut {
    var out: FragmentLitOut;
    let p = u.model_view * vec4<f32>(v.position, 1.0);
    out.clip = u.projection * p;
    out.view_position = p.xyz;
    out.normal = view_normal(v);
    // Coloured by value, the fragment looks its colour up: no lookup here too.
    if u.scalar.z > 0.5 {
        out.albedo = u.colour.rgb;
    } else {
        out.albedo = albedo_of(v);
    }
    out.scalar = v.scalar;
    out.label = v.scalar;
    out.side = side_of(v.position);
    return out;
}

@fragment
fn fs_fragment_lit(in: FragmentLitOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    if (u.mode.w & CLIP_ON) != 0u {
        if in.side < 0.0 {
            discard;
        }
        if !front && (u.mode.w & CLIP_FILL) != 0u {
            return vec4<f32>(cut_face(in.view_position), 1.0);
        }
    }
    return vec4<f32>(lit_fragment(in, front), 1.0);
}

// What transparent surfaces add up (weighted blended order-independent transparency, McGuire and
// Bavoil 2013): their colour times coverage, weighted towards the viewer, summed in `accum`, and
// the light they let through, multiplied in `reveal`; oit.wgsl composes them over the opaque picture.
struct TransparentOut {
    @location(0) accum: vec4<f32>,
    @location(1) reveal: f32,
};

@fragment
fn fs_transparent(in: FragmentLitOut, @builtin(front_facing) front: bool) -> TransparentOut {
    if (u.mode.w & CLIP_ON) != 0u && in.side < 0.0 {
        discard;
    }
    let c = lit_fragment(in, front);
    let a = u.colour.a;
    let z = in.clip.z;
    let w = clamp(pow(min(1.0, a * 10.0) + 0.01, 3.0) * 1.0e8 * pow(1.0 - z * 0.9, 3.0), 1.0e-2, 3.0e3);
    var out: TransparentOut;
    out.accum = vec4<f32>(c * a, a) * w;
    out.reveal = a;
    return out;
}

// The colour of a fragment lit per fragment (modes 2-5 and flat; the per-vertex modes, drawn
// transparent, light per fragment as mode 5 does).
fn lit_fragment(in: FragmentLitOut, front: bool) -> vec3<f32> {
    let mode = u.mode.x;
    var n: vec3<f32>;
    if mode == MODE_FLAT {
        // The triangle's own normal from screen-space derivatives, turned towards the viewer.
        n = normalize(cross(dpdx(in.view_position), dpdy(in.view_position)));
        if dot(n, to_viewer(in.view_position)) < 0.0 {
            n = -n;
        }
    } else {
        n = normalize(in.normal);
        if !front {
            n = -n;
        }
    }
    var albedo = in.albedo;
    if u.scalar.z > 0.5 {
        albedo = mapped(select(in.scalar, in.label, u.scalar.w > 0.5));
    }
    var c: vec3<f32>;
    switch mode {
        case MODE_DIFFUSE: {
            c = shade(n, in.view_position, albedo, false, SPECULAR_NONE);
        }
        case MODE_AMBIENT: {
            c = shade(n, in.view_position, albedo, true, SPECULAR_NONE);
        }
        case MODE_BLINN_PHONG: {
            c = shade(n, in.view_position, albedo, true, SPECULAR_BLINN);
        }
        default: {
            c = shade(n, in.view_position, albedo, true, SPECULAR_PHONG);
        }
    }
    return c;
}

@vertex
fn vs_vertex_lit(v: VertexIn) -> VertexLitOut {
    var out: VertexLitOut;
    let p = u.model_view * vec4<f32>(v.position, 1.0);
    out.clip = u.projection * p;
    let n = view_normal(v);
    let albedo = albedo_of(v);
    if u.mode.x == MODE_GOURAUD {
        out.front = shade(n, p.xyz, albedo, true, SPECULAR_BLINN);
        out.back = shade(-n, p.xyz, albedo, true, SPECULAR_BLINN);
    } else {
        out.front = shade(n, p.xyz, albedo, false, SPECULAR_NONE);
        out.back = shade(-n, p.xyz, albedo, false, SPECULAR_NONE);
    }
    out.side = side_of(v.position);
    out.view_position = p.xyz;
    return out;
}

@fragment
fn fs_vertex_lit(in: VertexLitOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    if (u.mode.w & CLIP_ON) != 0u {
        if in.side < 0.0 {
            discard;
        }
        if !front && (u.mode.w & CLIP_FILL) != 0u {
            return vec4<f32>(cut_face(in.view_position), 1.0);
        }
    }
    return vec4<f32>(select(in.back, in.front, front), 1.0);
}

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) side: f32,
};

@vertex
fn vs_lines(@location(0) position: vec3<f32>) -> LineOut {
    var out: LineOut;
    out.side = side_of(position);
    let clip = u.projection * u.model_view * vec4<f32>(position, 1.0);
    // Pulled a little towards the viewer so the edges win the depth test against their own faces.
    out.clip = vec4<f32>(clip.xy, clip.z - 2.0e-4 * clip.w, clip.w);
    return out;
}

@fragment
fn fs_lines(in: LineOut) -> @location(0) vec4<f32> {
    if (u.mode.w & CLIP_ON) != 0u && in.side < 0.0 {
        discard;
    }
    return vec4<f32>(u.wire_colour.rgb, 1.0);
}

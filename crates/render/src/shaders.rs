//! The WGSL sources as the renderer compiles them: the mesh and background shaders share one
//! `Uniforms` block (uniforms.wgsl), put before each, so it is written once; the passes over a
//! whole picture share their vertex stage (full_screen.wgsl) the same way.

/// A shader module from WGSL source, labelled with its file's name.
pub(crate) fn module(
    device: &wgpu::Device,
    file: &'static str,
    source: impl Into<std::borrow::Cow<'static, str>>,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(file),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

pub const UNIFORMS: &str = include_str!("shaders/uniforms.wgsl");

/// The vertex stage that the passes over a whole picture share, put before each.
const FULL_SCREEN: &str = include_str!("shaders/full_screen.wgsl");

fn full_screen(fragment: &str) -> String {
    format!("{FULL_SCREEN}\n{fragment}")
}

pub fn mesh() -> String {
    format!("{UNIFORMS}\n{}", include_str!("shaders/mesh.wgsl"))
}

pub fn background() -> String {
    format!("{UNIFORMS}\n{}", include_str!("shaders/background.wgsl"))
}

pub fn compositor() -> String {
    full_screen(include_str!("shaders/compositor.wgsl"))
}

pub fn blit() -> String {
    full_screen(include_str!("shaders/blit.wgsl"))
}

pub fn fxaa() -> String {
    full_screen(include_str!("shaders/fxaa.wgsl"))
}

pub fn accumulate() -> String {
    full_screen(include_str!("shaders/accumulate.wgsl"))
}

pub fn overlay() -> &'static str {
    include_str!("shaders/overlay.wgsl")
}

/// The transparency compositor for targets of `samples` samples per pixel.
pub fn oit(samples: u32) -> String {
    let source = include_str!("shaders/oit.wgsl");
    if samples > 1 {
        source
            .replace("TEXTURE", "texture_multisampled_2d<f32>")
            .replace("/*SAMPLE_INPUT*/", ", @builtin(sample_index) sample: u32")
            .replace("SAMPLE)", "i32(sample))")
    } else {
        source.replace("TEXTURE", "texture_2d<f32>").replace("SAMPLE)", "0)")
    }
}

/// Every shader as compiled, with its file name (for validation tests).
pub fn all() -> Vec<(&'static str, String)> {
    vec![
        ("mesh.wgsl", mesh()),
        ("background.wgsl", background()),
        ("compositor.wgsl", compositor()),
        ("blit.wgsl", blit()),
        ("fxaa.wgsl", fxaa()),
        ("overlay.wgsl", overlay().to_owned()),
        ("accumulate.wgsl", accumulate()),
        ("oit.wgsl, single-sampled", oit(1)),
        ("oit.wgsl, multisampled", oit(4)),
    ]
}

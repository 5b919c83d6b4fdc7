//! Helpers for the rendering tests: the test adapter (lavapipe), framed renders, golden images.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use glam::{Mat4, Quat};
use vena_camera::{DEFAULT_FOV_Y_DEGREES as FOV_Y_DEGREES, Framing, StandardView};
use vena_mesh::Mesh;
use vena_render::{
    AdapterRequest, AntiAliasing, Background, FrameCamera, GpuContext, GpuMesh, RenderOptions, Renderer, ShadingMode,
    Srgb,
};

/// The adapter every rendering test uses. A machine without one fails the tests, loudly: they must
/// never pass by skipping (CI installs Mesa's lavapipe, package mesa-vulkan-drivers).
pub fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<GpuContext> = OnceLock::new();
    CTX.get_or_init(|| match GpuContext::new(&AdapterRequest::for_tests()) {
        Ok(c) => {
            eprintln!("rendering tests on {}", c.describe());
            c
        }
        Err(e) => panic!("no GPU adapter for the rendering tests: {e}"),
    })
}

pub fn corpus_file(rel: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data").join(rel);
    assert!(p.is_file(), "missing test corpus file {}", p.display());
    p
}

pub fn aneurism() -> Mesh {
    vena_mesh::load(corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp")).unwrap()
}

pub const BLACK: Background = Background::Solid(Srgb([0, 0, 0]));

pub fn options(size: u32, shading: ShadingMode) -> RenderOptions {
    // The goldens are of 4× MSAA (each anti-aliasing mode has its own, in golden.rs).
    RenderOptions { size: [size, size], shading, background: BLACK, aa: AntiAliasing::Msaa, ..RenderOptions::default() }
}

/// Renders `mesh` framed per SPEC §1.5 from `orientation`.
pub fn render_oriented(mesh: &Mesh, options: &RenderOptions, orientation: Quat, ortho: bool) -> image::RgbaImage {
    let ctx = ctx();
    let mut gpu = GpuMesh::upload(ctx, mesh).unwrap();
    if options.wireframe {
        gpu.prepare_wireframe(ctx, mesh).unwrap();
    }
    let b = mesh.bounds();
    let fov = FOV_Y_DEGREES.to_radians();
    let framing = Framing::for_box(b.min, b.max, fov, options.aspect());
    let camera = framing.camera(orientation, ortho, fov, options.aspect());
    let frame = FrameCamera {
        view: camera.view_matrix(),
        projection: camera.projection_matrix(options.aspect(), framing.radius),
        orthographic: ortho,
    };
    let mut renderer = Renderer::new(ctx);
    renderer.render_image(ctx, &gpu, Mat4::from_translation(framing.model_offset), &frame, options).unwrap()
}

/// Renders `mesh`, already uploaded as `gpu`, framed from the front (SPEC §1.5).
pub fn render_uploaded(mesh: &Mesh, gpu: &GpuMesh, options: &RenderOptions) -> image::RgbaImage {
    render_from(mesh, gpu, StandardView::Front, options).0
}

/// Renders `mesh`, already uploaded as `gpu`, framed from `view`; with the level of detail drawn.
#[allow(dead_code)]
pub fn render_from(
    mesh: &Mesh,
    gpu: &GpuMesh,
    view: StandardView,
    options: &RenderOptions,
) -> (image::RgbaImage, usize) {
    let ctx = ctx();
    let b = mesh.bounds();
    let fov = FOV_Y_DEGREES.to_radians();
    let framing = Framing::for_box(b.min, b.max, fov, options.aspect());
    let camera = framing.camera(view.orientation(), false, fov, options.aspect());
    let frame = FrameCamera {
        view: camera.view_matrix(),
        projection: camera.projection_matrix(options.aspect(), framing.radius),
        orthographic: false,
    };
    let target = vena_render::OffscreenTarget::new(ctx, options.size, options.sample_count(ctx.is_software())).unwrap();
    let mut renderer = Renderer::new(ctx);
    let mut progress = vena_render::DrawProgress::default();
    let model = Mat4::from_translation(framing.model_offset);
    let budget = vena_render::PartBudget::WHOLE;
    renderer.draw_stereo_part(ctx, &target, gpu, model, &[frame, frame], options, &mut progress, budget).unwrap();
    (target.read(ctx).unwrap(), progress.level().unwrap())
}

/// The model matrix and the two eyes' cameras for `options.stereo`, framed for a view of
/// `aspect` from the front.
pub fn eyes(mesh: &Mesh, options: &RenderOptions, aspect: f32) -> (Mat4, [FrameCamera; 2]) {
    let b = mesh.bounds();
    let fov = FOV_Y_DEGREES.to_radians();
    let framing = Framing::for_box(b.min, b.max, fov, aspect);
    let camera = framing.camera(StandardView::Front.orientation(), false, fov, aspect);
    (Mat4::from_translation(framing.model_offset), options.stereo.eye_frames(&camera, framing.radius, aspect))
}

/// The stereo picture of `options.stereo`, each eye framed as the mode asks.
pub fn render_stereo(mesh: &Mesh, options: &RenderOptions) -> image::RgbaImage {
    render_stereo_with_aspect(mesh, options, options.stereo.mode.eye_aspect(options.size))
}

pub fn render_stereo_with_aspect(mesh: &Mesh, options: &RenderOptions, aspect: f32) -> image::RgbaImage {
    let ctx = ctx();
    let gpu = GpuMesh::upload(ctx, mesh).unwrap();
    let (model, eyes) = eyes(mesh, options, aspect);
    Renderer::new(ctx).render_stereo_image(ctx, &gpu, model, &eyes, options).unwrap()
}

pub fn render(mesh: &Mesh, options: &RenderOptions) -> image::RgbaImage {
    render_oriented(mesh, options, StandardView::Front.orientation(), false)
}

pub fn luma(p: &image::Rgba<u8>) -> f32 {
    0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])
}

/// Mean absolute difference per channel, over all pixels (0–255).
pub fn mean_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let sum: u64 = a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| u64::from(x.abs_diff(*y))).sum();
    sum as f64 / a.as_raw().len() as f64
}

/// How far a render may drift from its golden image. Made on llvmpipe (Mesa 22.3.6, LLVM 15,
/// lavapipe), which renders these images bit for bit the same every run; the slack allows other
/// versions of it their rounding at triangle edges: at most 0.5% of pixels off by more than 8/255.
pub const GOLDEN_PIXEL_TOLERANCE: u8 = 8;
pub const GOLDEN_MAX_OFF_FRACTION: f64 = 0.005;

/// Compares with `tests/golden/NAME.png`; `UPDATE_GOLDEN=1` writes it instead. A failure writes the
/// actual picture and a difference image under target/golden-failures/.
pub fn check_golden(name: &str, actual: &image::RgbaImage) {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        save_small_png(actual, &golden);
        return;
    }
    let failures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/golden-failures");
    let expected = match image::open(&golden) {
        Ok(i) => i.to_rgba8(),
        Err(e) => {
            std::fs::create_dir_all(&failures).unwrap();
            actual.save(failures.join(format!("{name}.actual.png"))).unwrap();
            panic!("{name}: no golden image at {} ({e}); run with UPDATE_GOLDEN=1 to make it", golden.display());
        }
    };
    assert_eq!(expected.dimensions(), actual.dimensions(), "{name}: size differs from the golden image");
    let mut off = 0usize;
    let mut diff = image::RgbaImage::new(actual.width(), actual.height());
    for (x, y, p) in actual.enumerate_pixels() {
        let q = expected.get_pixel(x, y);
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        if d > GOLDEN_PIXEL_TOLERANCE {
            off += 1;
        }
        let v = d.saturating_mul(8);
        diff.put_pixel(x, y, image::Rgba([v, v, v, 255]));
    }
    let fraction = off as f64 / f64::from(actual.width() * actual.height());
    if fraction > GOLDEN_MAX_OFF_FRACTION {
        std::fs::create_dir_all(&failures).unwrap();
        actual.save(failures.join(format!("{name}.actual.png"))).unwrap();
        diff.save(failures.join(format!("{name}.diff.png"))).unwrap();
        panic!(
            "{name}: {:.2}% of pixels differ by more than {GOLDEN_PIXEL_TOLERANCE}/255 from {} (allowed {:.2}%); \
             actual and difference images are in {}",
            fraction * 100.0,
            golden.display(),
            GOLDEN_MAX_OFF_FRACTION * 100.0,
            failures.display()
        );
    }
}

fn save_small_png(image: &image::RgbaImage, path: &Path) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        file,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    );
    image::DynamicImage::ImageRgba8(image.clone()).to_rgb8().write_with_encoder(encoder).unwrap();
}

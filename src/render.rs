//! `vena render`: a model to PNG without a window, through the same renderer the viewer uses.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use glam::Mat4;
use vena_camera::{Camera, Framing, orbit};
use vena_render::{AdapterRequest, FrameCamera, GpuContext, GpuMesh, RenderOptions, Renderer};

use crate::cli::RenderArgs;
use crate::load::{SAMPLE, load};

/// The options a `vena render` command line asks for.
pub fn options(args: &RenderArgs) -> RenderOptions {
    let mut o = RenderOptions {
        size: args.size,
        shading: args.shading,
        msaa: args.msaa,
        wireframe: args.wireframe,
        ..Default::default()
    };
    if let Some(c) = args.color {
        o.material.color = c;
    }
    if let Some(b) = args.background {
        o.background = b;
    }
    o
}

/// The camera of SPEC §1.5 for a model with these bounds: centred, at d = r / tan(θ/2). Returns
/// the model matrix, the camera and the model's radius.
pub fn framed_camera(
    bounds: &vena_mesh::Bounds,
    options: &RenderOptions,
    orientation: glam::Quat,
    ortho: bool,
) -> (Mat4, Camera, f32) {
    let fov = options.fov_y_degrees.to_radians();
    let framing = Framing::for_box(bounds.min, bounds.max, fov, options.aspect());
    let camera = framing.camera(orientation, ortho, fov, options.aspect());
    (Mat4::from_translation(framing.model_offset), camera, framing.radius)
}

pub fn frame_camera(camera: &Camera, aspect: f32, radius: f32) -> FrameCamera {
    FrameCamera {
        view: camera.view_matrix(),
        projection: camera.projection_matrix(aspect, radius),
        orthographic: camera.projection.is_orthographic(),
    }
}

pub fn run(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let mut steps = Steps::new(args.timings);
    let options = options(args);
    // Opening the adapter and compiling the pipelines overlaps with reading the model.
    let request = AdapterRequest { name: args.adapter.clone(), prefer_cpu: false };
    let samples = options.sample_count();
    let gpu = std::thread::spawn(move || {
        GpuContext::new(&request).map(|ctx| {
            let mut renderer = Renderer::new(&ctx);
            renderer.prepare(&ctx, samples);
            (ctx, renderer)
        })
    });
    let path = args.file.clone().unwrap_or_else(|| SAMPLE.into());
    let loaded = load(&path, &args.load)?;
    steps.mark("load");
    let subdivided;
    let mesh = if args.subdivide > 0 {
        subdivided = crate::load::subdivide_mesh(&loaded.mesh, args.subdivide, &args.how)?;
        steps.mark("subdivide");
        &subdivided
    } else {
        &loaded.mesh
    };
    let (ctx, mut renderer) = gpu.join().map_err(|_| anyhow::anyhow!("the graphics set-up thread failed"))??;
    steps.mark("wait for the adapter");
    let mut gpu_mesh = GpuMesh::upload(&ctx, mesh);
    gpu_mesh.closed = loaded.closed_outward();
    if options.wireframe {
        gpu_mesh.prepare_wireframe(&ctx, mesh);
    }
    steps.mark("upload");
    let orientation = orbit(args.view, args.azimuth, args.elevation, args.roll);
    let (model, camera, radius) = framed_camera(&mesh.bounds(), &options, orientation, args.ortho);
    let target = vena_render::OffscreenTarget::new(&ctx, options.size, options.sample_count())?;
    renderer.draw(&ctx, &target, &gpu_mesh, model, &frame_camera(&camera, options.aspect(), radius), &options);
    let image = target.read(&ctx)?;
    steps.mark("draw + readback");
    save_png(&image, &args.output)?;
    steps.mark("png");
    steps.print();
    if args.frames > 0 {
        let frame = frame_camera(&camera, options.aspect(), radius);
        let t = Instant::now();
        for _ in 0..args.frames {
            renderer.draw(&ctx, &target, &gpu_mesh, model, &frame, &options);
            ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(args.frames);
        println!("frame time: {ms:.1} ms ({:.1} frames/s) over {} frames", 1e3 / ms, args.frames);
    }
    eprintln!(
        "wrote {} ({}×{}, {} triangles, {} on {}, {:.2} s)",
        args.output.display(),
        options.size[0],
        options.size[1],
        mesh.triangle_count(),
        options.shading.name(),
        ctx.info.name,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

pub fn save_png(image: &image::RgbaImage, path: &Path) -> Result<()> {
    let file = std::fs::File::create(path).with_context(|| format!("{}: cannot create", path.display()))?;
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Adaptive,
    );
    image.write_with_encoder(encoder).with_context(|| format!("{}: cannot write the PNG", path.display()))
}

/// Optional per-step timings for `--timings`.
struct Steps {
    on: bool,
    last: Instant,
    steps: Vec<(&'static str, f64)>,
}

impl Steps {
    fn new(on: bool) -> Steps {
        Steps { on, last: Instant::now(), steps: Vec::new() }
    }

    fn mark(&mut self, step: &'static str) {
        let now = Instant::now();
        self.steps.push((step, (now - self.last).as_secs_f64() * 1e3));
        self.last = now;
    }

    fn print(&self) {
        if self.on {
            let s: Vec<String> = self.steps.iter().map(|(n, ms)| format!("{n} {ms:.0}")).collect();
            eprintln!("timings (ms): {}", s.join(", "));
        }
    }
}

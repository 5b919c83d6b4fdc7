//! `vena render`: a model to PNG without a window, through the same renderer the viewer uses.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use glam::Mat4;
use vena_camera::{Camera, Framing, orbit};
use vena_render::{AdapterRequest, GpuContext, GpuMesh, RenderOptions, Renderer};

use crate::cli::RenderArgs;
use crate::load::{SAMPLE, load, load_unchecked};

/// The options a `vena render` command line asks for.
pub fn options(args: &RenderArgs) -> RenderOptions {
    let (aa, msaa) = args.aa.options(args.msaa);
    let lod = match args.lod {
        crate::cli::Lod::On => true,
        crate::cli::Lod::Off => false,
        crate::cli::Lod::Auto => args.frames > 0,
    };
    let mut o = RenderOptions {
        size: args.size,
        shading: args.shading,
        aa,
        msaa,
        lod,
        wireframe: args.wireframe,
        stereo: vena_render::Stereo {
            mode: args.stereo,
            rig: vena_camera::RigParams { eye_separation: args.eye_separation, convergence: args.convergence },
            swap_eyes: args.swap_eyes,
            screen_offset: args.screen_offset,
            preview: false,
        },
        ..Default::default()
    };
    if let Some(c) = args.colour {
        o.material.colour = c;
    }
    if let Some(b) = args.background {
        o.background = b;
    }
    o
}

/// `--colour-by group`, unless the file has an array of that name.
fn is_group_colouring(spec: &str, mesh: &vena_mesh::Mesh) -> bool {
    spec.eq_ignore_ascii_case("group") && !mesh.point_data.iter().any(|a| a.name == spec)
}

/// How each group is drawn, from `--colour-by group`, `--hide-group` and `--group-colour`.
pub(crate) fn group_styles(
    path: &Path,
    mesh: &vena_mesh::Mesh,
    args: &RenderArgs,
) -> Result<Vec<vena_render::GroupStyle>> {
    let by_group = args.colour_by.as_deref().is_some_and(|s| is_group_colouring(s, mesh));
    let per_group: Vec<(&str, f32)> = args
        .opacity
        .iter()
        .filter_map(|o| o.rsplit_once('='))
        .map(|(name, a)| Ok((name, opacity(a)?)))
        .collect::<Result<_>>()?;
    if !by_group && args.hide_group.is_empty() && args.group_colour.is_empty() && per_group.is_empty() {
        return Ok(Vec::new());
    }
    let mut styles: Vec<vena_render::GroupStyle> = (0..mesh.groups.len())
        .map(|k| vena_render::GroupStyle {
            colour: by_group.then(|| vena_render::own_group_colour(mesh.groups[k].colour, k)),
            ..Default::default()
        })
        .collect();
    let find = |name: &str| -> Result<Vec<usize>> {
        let found: Vec<usize> =
            mesh.groups.iter().enumerate().filter(|(_, g)| g.name == name).map(|(k, _)| k).collect();
        if found.is_empty() {
            let names: Vec<&str> = mesh.groups.iter().map(|g| g.name.as_str()).collect();
            anyhow::bail!(
                "{}: no group is called '{name}': {}",
                path.display(),
                if names.is_empty() {
                    "the model has no groups".to_owned()
                } else {
                    format!("use one of {}", names.join(", "))
                }
            );
        }
        Ok(found)
    };
    for name in &args.hide_group {
        for k in find(name)? {
            styles[k].visible = false;
        }
    }
    for (name, colour) in &args.group_colour {
        for k in find(name)? {
            styles[k].colour = Some(*colour);
        }
    }
    for (name, a) in per_group {
        for k in find(name)? {
            styles[k].opacity = a;
        }
    }
    Ok(styles)
}

/// An opacity from 0 (invisible) to 1 (opaque).
fn opacity(s: &str) -> Result<f32> {
    match s.trim().parse::<f32>() {
        Ok(a) if (0.0..=1.0).contains(&a) => Ok(a),
        _ => anyhow::bail!("'{s}' is not an opacity: give a number from 0 (invisible) to 1 (opaque)"),
    }
}

/// `--opacity A` without a group's name: the whole model's.
pub(crate) fn model_opacity(args: &RenderArgs) -> Result<f32> {
    match args.opacity.iter().rev().find(|o| !o.contains('=')) {
        Some(a) => opacity(a),
        None => Ok(1.0),
    }
}

/// The camera of SPEC §1.5 for a model with these bounds, for a view of `aspect`: centred, at
/// d = r / tan(θ/2). Returns the model matrix, the camera and the model's radius.
pub fn framed_camera(
    bounds: &vena_mesh::Bounds,
    aspect: f32,
    orientation: glam::Quat,
    ortho: bool,
) -> (Mat4, Camera, f32) {
    let fov = vena_camera::DEFAULT_FOV_Y_DEGREES.to_radians();
    let framing = Framing::for_box(bounds.min, bounds.max, fov, aspect);
    let camera = framing.camera(orientation, ortho, fov, aspect);
    (Mat4::from_translation(framing.model_offset), camera, framing.radius)
}

/// Where `vena render`'s picture is seen from: the model matrix, the centre camera (with the
/// aspect of one eye's picture) and each eye's frame. `vena pick` uses exactly this.
pub struct PictureCamera {
    pub model: Mat4,
    pub centre: vena_camera::FrameCamera,
    pub eyes: [vena_camera::FrameCamera; 2],
}

pub fn picture_camera(args: &RenderArgs, options: &RenderOptions, bounds: &vena_mesh::Bounds) -> PictureCamera {
    let orientation = orbit(args.view, args.azimuth, args.elevation, args.roll);
    // Each eye's camera frames the model for the eye's own picture (half of it, side by side).
    let aspect = options.stereo.mode.eye_aspect(options.size);
    let (model, camera, radius) = framed_camera(bounds, aspect, orientation, args.ortho);
    let eyes = options.stereo.eye_frames(&camera, radius, aspect);
    let centre = vena_camera::FrameCamera {
        view: camera.view_matrix(),
        projection: camera.projection_matrix(aspect, radius),
        orthographic: args.ortho,
    };
    PictureCamera { model, centre, eyes }
}

pub fn run(args: &RenderArgs) -> Result<()> {
    if let Some((plane, at)) = args.slice {
        return slice_picture(args, plane, at);
    }
    let start = Instant::now();
    let mut steps = Steps::new(args.timings);
    let options = options(args);
    // Opening the adapter and compiling the pipelines overlaps with reading the model.
    let request = AdapterRequest { name: args.adapter.clone(), prefer_cpu: false };
    let for_adapter = options.clone();
    let gpu = std::thread::spawn(move || {
        GpuContext::new(&request).and_then(|ctx| {
            let samples = for_adapter.sample_count(ctx.is_software());
            ctx.check_samples(samples)?;
            let mut renderer = Renderer::new(&ctx);
            renderer.prepare(&ctx, samples);
            Ok((ctx, renderer))
        })
    });
    let path = args.file.clone().unwrap_or_else(|| SAMPLE.into());
    // A plain picture of a file to be turned outward: the picture waits for the upload or the
    // orientation, not both.
    let speculate = !args.load.keep_winding
        && args.subdivide == 0
        && args.colour_by.is_none()
        && matches!(args.groups, crate::cli::Groups::File)
        && !options.wireframe;
    let (mut loaded, orienting) =
        if speculate { load_orienting(&path, args)? } else { (load(&path, &args.load)?, None) };
    steps.mark("load");
    let (shared, orienting) = orienting.unzip();
    let subdivided;
    let mesh = if let Some(shared) = &shared {
        shared.as_ref()
    } else if args.subdivide > 0 {
        subdivided = crate::load::subdivide_mesh(&loaded.mesh, args.subdivide, &args.how)?;
        steps.mark("subdivide");
        &subdivided
    } else {
        &loaded.mesh
    };
    let regrouped = crate::anatomy::regroup(&path, mesh, args.groups)?;
    if regrouped.is_some() {
        steps.mark("groups");
    }
    let mesh = regrouped.as_ref().unwrap_or(mesh);
    let (ctx, mut renderer) = gpu.join().map_err(|_| anyhow::anyhow!("the graphics set-up thread failed"))??;
    steps.mark("wait for the adapter");
    let mut gpu_mesh = GpuMesh::upload(&ctx, mesh)?;
    let oriented;
    let mesh = match orienting {
        None => mesh,
        Some(worker) => {
            let (report, flipped, topology) =
                worker.join().map_err(|_| anyhow::anyhow!("the orientation thread failed"))?;
            steps.mark("upload while orienting");
            loaded.orientation = report;
            loaded.topology = Some(topology);
            match flipped {
                None => mesh,
                Some(m) => {
                    oriented = m;
                    gpu_mesh = GpuMesh::upload(&ctx, &oriented)?;
                    &oriented
                }
            }
        }
    };
    gpu_mesh.closed = loaded.closed_outward();
    if options.wireframe {
        gpu_mesh.prepare_wireframe(&ctx, mesh)?;
    }
    steps.mark("upload");
    let mut options = options;
    let mut legend = None;
    options.clip = args.clip;
    options.opacity = model_opacity(args)?;
    options.groups = group_styles(&path, mesh, args)?;
    if let Some(spec) = args.colour_by.as_ref().filter(|s| !is_group_colouring(s, mesh)) {
        let source = vena_anatomy::field::ColourSource::parse(spec, mesh)
            .map_err(|e| anyhow::anyhow!("{}: {e}, or group (each group in its own colour)", path.display()))?;
        let (colour_by, summary) =
            crate::anatomy::colour_by(&path, mesh, loaded.units, &source, args.colour_map, args.range)?;
        gpu_mesh.set_scalars(&ctx, &summary.values)?;
        options.colour_by = Some(colour_by);
        println!("{}", summary.text);
        legend = Some((summary.title, summary.full));
        steps.mark("colour by value");
    }
    if options.lod {
        let levels =
            vena_mesh::lod::chain(mesh, &vena_mesh::Cancel::never(), &vena_mesh::Progress::none()).unwrap_or_default();
        gpu_mesh.set_levels(vena_render::Levels::make(&ctx, mesh, &levels)?);
        steps.mark("levels of detail");
    }
    if let Some(why) = vena_render::VisibleSurface::of(mesh, &options).nothing_shown(mesh) {
        eprintln!("vena: warning: {}: the picture shows none of the model: {why}", path.display());
    }
    let PictureCamera { model, eyes, .. } = picture_camera(args, &options, &mesh.bounds());
    let samples = if options.stereo.mode.composites() { 1 } else { options.sample_count(ctx.is_software()) };
    let target = vena_render::OffscreenTarget::new(&ctx, options.size, samples)?;
    renderer.draw_stereo(&ctx, &target, &gpu_mesh, model, &eyes, &options)?;
    let mut image = target.read(&ctx)?;
    if let (Some((title, full)), Some(colour_by), false) = (&legend, options.colour_by, args.no_legend) {
        crate::legend::draw(&mut image, &crate::legend::Legend { title, colour_by, full: *full });
    }
    if args.colour_by.as_deref().is_some_and(|s| is_group_colouring(s, mesh)) && !args.no_legend {
        let shown: Vec<(String, vena_render::Srgb)> = mesh
            .groups
            .iter()
            .zip(&options.groups)
            .filter(|(_, s)| s.visible)
            .filter_map(|(g, s)| s.colour.map(|c| (g.name.clone(), c)))
            .collect();
        crate::legend::draw_key(&mut image, &shown);
    }
    let level = vena_render::picture_level(&gpu_mesh, model, &eyes, &options, options.size);
    let drawn_level = match level {
        0 => String::new(),
        l => format!(
            " drawn as level of detail {l} of {} ({} triangles)",
            gpu_mesh.level_count(),
            gpu_mesh.triangles_at(l)
        ),
    };
    steps.mark("draw + readback");
    save_png(&image, &args.output)?;
    steps.mark("png");
    steps.print();
    if args.frames > 0 {
        let t = Instant::now();
        for _ in 0..args.frames {
            renderer.draw_stereo(&ctx, &target, &gpu_mesh, model, &eyes, &options)?;
            ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(args.frames);
        let aa = options.anti_aliasing(ctx.is_software()).label(options.msaa);
        let what = if options.stereo.mode.is_stereo() {
            format!(" ({} stereo, {aa})", options.stereo.mode.name())
        } else {
            format!(" ({aa})")
        };
        println!("frame time{what}: {ms:.1} ms ({:.1} frames/s) over {} frames", 1e3 / ms, args.frames);
    }
    eprintln!(
        "wrote {} ({}×{}, {} triangles{}, {} on {}, anti-aliasing {}, {:.2} s)",
        args.output.display(),
        options.size[0],
        options.size[1],
        mesh.triangle_count(),
        drawn_level,
        options.shading.name(),
        ctx.info.name,
        options.anti_aliasing(ctx.is_software()).label(options.msaa),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// What checks the orientation of a mesh that loading only turned, in a worker: the mesh (shared
/// with it), and the report, the oriented mesh if triangles flipped, and the topology.
type Orienting = (
    std::sync::Arc<vena_mesh::Mesh>,
    std::thread::JoinHandle<(vena_mesh::orient::OrientReport, Option<vena_mesh::Mesh>, vena_mesh::Topology)>,
);

/// Reads `path`, turned outward by its volume, and starts checking it edge by edge in a worker,
/// so the model can be uploaded meanwhile; when triangles flip, the caller uploads them and the
/// normals again, so the picture is the one of the oriented model. `loaded.mesh` is left empty:
/// the mesh is the worker's. A volume's surfaces and the built-in sample are outward already: no
/// worker.
fn load_orienting(path: &Path, args: &RenderArgs) -> Result<(vena_mesh::Loaded, Option<Orienting>)> {
    let mut as_read = load_unchecked(path, &args.load)?;
    let Some(unchecked) = as_read.unchecked.take() else { return Ok((as_read, None)) };
    let mesh = std::sync::Arc::new(std::mem::take(&mut as_read.mesh));
    let shared = mesh.clone();
    let worker = std::thread::spawn(move || {
        let mut topology = vena_mesh::Topology::build(mesh.positions.len(), &mesh.triangles);
        let (report, oriented) = vena_mesh::orient::orient_loaded_with(&mesh, &mut topology, Some(&unchecked));
        (report, oriented, topology)
    });
    Ok((as_read, Some((shared, worker))))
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

/// `--slice`: a grey-level volume's slice, windowed, fitted within `--size`; no GPU.
fn slice_picture(args: &RenderArgs, plane: vena_volume::slice::Plane, at: Option<f64>) -> Result<()> {
    use vena_volume::slice;
    let path = args.file.clone().unwrap_or_else(|| SAMPLE.into());
    if !vena_volume::is_volume(&path) {
        anyhow::bail!("{}: --slice takes a volume (a DICOM folder, NIfTI, NRRD, MetaImage or VTI)", path.display());
    }
    let options = vena_volume::dicom::DicomOptions { series: args.load.series.clone(), ..Default::default() };
    let volume = vena_volume::read_with(&path, &options)?;
    let s = slice::slice(&volume, plane, at.unwrap_or(f64::NAN));
    let (window, level) = match args.window {
        Some(crate::cli::Window::Given(w, l)) => (w, l),
        Some(crate::cli::Window::Preset(p)) => p.window(&volume),
        None => slice::default_window(&volume),
    };
    let grey = image::RgbaImage::from_raw(s.width as u32, s.height as u32, s.rgba(window, level))
        .context("the slice's pixels")?;
    let [w, h] = args.size;
    let scale = (f64::from(w) / s.width as f64).min(f64::from(h) / s.height as f64);
    let (fw, fh) =
        (((s.width as f64 * scale).round() as u32).max(1), ((s.height as f64 * scale).round() as u32).max(1));
    let fitted = image::imageops::resize(&grey, fw, fh, image::imageops::FilterType::Triangle);
    let mut out = image::RgbaImage::from_pixel(w, h, image::Rgba([0, 0, 0, 255]));
    image::imageops::overlay(&mut out, &fitted, i64::from((w - fw) / 2), i64::from((h - fh) / 2));
    out.save(&args.output).with_context(|| format!("{}: cannot write", args.output.display()))?;
    eprintln!(
        "wrote {} ({} slice at {} {:.2} mm, {}×{} pixels of {:.3} mm, window {window} level {level})",
        args.output.display(),
        plane.name(),
        plane.letter(),
        s.at,
        s.width,
        s.height,
        s.pixel
    );
    Ok(())
}

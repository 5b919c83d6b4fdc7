//! The mesh renderer: long-lived pipelines (made once per sample count), and per-frame draws that
//! only write uniform blocks (one per group style), bind and draw. A picture is drawn in passes,
//! one file each: the opaque pass ([`opaque`], with the [`background`] and the wireframe's
//! [`lines`] in it), and with transparent groups the [`transparency`] pass and its composition;
//! FXAA, the overlay's lines and dots (`crate::overlay`) and the stereo compositor follow
//! (`crate::fxaa`, `crate::stereo`). The order of the
//! triangles is [`order`]'s, the uniform blocks [`uniforms`]', the kept targets [`targets`]'.

mod background;
mod lines;
mod opaque;
mod order;
mod pipeline;
mod targets;
mod transparency;
mod uniforms;

use std::collections::HashMap;
use std::ops::Range;

use glam::{Mat4, Vec3};

use crate::accumulate::Accumulation;
use crate::fxaa::Fxaa;
use crate::offscreen::{OffscreenTarget, Part};
use crate::options::{AntiAliasing, RenderOptions, ShadingMode, StereoMode};
use crate::overlay::OverlayPass;
use crate::stereo::{Compositor, EyeTargets};
use crate::{GpuContext, GpuMesh, RenderError};

pub use vena_camera::FrameCamera;

/// What a pass over every pixel of a target costs (clearing and storing an eye's picture,
/// composing the eyes, FXAA, resolving MSAA), in triangles per pixel and sample it covers: on
/// lavapipe at 1280×760 such a pass takes about as long as drawing 1 triangle per 40 pixels of a
/// vessel model. The default of [`PartBudget::triangles`]; a caller that measures both costs
/// gives its own.
pub const PASS_TRIANGLES_PER_PIXEL: f64 = 1.0 / 40.0;

/// How much one part of a picture drawn in parts may draw ([`Renderer::draw_stereo_part`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartBudget {
    /// Triangles (wireframe lines count as triangles), passes counted.
    pub triangles: u64,
    /// What a pass over one pixel (and sample) counts as, in triangles: passes over the whole
    /// picture are what a stereo picture of a small model costs, and huge triangles cost far more
    /// than small ones, so the caller weighs the two as it measures them.
    pub pass_triangles_per_pixel: f64,
}

impl PartBudget {
    /// The whole picture in one part.
    pub const WHOLE: PartBudget = PartBudget { triangles: u64::MAX, pass_triangles_per_pixel: 0.0 };

    /// `triangles` a part, each pass weighed as [`PASS_TRIANGLES_PER_PIXEL`].
    pub fn triangles(triangles: u64) -> PartBudget {
        PartBudget { triangles, pass_triangles_per_pixel: PASS_TRIANGLES_PER_PIXEL }
    }

    fn parted(&self) -> bool {
        self.triangles != u64::MAX
    }

    /// The triangles a pass over `pixels` counts as.
    pub fn pass(&self, pixels: u64) -> u64 {
        (pixels as f64 * self.pass_triangles_per_pixel) as u64
    }
}

/// What one part drew.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PartDrawn {
    /// Triangles and wireframe lines.
    pub triangles: u64,
    /// Pixels (times samples) of the passes over whole targets.
    pub pass_pixels: u64,
}

impl PartDrawn {
    /// Its size against a [`PartBudget`].
    pub fn cost(&self, budget: &PartBudget) -> u64 {
        self.triangles + budget.pass(self.pass_pixels)
    }
}

fn pixels(size: [u32; 2], samples: u32) -> u64 {
    u64::from(size[0]) * u64::from(size[1]) * u64::from(samples)
}

/// The largest error a level of detail may show at rest, in pixels: below what the eye can tell
/// apart (the default of [`RenderOptions::lod_pixels`]).
pub const LOD_PIXELS: f32 = 0.5;

/// Every pass's pipelines for one sample count.
struct Pipelines {
    surface: opaque::Surface,
    lines: wgpu::RenderPipeline,
    background: wgpu::RenderPipeline,
    transparency: transparency::Transparency,
}

impl Pipelines {
    fn new(ctx: &GpuContext, shaders: &Shaders, layout: &wgpu::PipelineLayout, samples: u32) -> Pipelines {
        let device = &ctx.device;
        Pipelines {
            surface: opaque::Surface::new(device, layout, &shaders.mesh, samples),
            lines: lines::pipeline(device, layout, &shaders.mesh, samples),
            background: background::pipeline(device, layout, &shaders.background, samples),
            transparency: transparency::Transparency::new(device, layout, &shaders.mesh, samples),
        }
    }
}

struct Shaders {
    mesh: wgpu::ShaderModule,
    background: wgpu::ShaderModule,
}

/// What one part of one eye's picture draws.
struct Draw<'a> {
    target: &'a OffscreenTarget,
    mesh: &'a GpuMesh,
    level: usize,
    model: Mat4,
    camera: &'a FrameCamera,
    options: &'a RenderOptions,
    /// The triangles and wireframe lines this part draws, counted over the whole picture.
    triangles: Range<u32>,
    lines: Range<u32>,
    part: Part,
}

pub struct Renderer {
    shaders: Shaders,
    layout: wgpu::PipelineLayout,
    blocks: uniforms::Blocks,
    pipelines: HashMap<u32, Pipelines>,
    compositor: Option<Compositor>,
    fxaa: Option<Fxaa>,
    overlay: Option<OverlayPass>,
    /// The last mean drawn at once, kept for the next picture of its size.
    accumulation: Option<Accumulation>,
    targets: targets::TargetCache,
}

impl Renderer {
    pub fn new(ctx: &GpuContext) -> Renderer {
        let device = &ctx.device;
        let shaders = Shaders {
            mesh: crate::shaders::module(device, "mesh.wgsl", crate::shaders::mesh()),
            background: crate::shaders::module(device, "background.wgsl", crate::shaders::background()),
        };
        let blocks = uniforms::Blocks::new(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh pipeline layout"),
            bind_group_layouts: &[Some(&blocks.layout)],
            immediate_size: 0,
        });
        Renderer {
            shaders,
            layout,
            blocks,
            pipelines: HashMap::new(),
            compositor: None,
            fxaa: None,
            overlay: None,
            accumulation: None,
            targets: targets::TargetCache::default(),
        }
    }

    /// Makes the pipelines for `samples` ahead of the first draw (compiling shaders takes a while
    /// on software adapters, and can overlap with loading the model).
    pub fn prepare(&mut self, ctx: &GpuContext, samples: u32) {
        self.pipelines(ctx, samples);
    }

    /// Makes the pipelines for `samples` (with FXAA after them when `samples` is 1) and draws a
    /// picture of `size` with each, so that a rasteriser that compiles its shaders at the first
    /// draw and sets up its first targets of a size slowly (llvmpipe does both) has done so: call
    /// it in a worker, with the size the view will most likely have, and the first frames that
    /// show a model do not wait for that.
    pub fn warm_up(&mut self, ctx: &GpuContext, samples: u32, size: [u32; 2]) -> Result<(), RenderError> {
        let sphere = vena_mesh::samples::icosphere(0);
        let mut mesh = GpuMesh::upload(ctx, &sphere)?;
        mesh.prepare_wireframe(ctx, &sphere)?;
        let target = OffscreenTarget::new(ctx, size, samples)?;
        let aa = if samples > 1 { AntiAliasing::Msaa } else { AntiAliasing::Fxaa };
        let camera = FrameCamera {
            view: Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0)),
            projection: vena_camera::Projection::Perspective { fov_y: 1.0 }.matrix(1.0, 0.1, 10.0),
            orthographic: false,
        };
        for closed in [false, true] {
            mesh.closed = closed;
            for shading in [ShadingMode::Gouraud, ShadingMode::BlinnPhong] {
                let options = RenderOptions {
                    size: target.size,
                    aa,
                    msaa: samples,
                    shading,
                    wireframe: true,
                    ..Default::default()
                };
                self.draw(ctx, &target, &mesh, Mat4::IDENTITY, &camera, &options)?;
            }
        }
        ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(())
    }

    fn pipelines(&mut self, ctx: &GpuContext, samples: u32) -> &Pipelines {
        let (shaders, layout) = (&self.shaders, &self.layout);
        self.pipelines.entry(samples).or_insert_with(|| Pipelines::new(ctx, shaders, layout, samples))
    }

    /// Draws `mesh` (placed by `model`) into `target` and submits the work. A requested
    /// wireframe whose edges were not prepared is an error, not a picture without it.
    pub fn draw(
        &mut self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        mesh: &GpuMesh,
        model: Mat4,
        camera: &FrameCamera,
        options: &RenderOptions,
    ) -> Result<(), RenderError> {
        let mut mono = options.clone();
        mono.stereo.mode = StereoMode::Mono;
        mono.stereo.swap_eyes = false;
        self.draw_stereo(ctx, target, mesh, model, &[*camera, *camera], &mono)
    }

    /// Draws one part of one eye's picture (`draw`) in its passes and submits them.
    fn draw_part(&mut self, ctx: &GpuContext, draw: &Draw<'_>) {
        let (mesh, options) = (draw.mesh, draw.options);
        let base = uniforms::uniforms(mesh, draw.model, draw.camera, options);
        let (blocks, order) =
            order::draw_order(base, mesh.group_runs(draw.level), mesh.triangles_at(draw.level), options);
        // Fixed for the whole picture, so that every part sets its targets up alike.
        let transparent = order.iter().any(|r| r.kind == order::Kind::Transparent);
        let pieces = order::pieces_of(&order, &draw.triangles);
        self.blocks.write(ctx, &blocks);
        if let Some(c) = options.colour_by {
            self.blocks.load_colour_map(ctx, c.map);
        }
        let bind_group = self.blocks.bind_group().clone();
        let stride = self.blocks.stride();
        let (target, part) = (draw.target, draw.part);
        self.pipelines(ctx, target.samples);
        let pipelines = &self.pipelines[&target.samples];
        let oit = transparent.then(|| self.targets.oit(ctx, target.size, target.samples, &pipelines.transparency));
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        // With transparent surfaces to come, the opaque pass keeps its samples and depth for them.
        let opaque_part = if transparent { Part { first: part.first, last: false } } else { part };
        opaque::encode(&mut encoder, draw, pipelines, &pieces, &bind_group, stride, opaque_part);
        if let Some(oit) = &oit {
            transparency::encode(&mut encoder, draw, pipelines, oit, &pieces, &bind_group, stride);
            if part.last {
                transparency::compose(&mut encoder, target, pipelines, oit);
            }
        }
        ctx.queue.submit([encoder.finish()]);
    }

    /// Draws the picture of `options.stereo.mode` into `target`: `eyes` are the left and right
    /// eye's cameras (vena-camera's stereo rig makes them; mono draws the first). The compositing
    /// modes draw each eye into its own target and compose them into `target`'s finished picture.
    /// With [`AntiAliasing::Accumulate`], the picture is the mean of its jittered pictures.
    pub fn draw_stereo(
        &mut self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        mesh: &GpuMesh,
        model: Mat4,
        eyes: &[FrameCamera; 2],
        options: &RenderOptions,
    ) -> Result<(), RenderError> {
        if options.anti_aliasing(ctx.is_software()) == AntiAliasing::Accumulate {
            return self.draw_accumulated(ctx, target, mesh, model, eyes, options);
        }
        let mut progress = DrawProgress::default();
        self.draw_stereo_part(ctx, target, mesh, model, eyes, options, &mut progress, PartBudget::WHOLE)?;
        Ok(())
    }

    /// Draws about `budget` more triangles (wireframe lines count as triangles, and passes over
    /// whole targets as the budget weighs them) of the picture that
    /// [`Self::draw_stereo`] draws at once, going on from `progress`, and submits them; the
    /// picture is finished when [`DrawProgress::is_done`]. Each part waits for no earlier one, so
    /// that a large model can be drawn over several frames without any one of them waiting long
    /// on a software rasteriser. The same target, mesh, cameras and options must come with each
    /// part (start a new `DrawProgress` when they change). Returns what it drew.
    #[allow(clippy::too_many_arguments)]
    pub fn draw_stereo_part(
        &mut self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        mesh: &GpuMesh,
        model: Mat4,
        eyes: &[FrameCamera; 2],
        options: &RenderOptions,
        progress: &mut DrawProgress,
        part_budget: PartBudget,
    ) -> Result<PartDrawn, RenderError> {
        let lines = wireframe_edges(mesh, options)?.map_or(0, |(_, n)| n);
        let stereo = options.stereo;
        let (drawn_eyes, count) = drawn_eyes(options, eyes);
        let cameras = &drawn_eyes[..count];
        let composed = cameras.len() == 2;
        let software = ctx.is_software();
        // One level for the whole picture (every part and both eyes).
        let level = *progress.level.get_or_insert_with(|| picture_level(mesh, model, eyes, options, target.size));
        let triangles = mesh.triangles_at(level);
        let fxaa = options.fxaa(software);
        let eye_size = if composed { stereo.eye_size(target.size) } else { target.size };
        if fxaa && progress.scratch.is_none() {
            progress.scratch = Some(self.targets.take_scratch(ctx, eye_size)?);
        }
        if composed && progress.eye_targets.is_none() {
            progress.eye_targets = Some(self.targets.take_eyes(ctx, eye_size, options.sample_count(software))?);
        }
        let budget = part_budget.triangles;
        let mut left = budget.max(1);
        let mut drawn = 0;
        let mut pass_pixels = 0;
        let mut triangles_drawn = 0;
        let parted = part_budget.parted();
        while progress.eye < cameras.len() && left > 0 {
            let camera = &jittered(cameras[progress.eye], options.jitter, eye_size);
            let eye_target = match &progress.eye_targets {
                Some(t) if progress.eye == 0 => &t.left,
                Some(t) => &t.right,
                None => target,
            };
            let first_pass = progress.triangles == 0 && progress.lines == 0;
            if first_pass && parted {
                // Clearing and storing the eye's picture: in the next part if this one is full.
                let px = pixels(eye_size, eye_target.samples);
                let cost = part_budget.pass(px);
                if drawn > 0 && cost > left {
                    break;
                }
                left = left.saturating_sub(cost).max(1);
                drawn += cost;
                pass_pixels += px;
            }
            let t = (u64::from(triangles - progress.triangles).min(left)) as u32;
            left -= u64::from(t);
            let l = if progress.triangles + t == triangles {
                (u64::from(lines - progress.lines).min(left)) as u32
            } else {
                0
            };
            left -= u64::from(l);
            let (tr, lr) = (progress.triangles..progress.triangles + t, progress.lines..progress.lines + l);
            let mut last = tr.end == triangles && lr.end == lines;
            // Resolving MSAA, and FXAA, cost as much as a part: in parts, each is a part of its own,
            // unless this part drew less than half its budget.
            let parts = budget != u64::MAX && (eye_target.samples > 1 || fxaa);
            let finish_pixels = pixels(eye_size, eye_target.samples);
            let finish = part_budget.pass(finish_pixels);
            if parts
                && last
                && t + l > 0
                && (2 * u64::from(t + l) > budget || drawn + u64::from(t + l) + finish > budget)
            {
                last = false;
                left = 0;
            }
            if parts && last {
                drawn += finish;
                pass_pixels += finish_pixels;
                left = left.saturating_sub(finish);
            }
            let drawn_into = progress.scratch.as_ref().unwrap_or(eye_target);
            let part = Part { first: first_pass, last };
            let draw = Draw { target: drawn_into, mesh, level, model, camera, options, triangles: tr, lines: lr, part };
            self.draw_part(ctx, &draw);
            if last && let Some(scratch) = &progress.scratch {
                self.fxaa.get_or_insert_with(|| Fxaa::new(ctx)).apply(ctx, scratch, eye_target);
            }
            if last && !options.overlay.is_empty() {
                let pass = self.overlay.get_or_insert_with(|| OverlayPass::new(ctx));
                pass.draw(ctx, eye_target, &options.overlay, model, camera);
            }
            drawn += u64::from(t + l);
            triangles_drawn += u64::from(t + l);
            progress.triangles += t;
            progress.lines += l;
            if last {
                progress.eye += 1;
                progress.triangles = 0;
                progress.lines = 0;
                if parts && t + l == 0 {
                    left = 0;
                }
            }
        }
        // Composing the eyes: in the next part if this one is full.
        let compose_pixels = pixels(target.size, 1);
        let compose = part_budget.pass(compose_pixels);
        if progress.eye == cameras.len()
            && !progress.done
            && (!parted || drawn == 0 || drawn + compose <= budget)
            && let Some(eye_targets) = progress.eye_targets.take()
        {
            if parted {
                pass_pixels += compose_pixels;
            }
            let compositor = self.compositor.get_or_insert_with(|| Compositor::new(ctx));
            compositor.compose(ctx, &eye_targets.left, &eye_targets.right, target, &stereo);
            self.targets.put_eyes(eye_targets);
        }
        progress.done = progress.eye == cameras.len() && progress.eye_targets.is_none();
        if progress.done
            && let Some(scratch) = progress.scratch.take()
        {
            self.targets.put_scratch(scratch);
        }
        Ok(PartDrawn { triangles: triangles_drawn, pass_pixels })
    }

    /// Renders the stereo picture of `options.stereo` into a new target and reads it back.
    pub fn render_stereo_image(
        &mut self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        model: Mat4,
        eyes: &[FrameCamera; 2],
        options: &RenderOptions,
    ) -> Result<image::RgbaImage, RenderError> {
        // A composed picture is only ever written single-sampled.
        let samples = if options.stereo.mode.composites() { 1 } else { options.sample_count(ctx.is_software()) };
        let target = OffscreenTarget::new(ctx, options.size, samples)?;
        self.draw_stereo(ctx, &target, mesh, model, eyes, options)?;
        target.read(ctx)
    }

    /// Draws the mean of [`crate::accumulate::SAMPLES`] jittered pictures into `target`
    /// (single-sampled): what a view at rest converges to, in one call.
    fn draw_accumulated(
        &mut self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        mesh: &GpuMesh,
        model: Mat4,
        eyes: &[FrameCamera; 2],
        options: &RenderOptions,
    ) -> Result<(), RenderError> {
        let mut accumulation = match self.accumulation.take() {
            Some(a) if a.size() == target.size => a,
            _ => Accumulation::new(ctx, target.size)?,
        };
        accumulation.restart();
        while !accumulation.is_done() {
            let jittered = RenderOptions { jitter: accumulation.next_jitter(), ..options.clone() };
            let mut progress = DrawProgress::default();
            self.draw_stereo_part(
                ctx,
                &accumulation.picture,
                mesh,
                model,
                eyes,
                &jittered,
                &mut progress,
                PartBudget::WHOLE,
            )?;
            accumulation.add(ctx, target);
        }
        self.accumulation = Some(accumulation);
        Ok(())
    }

    /// Renders one picture into a new target of `options.size` and reads it back.
    pub fn render_image(
        &mut self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        model: Mat4,
        camera: &FrameCamera,
        options: &RenderOptions,
    ) -> Result<image::RgbaImage, RenderError> {
        let mut mono = options.clone();
        mono.stereo.mode = StereoMode::Mono;
        mono.stereo.swap_eyes = false;
        self.render_stereo_image(ctx, mesh, model, &[*camera, *camera], &mono)
    }
}

/// `camera` with its picture moved by `jitter` pixels of a picture of `size` (the overlay with
/// it, so that lines are smoothed alike).
fn jittered(camera: &FrameCamera, jitter: [f32; 2], size: [u32; 2]) -> FrameCamera {
    if jitter == [0.0, 0.0] {
        return *camera;
    }
    // In clip space, before the divide by w: x and y move by 2 / size per pixel (y up).
    let shift = Vec3::new(2.0 * jitter[0] / size[0].max(1) as f32, -2.0 * jitter[1] / size[1].max(1) as f32, 0.0);
    FrameCamera { projection: Mat4::from_translation(shift) * camera.projection, ..*camera }
}

/// The eyes a picture of `options` draws, in order, and how many (one unless it composes two).
fn drawn_eyes<'a>(options: &RenderOptions, eyes: &'a [FrameCamera; 2]) -> ([&'a FrameCamera; 2], usize) {
    let (first, second) = if options.stereo.swap_eyes { (&eyes[1], &eyes[0]) } else { (&eyes[0], &eyes[1]) };
    match options.stereo.mode {
        StereoMode::Mono | StereoMode::Left => ([first, first], 1),
        StereoMode::Right => ([second, second], 1),
        _ => ([first, second], 2),
    }
}

/// The level of detail (0: the model itself) a picture of `mesh` with `options` into a target of
/// `size` is drawn at: the finest any of its eyes needs for at most `options.lod_pixels` of error,
/// and the model itself under the wireframe. The renderer's one choice, for callers that plan or
/// report by it.
pub fn picture_level(
    mesh: &GpuMesh,
    model: Mat4,
    eyes: &[FrameCamera; 2],
    options: &RenderOptions,
    size: [u32; 2],
) -> usize {
    if !options.lod || options.wireframe {
        return 0;
    }
    let (cameras, count) = drawn_eyes(options, eyes);
    let height = if count == 2 { options.stereo.eye_size(size)[1] } else { size[1] };
    cameras[..count].iter().map(|c| mesh.level_for(model, c, height, options.lod_pixels)).min().unwrap_or(0)
}

/// How far a picture drawn in parts has got (see [`Renderer::draw_stereo_part`]).
#[derive(Default)]
pub struct DrawProgress {
    /// The eye being drawn (0, then 1 for the compositing stereo modes).
    eye: usize,
    triangles: u32,
    lines: u32,
    /// The eyes' own targets, held while a composed picture is drawn.
    eye_targets: Option<EyeTargets>,
    /// Where each eye is drawn before FXAA writes it into its own target.
    scratch: Option<OffscreenTarget>,
    /// The level of detail the picture is drawn at, chosen at its first part (0: in full).
    level: Option<usize>,
    done: bool,
}

impl DrawProgress {
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The level of detail the picture is drawn at (0: the model itself), once its first part is.
    pub fn level(&self) -> Option<usize> {
        self.level
    }
}

/// The wireframe's pieces and line count when `options` asks for them; an error when they were
/// not prepared.
fn wireframe_edges<'a>(
    mesh: &'a GpuMesh,
    options: &RenderOptions,
) -> Result<Option<(&'a [crate::gpu_mesh::Piece], u32)>, RenderError> {
    match (options.wireframe, mesh.edges()) {
        (false, _) => Ok(None),
        (true, Some(edges)) => Ok(Some(edges)),
        (true, None) => Err(RenderError::WireframeNotPrepared),
    }
}

//! The mesh renderer: long-lived pipelines (made once per sample count), and per-frame draws that
//! only write uniform blocks (one per group style), bind and draw: an opaque pass, and with
//! transparent groups a transparent pass into two more targets and their composition.

use std::collections::HashMap;
use std::ops::Range;

use glam::{Mat3, Mat4, Vec3};

use crate::fxaa::Fxaa;
use crate::gpu_types::Uniforms;
use crate::offscreen::{COLOR_FORMAT, DEPTH_FORMAT, OffscreenTarget, Part};
use crate::options::{AntiAliasing, Background, LightKind, RenderOptions, ShadingMode, Srgb, StereoMode};
use crate::stereo::{Compositor, EyeTargets};
use crate::{GpuContext, GpuMesh, RenderError};

pub use vena_camera::FrameCamera;

/// The largest error a level of detail may show at rest, in pixels: below what the eye can tell
/// apart (the default of [`RenderOptions::lod_pixels`]).
pub const LOD_PIXELS: f32 = 0.5;

/// The transparent surfaces' sums (weighted colour and coverage) and their product (the light
/// they let through): see mesh.wgsl's `fs_transparent`.
const ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const REVEAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

struct Pipelines {
    /// Transparent surfaces into the two transparency targets, and their composition.
    transparent: wgpu::RenderPipeline,
    compose: wgpu::RenderPipeline,
    compose_layout: wgpu::BindGroupLayout,
    fragment_lit: wgpu::RenderPipeline,
    vertex_lit: wgpu::RenderPipeline,
    /// The same with back faces culled, for closed outward surfaces whose inside cannot be seen.
    fragment_lit_culled: wgpu::RenderPipeline,
    vertex_lit_culled: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    background: wgpu::RenderPipeline,
}

pub struct Renderer {
    mesh_shader: wgpu::ShaderModule,
    background_shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    bind_layout: wgpu::BindGroupLayout,
    colormap_view: wgpu::TextureView,
    /// `slots` uniform blocks, `stride` bytes apart: one per draw of a pass.
    uniforms: wgpu::Buffer,
    stride: u64,
    slots: u64,
    bind_group: wgpu::BindGroup,
    pipelines: HashMap<u32, Pipelines>,
    colormap: wgpu::Texture,
    /// Which map the colour-map texture holds.
    colormap_loaded: Option<crate::ColorMap>,
    compositor: Option<Compositor>,
    /// The eyes' targets of the last sizes drawn (the viewer alternates two: moving and at rest).
    eyes: Vec<EyeTargets>,
    fxaa: Option<Fxaa>,
    /// Pictures drawn before FXAA, of the last sizes drawn.
    scratch: Vec<OffscreenTarget>,
    /// Transparency targets of the last sizes drawn.
    oit: Vec<OitTargets>,
}

#[derive(Clone)]
struct OitTargets {
    size: [u32; 2],
    samples: u32,
    accum: wgpu::TextureView,
    reveal: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Opaque,
    Transparent,
    Hidden,
}

/// A run of the triangles drawn with one uniform block (`slot`).
#[derive(Debug, Clone)]
struct Run {
    triangles: Range<u32>,
    slot: u32,
    kind: Kind,
}

/// Part of a run that one part of a picture draws.
struct Piece {
    triangles: Range<u32>,
    slot: u32,
    transparent: bool,
}

impl Renderer {
    pub fn new(ctx: &GpuContext) -> Renderer {
        let device = &ctx.device;
        let mesh_shader = crate::shaders::module(device, "mesh.wgsl", crate::shaders::mesh());
        let background_shader = crate::shaders::module(device, "background.wgsl", crate::shaders::background());
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("uniforms layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        // One block per draw of a pass: each group may have its own colour.
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh pipeline layout"),
            bind_group_layouts: &[Some(&bind_layout)],
            immediate_size: 0,
        });
        let stride = (size_of::<Uniforms>() as u64)
            .next_multiple_of(u64::from(device.limits().min_uniform_buffer_offset_alignment.max(1)));
        let slots = 1;
        let uniforms = uniform_buffer(device, stride * slots);
        // The colour map, looked up texel by texel (the values are interpolated, not the colours).
        let colormap = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("colour map"),
            size: wgpu::Extent3d { width: crate::COLORMAP_TEXELS as u32, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let colormap_view = colormap.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = uniforms_bind_group(device, &bind_layout, &uniforms, &colormap_view);
        Renderer {
            mesh_shader,
            background_shader,
            layout,
            bind_layout,
            colormap_view,
            uniforms,
            stride,
            slots,
            bind_group,
            pipelines: HashMap::new(),
            colormap,
            colormap_loaded: None,
            compositor: None,
            eyes: Vec::new(),
            fxaa: None,
            scratch: Vec::new(),
            oit: Vec::new(),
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
        let (mesh_shader, background_shader, layout) = (&self.mesh_shader, &self.background_shader, &self.layout);
        self.pipelines
            .entry(samples)
            .or_insert_with(|| make_pipelines(ctx, mesh_shader, background_shader, layout, samples))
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

    /// Writes `blocks` into the uniform slots, growing the buffer when they do not fit.
    fn write_uniforms(&mut self, ctx: &GpuContext, blocks: &[Uniforms]) {
        let n = blocks.len() as u64;
        if n > self.slots {
            self.slots = n.next_power_of_two();
            self.uniforms = uniform_buffer(&ctx.device, self.stride * self.slots);
            self.bind_group = uniforms_bind_group(&ctx.device, &self.bind_layout, &self.uniforms, &self.colormap_view);
        }
        let mut bytes = vec![0u8; (self.stride * n) as usize];
        for (k, b) in blocks.iter().enumerate() {
            let at = k * self.stride as usize;
            bytes[at..at + size_of::<Uniforms>()].copy_from_slice(bytemuck::bytes_of(b));
        }
        ctx.queue.write_buffer(&self.uniforms, 0, &bytes);
    }

    /// A single-sample target of `size` to draw a picture into before FXAA.
    fn take_scratch(&mut self, ctx: &GpuContext, size: [u32; 2]) -> Result<OffscreenTarget, RenderError> {
        match self.scratch.iter().position(|t| t.size == size) {
            Some(i) => Ok(self.scratch.swap_remove(i)),
            None => OffscreenTarget::new(ctx, size, 1),
        }
    }

    /// Draws triangles `triangles` and wireframe lines `lines` of `mesh` in one pass and submits it.
    #[allow(clippy::too_many_arguments)]
    fn draw_range(
        &mut self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        mesh: &GpuMesh,
        level: usize,
        model: Mat4,
        camera: &FrameCamera,
        options: &RenderOptions,
        triangles: Range<u32>,
        lines: Range<u32>,
        part: Part,
    ) {
        let base = uniforms(mesh, model, camera, options);
        let (blocks, order) = draw_order(base, mesh.group_runs(level), mesh.triangles_at(level), options);
        // Fixed for the whole picture, so that every part sets its targets up alike.
        let transparent = order.iter().any(|r| r.kind == Kind::Transparent);
        let pieces = pieces_of(&order, &triangles);
        self.write_uniforms(ctx, &blocks);
        if let Some(c) = options.color_by
            && self.colormap_loaded != Some(c.map)
        {
            let table = c.map.table();
            ctx.queue.write_texture(
                self.colormap.as_image_copy(),
                bytemuck::cast_slice(&table),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * table.len() as u32),
                    rows_per_image: None,
                },
                wgpu::Extent3d { width: table.len() as u32, height: 1, depth_or_array_layers: 1 },
            );
            self.colormap_loaded = Some(c.map);
        }
        let per_vertex = matches!(options.shading, ShadingMode::Gouraud | ShadingMode::DiffuseVertex);
        let bind_group = self.bind_group.clone();
        let stride = self.stride as u32;
        let oit = if transparent { Some(self.oit_targets(ctx, target.size, target.samples)) } else { None };
        let pipelines = self.pipelines(ctx, target.samples);
        // With transparent surfaces to come, the opaque pass keeps its samples and depth for them.
        let opaque_part = if transparent { Part { first: part.first, last: false } } else { part };
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("mesh pass"),
                color_attachments: &[Some(target.color_attachment_part(wgpu::Color::BLACK, opaque_part))],
                depth_stencil_attachment: Some(target.depth_attachment_part(opaque_part)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &bind_group, &[0]);
            if part.first {
                pass.set_pipeline(&pipelines.background);
                pass.draw(0..3, 0..1);
            }
            // A cut model shows its inside: nothing is culled.
            let pipeline = match (per_vertex, mesh.closed && options.clip.is_none()) {
                (true, false) => &pipelines.vertex_lit,
                (false, false) => &pipelines.fragment_lit,
                (true, true) => &pipelines.vertex_lit_culled,
                (false, true) => &pipelines.fragment_lit_culled,
            };
            pass.set_pipeline(pipeline);
            draw_pieces(&mut pass, mesh, level, pieces.iter().filter(|p| !p.transparent), &bind_group, stride);
            if let (false, Some((edges, _))) = (lines.is_empty(), mesh.edges()) {
                pass.set_bind_group(0, &bind_group, &[0]);
                pass.set_pipeline(&pipelines.lines);
                for piece in edges {
                    let Some(r) = overlap(&lines, &piece.lines) else { continue };
                    pass.set_vertex_buffer(0, mesh.chunks()[piece.chunk].positions.slice(..));
                    pass.set_index_buffer(piece.buffer.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(r.start * 2..r.end * 2, 0, 0..1);
                }
            }
        }
        // The transparency targets are cleared by a picture's first part and added to by parts
        // with transparent triangles; other parts leave them be.
        if let Some(oit) = oit.as_ref().filter(|_| part.first || pieces.iter().any(|p| p.transparent)) {
            let load = |clear: f64| {
                if part.first {
                    wgpu::LoadOp::Clear(wgpu::Color { r: clear, g: clear, b: clear, a: clear })
                } else {
                    wgpu::LoadOp::Load
                }
            };
            let attachment = |view, clear| wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: load(clear), store: wgpu::StoreOp::Store },
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("transparent pass"),
                color_attachments: &[Some(attachment(&oit.accum, 0.0)), Some(attachment(&oit.reveal, 1.0))],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &target.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: if part.last { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &bind_group, &[0]);
            pass.set_pipeline(&pipelines.transparent);
            draw_pieces(&mut pass, mesh, level, pieces.iter().filter(|p| p.transparent), &bind_group, stride);
        }
        if let (Some(oit), true) = (&oit, part.last) {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("transparency compositor"),
                color_attachments: &[Some(
                    target.color_attachment_part(wgpu::Color::BLACK, Part { first: false, last: true }),
                )],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &oit.bind_group, &[]);
            pass.set_pipeline(&pipelines.compose);
            pass.draw(0..3, 0..1);
        }
        ctx.queue.submit([encoder.finish()]);
    }

    /// The transparency targets for pictures of `size` and `samples` (the last two kept).
    fn oit_targets(&mut self, ctx: &GpuContext, size: [u32; 2], samples: u32) -> OitTargets {
        if let Some(t) = self.oit.iter().find(|t| t.size == size && t.samples == samples) {
            return t.clone();
        }
        let layout = self.pipelines(ctx, samples).compose_layout.clone();
        let texture = |label, format| {
            ctx.device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let accum = texture("transparency: weighted colours", ACCUM_FORMAT);
        let reveal = texture("transparency: light let through", REVEAL_FORMAT);
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("transparency compositor"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&accum) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&reveal) },
            ],
        });
        let t = OitTargets { size, samples, accum, reveal, bind_group };
        if self.oit.len() >= 2 {
            self.oit.remove(0);
        }
        self.oit.push(t.clone());
        t
    }

    /// Draws the picture of `options.stereo.mode` into `target`: `eyes` are the left and right
    /// eye's cameras (vena-camera's stereo rig makes them; mono draws the first). The compositing
    /// modes draw each eye into its own target and compose them into `target`'s finished picture.
    pub fn draw_stereo(
        &mut self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        mesh: &GpuMesh,
        model: Mat4,
        eyes: &[FrameCamera; 2],
        options: &RenderOptions,
    ) -> Result<(), RenderError> {
        let mut progress = DrawProgress::default();
        self.draw_stereo_part(ctx, target, mesh, model, eyes, options, &mut progress, u64::MAX)?;
        Ok(())
    }

    /// Draws about `budget` more triangles (wireframe lines count as triangles) of the picture
    /// that [`Self::draw_stereo`] draws at once, going on from `progress`, and submits them; the
    /// picture is finished when [`DrawProgress::is_done`]. Each part waits for no earlier one, so
    /// that a large model can be drawn over several frames without any one of them waiting long
    /// on a software rasteriser. The same target, mesh, cameras and options must come with each
    /// part (start a new `DrawProgress` when they change). Returns the triangles drawn.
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
        budget: u64,
    ) -> Result<u64, RenderError> {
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
            progress.scratch = Some(self.take_scratch(ctx, eye_size)?);
        }
        if composed && progress.eye_targets.is_none() {
            let size = eye_size;
            let samples = options.sample_count(software);
            progress.eye_targets = Some(match self.eyes.iter().position(|e| e.fits(size, samples)) {
                Some(i) => self.eyes.swap_remove(i),
                None => EyeTargets::new(ctx, size, samples)?,
            });
        }
        let mut left = budget.max(1);
        let mut drawn = 0;
        while progress.eye < cameras.len() && left > 0 {
            let camera = cameras[progress.eye];
            let eye_target = match &progress.eye_targets {
                Some(t) if progress.eye == 0 => &t.left,
                Some(t) => &t.right,
                None => target,
            };
            let first_pass = progress.triangles == 0 && progress.lines == 0;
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
            if parts && last && t + l > 0 && 2 * u64::from(t + l) > budget {
                last = false;
                left = 0;
            }
            let drawn_into = progress.scratch.as_ref().unwrap_or(eye_target);
            let part = Part { first: first_pass, last };
            self.draw_range(ctx, drawn_into, mesh, level, model, camera, options, tr, lr, part);
            if last && let Some(scratch) = &progress.scratch {
                self.fxaa.get_or_insert_with(|| Fxaa::new(ctx)).apply(ctx, scratch, eye_target);
            }
            drawn += u64::from(t + l);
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
        if progress.eye == cameras.len()
            && !progress.done
            && let Some(eye_targets) = progress.eye_targets.take()
        {
            let compositor = self.compositor.get_or_insert_with(|| Compositor::new(ctx));
            compositor.compose(ctx, &eye_targets.left, &eye_targets.right, target, &stereo);
            if self.eyes.len() >= 2 {
                self.eyes.remove(0);
            }
            self.eyes.push(eye_targets);
        }
        progress.done = progress.eye == cameras.len();
        if progress.done
            && let Some(scratch) = progress.scratch.take()
        {
            if self.scratch.len() >= 2 {
                self.scratch.remove(0);
            }
            self.scratch.push(scratch);
        }
        Ok(drawn)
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

    /// Renders one picture into a new target of `options.size` and reads it back.
    pub fn render_image(
        &mut self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        model: Mat4,
        camera: &FrameCamera,
        options: &RenderOptions,
    ) -> Result<image::RgbaImage, RenderError> {
        let target = OffscreenTarget::new(ctx, options.size, options.sample_count(ctx.is_software()))?;
        self.draw(ctx, &target, mesh, model, camera, options)?;
        target.read(ctx)
    }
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

/// The part of `wanted` (of the whole mesh's triangles or lines) that lies in `held` (a chunk's
/// or piece's), counted from the start of `held`.
fn overlap(wanted: &Range<u32>, held: &Range<u32>) -> Option<Range<u32>> {
    let (start, end) = (wanted.start.max(held.start), wanted.end.min(held.end));
    (start < end).then(|| start - held.start..end - held.start)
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

/// The uniform blocks and the runs of triangles of a picture, in the order its parts draw them:
/// the opaque groups, then the transparent ones (which must come after every opaque surface that
/// may hide them), then the hidden ones, which are never drawn. Without group styles, the whole
/// model is one run.
fn draw_order(base: Uniforms, runs: &[Range<u32>], total: u32, options: &RenderOptions) -> (Vec<Uniforms>, Vec<Run>) {
    let mut blocks = vec![base];
    let styled = !options.groups.is_empty() && !runs.is_empty();
    let whole = 0..total;
    let runs = if styled { runs } else { std::slice::from_ref(&whole) };
    let mut order: Vec<Run> = runs
        .iter()
        .enumerate()
        .map(|(k, run)| {
            let style = if styled { options.groups.get(k).copied().unwrap_or_default() } else { Default::default() };
            let opacity = (style.opacity * options.opacity).clamp(0.0, 1.0);
            let kind = if !style.visible || opacity <= 0.0 {
                Kind::Hidden
            } else if opacity < 1.0 {
                Kind::Transparent
            } else {
                Kind::Opaque
            };
            let slot = if style.color.is_some() || kind == Kind::Transparent {
                let [r, g, b, _] = style.color.map_or(base.color, linear4);
                blocks.push(Uniforms { color: [r, g, b, opacity], ..base });
                blocks.len() as u32 - 1
            } else {
                0
            };
            Run { triangles: run.clone(), slot, kind }
        })
        .collect();
    order.sort_by_key(|r| r.kind);
    (blocks, order)
}

/// What of `order` the `range`th triangles of the picture (counted in that order) are.
fn pieces_of(order: &[Run], range: &Range<u32>) -> Vec<Piece> {
    let mut at = 0u32;
    let mut out = Vec::new();
    for run in order {
        let len = run.triangles.end - run.triangles.start;
        let (start, end) = (range.start.max(at), range.end.min(at + len));
        if start < end && run.kind != Kind::Hidden {
            let s = run.triangles.start + (start - at);
            let triangles = s..s + (end - start);
            out.push(Piece { triangles, slot: run.slot, transparent: run.kind == Kind::Transparent });
        }
        at += len;
    }
    out
}

/// Draws `pieces` of `mesh` at `level` with the pipeline set: each chunk's own triangles, or a
/// level of detail's over the one chunk's vertices.
fn draw_pieces<'a>(
    pass: &mut wgpu::RenderPass<'_>,
    mesh: &GpuMesh,
    level: usize,
    pieces: impl Iterator<Item = &'a Piece>,
    bind_group: &wgpu::BindGroup,
    stride: u32,
) {
    let mut bound = 0;
    for piece in pieces {
        let draws: Vec<(&crate::gpu_mesh::Chunk, &wgpu::Buffer, Range<u32>)> = match mesh.level(level) {
            Some(simpler) => vec![(&mesh.chunks()[0], &simpler.indices, piece.triangles.clone())],
            None => mesh
                .chunks()
                .iter()
                .filter_map(|c| overlap(&piece.triangles, &c.triangles).map(|r| (c, &c.indices, r)))
                .collect(),
        };
        if piece.slot != bound {
            pass.set_bind_group(0, bind_group, &[piece.slot * stride]);
            bound = piece.slot;
        }
        for (chunk, indices, r) in draws {
            pass.set_vertex_buffer(0, chunk.positions.slice(..));
            pass.set_vertex_buffer(1, chunk.normals.slice(..));
            pass.set_vertex_buffer(2, chunk.colors.slice(..));
            // Without values the colours stand in (same stride); the shader ignores them.
            pass.set_vertex_buffer(3, chunk.scalars.as_ref().unwrap_or(&chunk.colors).slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(r.start * 3..r.end * 3, 0, 0..1);
        }
    }
    if bound != 0 {
        pass.set_bind_group(0, bind_group, &[0]);
    }
}

fn uniform_buffer(device: &wgpu::Device, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("uniforms"),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn uniforms_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &wgpu::Buffer,
    colormap: &wgpu::TextureView,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("uniforms"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: uniforms,
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                }),
            },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(colormap) },
        ],
    })
}

fn linear4(c: Srgb) -> [f32; 4] {
    let [r, g, b] = c.to_linear();
    [r, g, b, 1.0]
}

fn uniforms(mesh: &GpuMesh, model: Mat4, camera: &FrameCamera, options: &RenderOptions) -> Uniforms {
    let model_view = camera.view * model;
    let normal = Mat3::from_mat4(model_view).inverse().transpose();
    let light = match options.light.kind {
        LightKind::Headlight => [0.0, 0.0, 0.0, 1.0],
        LightKind::Directional { direction } => {
            let d = Vec3::from(direction).try_normalize().unwrap_or(Vec3::Z);
            [d.x, d.y, d.z, 0.0]
        }
    };
    let (top, bottom) = match options.background {
        Background::Solid(c) => (c, c),
        Background::Gradient { top, bottom } => (top, bottom),
    };
    let m = &options.material;
    Uniforms {
        model_view: model_view.to_cols_array_2d(),
        projection: camera.projection.to_cols_array_2d(),
        normal_matrix: Mat4::from_mat3(normal).to_cols_array_2d(),
        color: linear4(m.color),
        light,
        params: [m.ambient, m.specular, m.shininess.max(1.0), options.light.intensity],
        wire_color: linear4(options.wireframe_color),
        background_top: linear4(top),
        background_bottom: linear4(bottom),
        mode: [
            options.shading.index(),
            u32::from(mesh.has_colors && m.vertex_colors),
            u32::from(camera.orthographic),
            match options.clip {
                Some(_) => 1 | if mesh.closed { 2 } else { 0 },
                None => 0,
            },
        ],
        scalar: match options.color_by {
            Some(c) if mesh.has_scalars => {
                [c.range[0], c.range[1], 1.0, f32::from(u8::from(c.map == crate::ColorMap::Categorical))]
            }
            _ => [0.0, 1.0, 0.0, 0.0],
        },
        clip: options.clip.map_or([0.0; 4], |c| c.equation()),
    }
}

fn make_pipelines(
    ctx: &GpuContext,
    mesh_shader: &wgpu::ShaderModule,
    background_shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    samples: u32,
) -> Pipelines {
    let device = &ctx.device;
    let buffers = [
        Some(wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3],
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![1 => Float32x3],
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: 4,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![2 => Unorm8x4],
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: 4,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![3 => Float32],
        }),
    ];
    let multisample = wgpu::MultisampleState { count: samples, mask: !0, alpha_to_coverage_enabled: false };
    let targets =
        [Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })];
    let depth = |write: bool, compare| {
        Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        })
    };
    let pipeline = |label,
                    module,
                    vs,
                    fs,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                    topology,
                    depth_stencil,
                    cull: bool| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology,
                // Open vessels show their inside through the cut ends: cull only closed surfaces.
                cull_mode: if cull { Some(wgpu::Face::Back) } else { None },
                front_face: wgpu::FrontFace::Ccw,
                ..Default::default()
            },
            depth_stencil,
            multisample,
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let mesh = |label, vs, fs, cull| {
        let depth = depth(true, wgpu::CompareFunction::Less);
        pipeline(label, mesh_shader, vs, fs, &buffers, wgpu::PrimitiveTopology::TriangleList, depth, cull)
    };
    // Transparent surfaces: both sides, tested against the opaque depth but not writing it, their
    // weighted colours added up and the light they let through multiplied.
    let add = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    let let_through = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::OneMinusSrc,
        operation: wgpu::BlendOperation::Add,
    };
    let transparent = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("transparent surfaces"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: mesh_shader,
            entry_point: Some("vs_fragment_lit"),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, ..Default::default() },
        depth_stencil: depth(false, wgpu::CompareFunction::Less),
        multisample,
        fragment: Some(wgpu::FragmentState {
            module: mesh_shader,
            entry_point: Some("fs_transparent"),
            compilation_options: Default::default(),
            targets: &[
                Some(wgpu::ColorTargetState {
                    format: ACCUM_FORMAT,
                    blend: Some(wgpu::BlendState { color: add, alpha: add }),
                    write_mask: wgpu::ColorWrites::ALL,
                }),
                Some(wgpu::ColorTargetState {
                    format: REVEAL_FORMAT,
                    blend: Some(wgpu::BlendState { color: let_through, alpha: let_through }),
                    write_mask: wgpu::ColorWrites::ALL,
                }),
            ],
        }),
        multiview_mask: None,
        cache: None,
    });
    let texture_entry = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: samples > 1,
        },
        count: None,
    };
    let compose_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("transparency compositor"),
        entries: &[texture_entry(0), texture_entry(1)],
    });
    let compose_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("transparency compositor"),
        bind_group_layouts: &[Some(&compose_layout)],
        immediate_size: 0,
    });
    let oit_shader = crate::shaders::module(device, "oit.wgsl", crate::shaders::oit(samples));
    let compose = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("transparency compositor"),
        layout: Some(&compose_pipeline_layout),
        vertex: wgpu::VertexState {
            module: &oit_shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample,
        fragment: Some(wgpu::FragmentState {
            module: &oit_shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    Pipelines {
        transparent,
        compose,
        compose_layout,
        fragment_lit: mesh("mesh, lit per fragment", "vs_fragment_lit", "fs_fragment_lit", false),
        vertex_lit: mesh("mesh, lit per vertex", "vs_vertex_lit", "fs_vertex_lit", false),
        fragment_lit_culled: mesh("closed mesh, lit per fragment", "vs_fragment_lit", "fs_fragment_lit", true),
        vertex_lit_culled: mesh("closed mesh, lit per vertex", "vs_vertex_lit", "fs_vertex_lit", true),
        lines: pipeline(
            "wireframe",
            mesh_shader,
            "vs_lines",
            "fs_lines",
            &buffers[..1],
            wgpu::PrimitiveTopology::LineList,
            depth(false, wgpu::CompareFunction::LessEqual),
            false,
        ),
        background: pipeline(
            "background",
            background_shader,
            "vs_main",
            "fs_main",
            &[],
            wgpu::PrimitiveTopology::TriangleList,
            depth(false, wgpu::CompareFunction::Always),
            false,
        ),
    }
}

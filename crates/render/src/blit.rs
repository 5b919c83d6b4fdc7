//! A pixel-exact copy of a rendered picture into another target (a window's swapchain, a
//! compositor's output) at a pixel offset, in any colour format.

use crate::GpuContext;

pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    origin: wgpu::Buffer,
}

impl Blit {
    /// A blit into targets of `format` (single-sampled, no depth).
    pub fn new(ctx: &GpuContext, format: wgpu::TextureFormat) -> Blit {
        let device = &ctx.device;
        let shader = crate::shaders::module(device, "blit.wgsl", crate::shaders::blit());
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit layout"),
            entries: &[texel_entry(0), uniform_entry(1, 16, wgpu::ShaderStages::FRAGMENT)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = full_screen_pipeline(device, "blit", &shader, &pipeline_layout, format);
        let origin = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blit origin"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Blit { pipeline, layout, origin }
    }

    /// Binds a source: give the view whose format matches the target's encoding (for a plain
    /// `*Unorm` target, the `Rgba8Unorm` view of an sRGB picture, so its bytes are copied as they are).
    pub fn bind(&self, ctx: &GpuContext, source: &wgpu::TextureView) -> wgpu::BindGroup {
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit source"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(source) },
                wgpu::BindGroupEntry { binding: 1, resource: self.origin.as_entire_binding() },
            ],
        })
    }

    /// Where the source's top-left texel lands in the target, in pixels, and how many target
    /// pixels each texel covers across (1: exact copy).
    pub fn set_origin(&self, queue: &wgpu::Queue, origin: [u32; 2], scale: u32) {
        let data = [origin[0] as f32, origin[1] as f32, scale.max(1) as f32, 0.0];
        queue.write_buffer(&self.origin, 0, bytemuck::cast_slice(&data));
    }

    /// Draws into a pass whose viewport covers the destination rectangle.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, source: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, source, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// A pipeline that covers its target with one triangle (`vs_main`) and writes `fs_main`'s colour
/// unblended: what the blit and the stereo compositor both are.
pub(crate) fn full_screen_pipeline(
    device: &wgpu::Device,
    label: &str,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    full_screen_pipeline_into(device, label, shader, layout, &[format])
}

/// [`full_screen_pipeline`] writing one colour to each of several targets, of `formats`.
pub(crate) fn full_screen_pipeline_into(
    device: &wgpu::Device,
    label: &str,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    formats: &[wgpu::TextureFormat],
) -> wgpu::RenderPipeline {
    let targets: Vec<Option<wgpu::ColorTargetState>> = formats
        .iter()
        .map(|&format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL }))
        .collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A texture read texel by texel (`textureLoad`) by the fragment stage, at `binding`: the blit's,
/// compositor's and accumulation's sources.
pub(crate) fn texel_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A uniform buffer of `size` bytes at `binding`, seen by `stages` (the blit's, compositor's and
/// overlay's parameters).
pub(crate) fn uniform_entry(binding: u32, size: u64, stages: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: stages,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

/// A render pass with one colour attachment, `view`, loaded as `load` says and stored, and no
/// depth: what the post-picture passes (FXAA, the overlay, the stereo compositor) draw into.
pub(crate) fn colour_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

//! The overlay pass: lines and dots (centrelines, landmarks, measurements) drawn over each eye's
//! finished picture with that eye's camera, so that in stereo they stand at their depth in both
//! eyes, through every stereo mode's composition (shaders/overlay.wgsl says how they are drawn).
//! The mono viewer paints them in 2-D instead, with their labels.

use glam::{Mat4, Vec3};

use crate::{FrameCamera, GpuContext, OffscreenTarget};

/// One line segment, or a dot (`width < 0`: a dot of `-width` pixels across at `a`).
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct OverlaySegment {
    /// Model-space ends.
    pub a: [f32; 3],
    pub b: [f32; 3],
    /// sRGB, straight alpha, 0–1.
    pub colour: [f32; 4],
    /// Pixels across.
    pub width: f32,
}

impl OverlaySegment {
    pub fn line(a: Vec3, b: Vec3, colour: [u8; 4], width: f32) -> OverlaySegment {
        OverlaySegment { a: a.to_array(), b: b.to_array(), colour: colour.map(|c| f32::from(c) / 255.0), width }
    }

    pub fn dot(at: Vec3, colour: [u8; 4], diameter: f32) -> OverlaySegment {
        OverlaySegment { width: -diameter, ..OverlaySegment::line(at, at, colour, 0.0) }
    }
}

pub(crate) struct OverlayPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl OverlayPass {
    pub fn new(ctx: &GpuContext) -> OverlayPass {
        let device = &ctx.device;
        let shader = crate::shaders::module(device, "overlay.wgsl", crate::shaders::overlay());
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay layout"),
            entries: &[crate::blit::uniform_entry(0, 80, wgpu::ShaderStages::VERTEX)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("overlay"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<OverlaySegment>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                // Bytes blended as bytes: the picture's plain `Rgba8Unorm` view.
                targets: &[Some(wgpu::ColorTargetState {
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        OverlayPass { pipeline, layout }
    }

    /// Draws `segments` (placed by `model`) over `target`'s finished picture as `camera` sees
    /// them, and submits the pass.
    pub fn draw(
        &self,
        ctx: &GpuContext,
        target: &OffscreenTarget,
        segments: &[OverlaySegment],
        model: Mat4,
        camera: &FrameCamera,
    ) {
        use wgpu::util::DeviceExt;
        if segments.is_empty() {
            return;
        }
        let device = &ctx.device;
        let clip = camera.projection * camera.view * model;
        let mut uniform = clip.to_cols_array().to_vec();
        uniform.extend([target.size[0] as f32, target.size[1] as f32, 0.0, 0.0]);
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("overlay uniforms"),
            contents: bytemuck::cast_slice(&uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let instances = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("overlay segments"),
            contents: bytemuck::cast_slice(segments),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("overlay") });
        {
            let mut pass =
                crate::blit::colour_pass(&mut encoder, "overlay pass", &target.display_view, wgpu::LoadOp::Load);
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.set_vertex_buffer(0, instances.slice(..));
            pass.draw(0..6, 0..segments.len() as u32);
        }
        ctx.queue.submit([encoder.finish()]);
    }
}

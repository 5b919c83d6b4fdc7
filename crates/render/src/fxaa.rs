//! The post-process anti-aliasing pass (FXAA): a finished single-sample picture in, the smoothed
//! picture out. On a software rasteriser it costs a fraction of 4× MSAA, which draws every
//! triangle at four samples a pixel (shaders/fxaa.wgsl says how it works).

use crate::blit::full_screen_pipeline;
use crate::{GpuContext, OffscreenTarget};

pub struct Fxaa {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl Fxaa {
    pub fn new(ctx: &GpuContext) -> Fxaa {
        let device = &ctx.device;
        let shader = crate::shaders::module(device, "fxaa.wgsl", crate::shaders::fxaa());
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fxaa layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("fxaa pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        // Bytes in, bytes out: both ends are the pictures' plain `Rgba8Unorm` views.
        let pipeline = full_screen_pipeline(device, "fxaa", &shader, &pipeline_layout, wgpu::TextureFormat::Rgba8Unorm);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("fxaa sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Fxaa { pipeline, layout, sampler }
    }

    /// Writes `source`'s finished picture, anti-aliased, into `dest` (single-sampled, the same
    /// size) and submits the pass.
    pub fn apply(&self, ctx: &GpuContext, source: &OffscreenTarget, dest: &OffscreenTarget) {
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fxaa source"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&source.display_view) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        });
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fxaa") });
        {
            let mut pass = crate::blit::colour_pass(&mut encoder, "fxaa pass", &dest.display_view, wgpu::LoadOp::Load);
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        ctx.queue.submit([encoder.finish()]);
    }
}

//! Supersampling spread over frames (as in Haeberli and Akeley, "The accumulation buffer",
//! SIGGRAPH 1990): the same picture drawn again with the projection moved by a fraction of a
//! pixel, and the pictures averaged. Each frame costs one single-sample picture and one pass over
//! its pixels, so a view at rest gets smoother without any frame costing more than a moving one;
//! after [`SAMPLES`] pictures each pixel is the mean of as many points spread over it.

use crate::blit::{full_screen_pipeline_into, texel_entry, uniform_entry};
use crate::offscreen::COLOUR_FORMAT;
use crate::{GpuContext, OffscreenTarget, RenderError};

/// Pictures in a finished mean.
pub const SAMPLES: u32 = 8;

/// Where each picture's pixel centres are moved, in pixels: the first not at all (so the first
/// picture at rest is the picture as drawn), then the Halton (2, 3) points, centred on the pixel.
pub const JITTER: [[f32; 2]; SAMPLES as usize] = [
    [0.0, 0.0],
    [0.0, -0.166_666_67],
    [-0.25, 0.166_666_67],
    [0.25, -0.388_888_9],
    [-0.375, -0.055_555_556],
    [0.125, 0.277_777_8],
    [-0.125, -0.277_777_8],
    [0.375, 0.055_555_556],
];

const SUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The running mean of a view's jittered pictures, at one size.
pub struct Accumulation {
    /// Where the next picture is drawn (single-sampled), before it is added.
    pub picture: OffscreenTarget,
    /// The mean so far and the next one, in turn.
    sums: [wgpu::TextureView; 2],
    /// Which of `sums` holds the mean so far.
    current: usize,
    /// Pictures in the mean so far.
    count: u32,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    weight: wgpu::Buffer,
}

impl Accumulation {
    pub fn new(ctx: &GpuContext, size: [u32; 2]) -> Result<Accumulation, RenderError> {
        let device = &ctx.device;
        let picture = OffscreenTarget::new(ctx, size, 1)?;
        let sum = |label| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: SUM_FORMAT,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("accumulation layout"),
            entries: &[texel_entry(0), texel_entry(1), uniform_entry(2, 16, wgpu::ShaderStages::FRAGMENT)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("accumulation pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let shader = crate::shaders::module(device, "accumulate.wgsl", crate::shaders::accumulate());
        let pipeline =
            full_screen_pipeline_into(device, "accumulation", &shader, &pipeline_layout, &[SUM_FORMAT, COLOUR_FORMAT]);
        let weight = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("accumulation weight"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Accumulation {
            picture,
            sums: [sum("accumulated mean"), sum("accumulated mean, next")],
            current: 0,
            count: 0,
            pipeline,
            layout,
            weight,
        })
    }

    pub fn size(&self) -> [u32; 2] {
        self.picture.size
    }

    /// Pictures in the mean so far.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Whether the mean holds all [`SAMPLES`] pictures.
    pub fn is_done(&self) -> bool {
        self.count >= SAMPLES
    }

    /// How far the next picture's pixel centres are moved, in pixels ([`crate::RenderOptions::jitter`]).
    pub fn next_jitter(&self) -> [f32; 2] {
        JITTER[(self.count % SAMPLES) as usize]
    }

    /// Starts a new mean (the view changed).
    pub fn restart(&mut self) {
        self.count = 0;
    }

    /// Adds the picture drawn into [`Self::picture`] to the mean, writes the new mean into `shown`
    /// (single-sampled, this size) and submits the pass.
    pub fn add(&mut self, ctx: &GpuContext, shown: &OffscreenTarget) {
        let weight = 1.0 / (self.count.min(SAMPLES - 1) + 1) as f32;
        ctx.queue.write_buffer(&self.weight, 0, bytemuck::cast_slice(&[weight, 0.0, 0.0, 0.0]));
        let (old, new) = (&self.sums[self.current], &self.sums[1 - self.current]);
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("accumulation sources"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&self.picture.resolved_view),
                },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(old) },
                wgpu::BindGroupEntry { binding: 2, resource: self.weight.as_entire_binding() },
            ],
        });
        let attachment = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let mut encoder =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("accumulation") });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("accumulation pass"),
                color_attachments: &[attachment(new), attachment(&shown.resolved_view)],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        ctx.queue.submit([encoder.finish()]);
        self.current = 1 - self.current;
        self.count += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_jitter_stays_inside_the_pixel_and_averages_near_its_centre() {
        let mean = JITTER.iter().fold([0.0f32; 2], |m, j| [m[0] + j[0] / SAMPLES as f32, m[1] + j[1] / SAMPLES as f32]);
        assert!(mean[0].abs() < 0.05 && mean[1].abs() < 0.05, "{mean:?}");
        assert!(JITTER.iter().all(|j| j[0].abs() < 0.5 && j[1].abs() < 0.5));
        assert_eq!(JITTER[0], [0.0, 0.0]);
    }
}

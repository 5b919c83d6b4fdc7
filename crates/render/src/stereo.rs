//! Stereo: each eye drawn into its own target (own depth and MSAA), then one compositor pass that
//! writes the stereo picture into the output target's single-sample texture at its exact size.

use crate::blit::full_screen_pipeline;
use crate::offscreen::{COLOUR_FORMAT, OffscreenTarget};
use crate::options::{Stereo, StereoMode};
use crate::{GpuContext, RenderError};

/// The format the compositor reads and writes: the pictures' plain bytes (see
/// [`OffscreenTarget::display_view`]).
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    mode: u32,
    pad: u32,
    screen_offset: [i32; 2],
    eye_size: [i32; 2],
    eye_scale: [i32; 2],
}

pub struct Compositor {
    /// Copies bytes: the pictures' plain views in, a plain view out.
    pipeline: wgpu::RenderPipeline,
    /// Mixes colours in linear light (the Dubois anaglyph): sRGB views in and out.
    linear_pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
}

impl Compositor {
    pub fn new(ctx: &GpuContext) -> Compositor {
        let device = &ctx.device;
        let shader = crate::shaders::module(device, "compositor.wgsl", crate::shaders::compositor());
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("compositor layout"),
            entries: &[
                crate::blit::texel_entry(0),
                crate::blit::texel_entry(1),
                crate::blit::uniform_entry(2, size_of::<Params>() as u64, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("compositor pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = full_screen_pipeline(device, "stereo compositor", &shader, &pipeline_layout, FORMAT);
        let linear_pipeline =
            full_screen_pipeline(device, "stereo compositor, linear light", &shader, &pipeline_layout, COLOUR_FORMAT);
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("compositor parameters"),
            size: size_of::<Params>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Compositor { pipeline, linear_pipeline, layout, params }
    }

    /// Composes `left` and `right` (already swapped if the user asked) into `out`'s finished
    /// picture, per `stereo.mode`, counting rows and columns from `stereo.screen_offset`.
    pub fn compose<'a>(
        &self,
        ctx: &GpuContext,
        left: &'a OffscreenTarget,
        right: &'a OffscreenTarget,
        out: &'a OffscreenTarget,
        stereo: &Stereo,
    ) {
        let mode = StereoMode::ALL.iter().position(|m| *m == stereo.mode).unwrap_or(0) as u32;
        let eye = stereo.mode.eye_size(out.size);
        let scale = stereo.eye_scale();
        let params = Params {
            mode,
            pad: 0,
            screen_offset: stereo.screen_offset,
            eye_size: [eye[0] as i32, eye[1] as i32],
            eye_scale: [scale[0] as i32, scale[1] as i32],
        };
        ctx.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let linear = stereo.mode == StereoMode::AnaglyphDubois;
        let view = |t: &'a OffscreenTarget| if linear { &t.resolved_view } else { &t.display_view };
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("compositor sources"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view(left)) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(view(right)) },
                wgpu::BindGroupEntry { binding: 2, resource: self.params.as_entire_binding() },
            ],
        });
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("compose") });
        {
            let mut pass = crate::blit::colour_pass(
                &mut encoder,
                "stereo compositor",
                view(out),
                wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            );
            pass.set_pipeline(if linear { &self.linear_pipeline } else { &self.pipeline });
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        ctx.queue.submit([encoder.finish()]);
    }
}

/// The two eyes' targets, kept while their size and sample count stay the same.
pub(crate) struct EyeTargets {
    pub left: OffscreenTarget,
    pub right: OffscreenTarget,
}

impl EyeTargets {
    pub fn new(ctx: &GpuContext, size: [u32; 2], samples: u32) -> Result<EyeTargets, RenderError> {
        Ok(EyeTargets {
            left: OffscreenTarget::new(ctx, size, samples)?,
            right: OffscreenTarget::new(ctx, size, samples)?,
        })
    }

    pub fn fits(&self, size: [u32; 2], samples: u32) -> bool {
        self.left.size == size && self.left.samples == samples
    }
}

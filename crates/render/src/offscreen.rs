//! Offscreen render targets (colour with optional MSAA, depth) and readback into an image, with
//! wgpu's 256-byte row alignment handled.

use crate::{GpuContext, RenderError};

/// The colour format of every target: 8-bit sRGB, so shaders write linear light.
pub const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Where a pass stands in a picture drawn over several passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Part {
    /// The first pass: clears.
    pub first: bool,
    /// The last pass: finishes (resolves MSAA, lets depth go).
    pub last: bool,
}

impl Part {
    /// A picture drawn in one pass.
    pub const WHOLE: Part = Part { first: true, last: true };
}

pub struct OffscreenTarget {
    pub size: [u32; 2],
    pub samples: u32,
    /// The single-sample texture that holds the finished picture (and can be sampled or copied).
    pub resolved: wgpu::Texture,
    pub resolved_view: wgpu::TextureView,
    /// The same texture seen as plain `Rgba8Unorm`: the encoded bytes, which is what a UI toolkit
    /// that blends in gamma space (egui) wants to sample.
    pub display_view: wgpu::TextureView,
    /// The multisampled texture drawn into when `samples > 1`.
    multisampled: Option<wgpu::TextureView>,
    pub depth_view: wgpu::TextureView,
}

impl OffscreenTarget {
    pub fn new(ctx: &GpuContext, size: [u32; 2], samples: u32) -> Result<OffscreenTarget, RenderError> {
        let max = ctx.device.limits().max_texture_dimension_2d;
        if size[0] == 0 || size[1] == 0 || size[0] > max || size[1] > max {
            return Err(RenderError::Size { width: size[0], height: size[1], max });
        }
        ctx.check_samples(samples)?;
        let extent = wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 };
        let texture = |label, format, samples, usage, view_formats: &[wgpu::TextureFormat]| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats,
            })
        };
        let resolved = texture(
            "resolved colour",
            COLOUR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::TEXTURE_BINDING,
            &[wgpu::TextureFormat::Rgba8Unorm],
        );
        let multisampled = (samples > 1).then(|| {
            texture("multisampled colour", COLOUR_FORMAT, samples, wgpu::TextureUsages::RENDER_ATTACHMENT, &[])
                .create_view(&Default::default())
        });
        let depth = texture("depth", DEPTH_FORMAT, samples, wgpu::TextureUsages::RENDER_ATTACHMENT, &[]);
        Ok(OffscreenTarget {
            size,
            samples,
            resolved_view: resolved.create_view(&Default::default()),
            display_view: resolved.create_view(&wgpu::TextureViewDescriptor {
                label: Some("resolved colour, unorm view"),
                format: Some(wgpu::TextureFormat::Rgba8Unorm),
                ..Default::default()
            }),
            resolved,
            multisampled,
            depth_view: depth.create_view(&Default::default()),
        })
    }

    /// The colour attachment to draw into: the multisampled texture resolving into `resolved`,
    /// or `resolved` itself.
    pub fn color_attachment(&self, clear: wgpu::Color) -> wgpu::RenderPassColorAttachment<'_> {
        self.color_attachment_part(clear, Part::WHOLE)
    }

    /// The colour attachment of one pass of a picture drawn in several: the first clears, the
    /// ones after keep what was drawn, and the last resolves the samples into `resolved`.
    pub fn color_attachment_part(&self, clear: wgpu::Color, part: Part) -> wgpu::RenderPassColorAttachment<'_> {
        let load = if part.first { wgpu::LoadOp::Clear(clear) } else { wgpu::LoadOp::Load };
        match &self.multisampled {
            Some(ms) => wgpu::RenderPassColorAttachment {
                view: ms,
                depth_slice: None,
                resolve_target: part.last.then_some(&self.resolved_view),
                ops: wgpu::Operations {
                    load,
                    store: if part.last { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
                },
            },
            None => wgpu::RenderPassColorAttachment {
                view: &self.resolved_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
            },
        }
    }

    pub fn depth_attachment(&self) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        self.depth_attachment_part(Part::WHOLE)
    }

    /// The depth attachment of one pass of a picture drawn in several (see
    /// [`Self::color_attachment_part`]).
    pub fn depth_attachment_part(&self, part: Part) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        wgpu::RenderPassDepthStencilAttachment {
            view: &self.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: if part.first { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load },
                store: if part.last { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
            }),
            stencil_ops: None,
        }
    }

    /// Copies the finished picture back to the CPU.
    pub fn read(&self, ctx: &GpuContext) -> Result<image::RgbaImage, RenderError> {
        read_texture(ctx, &self.resolved, self.size)
    }
}

/// Reads an RGBA8 texture into an image; rows are padded to 256 bytes on the GPU and unpadded here.
pub fn read_texture(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    size: [u32; 2],
) -> Result<image::RgbaImage, RenderError> {
    let [w, h] = size;
    let row = w * 4;
    let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(padded) * u64::from(h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded), rows_per_image: Some(h) },
        },
        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
    );
    ctx.queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Device(e.to_string()))?;
    ctx.take_errors()?;
    rx.recv().map_err(|e| RenderError::Device(e.to_string()))?.map_err(|e| RenderError::Device(e.to_string()))?;
    let data = slice.get_mapped_range().map_err(|e| RenderError::Device(e.to_string()))?;
    let mut pixels = Vec::with_capacity((row * h) as usize);
    for y in 0..h as usize {
        let start = y * padded as usize;
        pixels.extend_from_slice(&data[start..start + row as usize]);
    }
    drop(data);
    buffer.unmap();
    image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| RenderError::Device("readback size mismatch".to_owned()))
}

//! The background pass: a full-screen triangle (solid or gradient, background.wgsl) drawn first
//! in a picture's first part, behind everything, writing no depth.

use super::pipeline::{self, Spec};

pub(super) fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    samples: u32,
) -> wgpu::RenderPipeline {
    pipeline::make(
        device,
        layout,
        samples,
        Spec {
            label: "background",
            module: shader,
            vs: "vs_main",
            fs: "fs_main",
            buffers: &[],
            topology: wgpu::PrimitiveTopology::TriangleList,
            depth: pipeline::depth(false, wgpu::CompareFunction::Always),
            cull: false,
        },
    )
}

pub(super) fn draw(pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline) {
    pass.set_pipeline(pipeline);
    pass.draw(0..3, 0..1);
}

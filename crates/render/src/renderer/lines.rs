//! The wireframe lines pass: the mesh's edges as lines over its surface (depth tested with
//! `LessEqual`, so an edge on the surface shows), drawn after the opaque triangles in the same
//! render pass, in pieces of the prepared edge buffers.

use std::ops::Range;

use super::order::overlap;
use super::pipeline::{self, Spec, VERTEX_BUFFERS};
use crate::GpuMesh;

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
            label: "wireframe",
            module: shader,
            vs: "vs_lines",
            fs: "fs_lines",
            buffers: &VERTEX_BUFFERS[..1],
            topology: wgpu::PrimitiveTopology::LineList,
            depth: pipeline::depth(false, wgpu::CompareFunction::LessEqual),
            cull: false,
        },
    )
}

/// Draws the lines `lines` (counted over the whole mesh) of `mesh`'s prepared edges.
pub(super) fn draw(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    mesh: &GpuMesh,
    lines: &Range<u32>,
) {
    let (false, Some((edges, _))) = (lines.is_empty(), mesh.edges()) else { return };
    pass.set_bind_group(0, bind_group, &[0]);
    pass.set_pipeline(pipeline);
    for piece in edges {
        let Some(r) = overlap(lines, &piece.lines) else { continue };
        pass.set_vertex_buffer(0, mesh.chunks()[piece.chunk].positions.slice(..));
        pass.set_index_buffer(piece.buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(r.start * 2..r.end * 2, 0, 0..1);
    }
}

//! The opaque pass: in one render pass, the background (a picture's first part), the opaque
//! groups' triangles, lit per vertex or per fragment and with back faces culled on a closed
//! outward surface that is not cut, and the wireframe's lines over them.

use super::order::{Piece, draw_pieces};
use super::pipeline::{self, Spec, VERTEX_BUFFERS};
use super::{Draw, Pipelines, background, lines};
use crate::offscreen::Part;
use crate::options::ShadingMode;

/// The surface's pipelines: lit per fragment or per vertex, each with and without culling.
pub(super) struct Surface {
    fragment_lit: wgpu::RenderPipeline,
    vertex_lit: wgpu::RenderPipeline,
    /// Back faces culled, for closed outward surfaces whose inside cannot be seen.
    fragment_lit_culled: wgpu::RenderPipeline,
    vertex_lit_culled: wgpu::RenderPipeline,
}

impl Surface {
    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        shader: &wgpu::ShaderModule,
        samples: u32,
    ) -> Surface {
        let mesh = |label, vs, fs, cull| {
            pipeline::make(
                device,
                layout,
                samples,
                Spec {
                    label,
                    module: shader,
                    vs,
                    fs,
                    buffers: &VERTEX_BUFFERS,
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    depth: pipeline::depth(true, wgpu::CompareFunction::Less),
                    cull,
                },
            )
        };
        Surface {
            fragment_lit: mesh("mesh, lit per fragment", "vs_fragment_lit", "fs_fragment_lit", false),
            vertex_lit: mesh("mesh, lit per vertex", "vs_vertex_lit", "fs_vertex_lit", false),
            fragment_lit_culled: mesh("closed mesh, lit per fragment", "vs_fragment_lit", "fs_fragment_lit", true),
            vertex_lit_culled: mesh("closed mesh, lit per vertex", "vs_vertex_lit", "fs_vertex_lit", true),
        }
    }

    /// The pipeline for `draw`: a cut model shows its inside, so nothing is culled then.
    fn for_draw(&self, draw: &Draw<'_>) -> &wgpu::RenderPipeline {
        let per_vertex = matches!(draw.options.shading, ShadingMode::Gouraud | ShadingMode::DiffuseVertex);
        match (per_vertex, draw.mesh.closed && draw.options.clip.is_none()) {
            (true, false) => &self.vertex_lit,
            (false, false) => &self.fragment_lit,
            (true, true) => &self.vertex_lit_culled,
            (false, true) => &self.fragment_lit_culled,
        }
    }
}

/// Records the opaque pass of `draw` into `encoder`; `part` says whether it clears the target
/// and whether it may let its samples and depth go (not while transparent surfaces follow).
pub(super) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    draw: &Draw<'_>,
    pipelines: &Pipelines,
    pieces: &[Piece],
    bind_group: &wgpu::BindGroup,
    stride: u32,
    part: Part,
) {
    let target = draw.target;
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("mesh pass"),
        color_attachments: &[Some(target.color_attachment_part(wgpu::Color::BLACK, part))],
        depth_stencil_attachment: Some(target.depth_attachment_part(part)),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, bind_group, &[0]);
    if draw.part.first {
        background::draw(&mut pass, &pipelines.background);
    }
    pass.set_pipeline(pipelines.surface.for_draw(draw));
    draw_pieces(&mut pass, draw.mesh, draw.level, pieces.iter().filter(|p| !p.transparent), bind_group, stride);
    lines::draw(&mut pass, &pipelines.lines, bind_group, draw.mesh, &draw.lines);
}

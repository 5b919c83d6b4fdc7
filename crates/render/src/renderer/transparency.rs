//! Transparency, order-independent (McGuire and Bavoil, "Weighted Blended Order-Independent
//! Transparency", JCGT 2013): a pass that adds the transparent surfaces' weighted colours into
//! one target and multiplies the light they let through into another, tested against the opaque
//! depth without writing it, then a pass that composes the two over the opaque picture. The
//! targets are made per size and sample count and kept by the renderer's target cache.

use super::order::{Piece, draw_pieces};
use super::pipeline::{self, VERTEX_BUFFERS};
use super::{Draw, Pipelines};
use crate::GpuContext;
use crate::offscreen::{COLOUR_FORMAT, OffscreenTarget, Part};

/// The transparent surfaces' sums (weighted colour and coverage) and their product (the light
/// they let through): see mesh.wgsl's `fs_transparent`.
const ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const REVEAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

pub(super) struct Transparency {
    transparent: wgpu::RenderPipeline,
    compose: wgpu::RenderPipeline,
    compose_layout: wgpu::BindGroupLayout,
}

impl Transparency {
    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        mesh_shader: &wgpu::ShaderModule,
        samples: u32,
    ) -> Transparency {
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
        // Both sides, tested against the opaque depth but not writing it.
        let transparent = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("transparent surfaces"),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: mesh_shader,
                entry_point: Some("vs_fragment_lit"),
                compilation_options: Default::default(),
                buffers: &VERTEX_BUFFERS,
            },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, ..Default::default() },
            depth_stencil: pipeline::depth(false, wgpu::CompareFunction::Less),
            multisample: pipeline::multisample(samples),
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
            multisample: pipeline::multisample(samples),
            fragment: Some(wgpu::FragmentState {
                module: &oit_shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOUR_FORMAT,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Transparency { transparent, compose, compose_layout }
    }
}

/// The two targets of the transparent surfaces for pictures of one size and sample count.
#[derive(Clone)]
pub(super) struct Targets {
    pub size: [u32; 2],
    pub samples: u32,
    accum: wgpu::TextureView,
    reveal: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
}

impl Targets {
    pub fn new(ctx: &GpuContext, size: [u32; 2], samples: u32, pipelines: &Transparency) -> Targets {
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
            layout: &pipelines.compose_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&accum) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&reveal) },
            ],
        });
        Targets { size, samples, accum, reveal, bind_group }
    }
}

/// Records the transparent pass of `draw`. Its targets are cleared by a picture's first part and
/// added to by parts with transparent triangles; other parts leave them be.
pub(super) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    draw: &Draw<'_>,
    pipelines: &Pipelines,
    targets: &Targets,
    pieces: &[Piece],
    bind_group: &wgpu::BindGroup,
    stride: u32,
) {
    let part = draw.part;
    if !(part.first || pieces.iter().any(|p| p.transparent)) {
        return;
    }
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
        color_attachments: &[Some(attachment(&targets.accum, 0.0)), Some(attachment(&targets.reveal, 1.0))],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &draw.target.depth_view,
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
    pass.set_bind_group(0, bind_group, &[0]);
    pass.set_pipeline(&pipelines.transparency.transparent);
    draw_pieces(&mut pass, draw.mesh, draw.level, pieces.iter().filter(|p| p.transparent), bind_group, stride);
}

/// Records the composition of the transparent surfaces over `target`'s opaque picture (a
/// picture's last part).
pub(super) fn compose(
    encoder: &mut wgpu::CommandEncoder,
    target: &OffscreenTarget,
    pipelines: &Pipelines,
    targets: &Targets,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("transparency compositor"),
        color_attachments: &[Some(target.color_attachment_part(wgpu::Color::BLACK, Part { first: false, last: true }))],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, &targets.bind_group, &[]);
    pass.set_pipeline(&pipelines.transparency.compose);
    pass.draw(0..3, 0..1);
}

//! The uniform blocks a picture's draws read (one per group style, at dynamic offsets in one
//! buffer that grows as styles are added) and the colour-map texture beside them, and how a
//! block is made from the mesh, camera and options.

use glam::{Mat3, Mat4, Vec3};

use super::FrameCamera;
use crate::gpu_types::Uniforms;
use crate::options::{Background, LightKind, RenderOptions, Srgb};
use crate::{GpuContext, GpuMesh};

pub(super) struct Blocks {
    pub layout: wgpu::BindGroupLayout,
    buffer: wgpu::Buffer,
    /// `slots` blocks, `stride` bytes apart: one per draw of a pass.
    stride: u64,
    slots: u64,
    bind_group: wgpu::BindGroup,
    colour_map: wgpu::Texture,
    colour_map_view: wgpu::TextureView,
    /// Which map the colour-map texture holds.
    colour_map_loaded: Option<crate::ColourMap>,
}

impl Blocks {
    pub fn new(device: &wgpu::Device) -> Blocks {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("uniforms layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        // One block per draw of a pass: each group may have its own colour.
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let stride = (size_of::<Uniforms>() as u64)
            .next_multiple_of(u64::from(device.limits().min_uniform_buffer_offset_alignment.max(1)));
        let slots = 1;
        let buffer = uniform_buffer(device, stride * slots);
        // The colour map, looked up texel by texel (the values are interpolated, not the colours).
        let colour_map = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("colour map"),
            size: wgpu::Extent3d { width: crate::COLOUR_MAP_TEXELS as u32, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let colour_map_view = colour_map.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = uniforms_bind_group(device, &layout, &buffer, &colour_map_view);
        Blocks { layout, buffer, stride, slots, bind_group, colour_map, colour_map_view, colour_map_loaded: None }
    }

    pub fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }

    pub fn stride(&self) -> u32 {
        self.stride as u32
    }

    /// Writes `blocks` into the slots, growing the buffer when they do not fit.
    pub fn write(&mut self, ctx: &GpuContext, blocks: &[Uniforms]) {
        let n = blocks.len() as u64;
        if n > self.slots {
            self.slots = n.next_power_of_two();
            self.buffer = uniform_buffer(&ctx.device, self.stride * self.slots);
            self.bind_group = uniforms_bind_group(&ctx.device, &self.layout, &self.buffer, &self.colour_map_view);
        }
        let mut bytes = vec![0u8; (self.stride * n) as usize];
        for (k, b) in blocks.iter().enumerate() {
            let at = k * self.stride as usize;
            bytes[at..at + size_of::<Uniforms>()].copy_from_slice(bytemuck::bytes_of(b));
        }
        ctx.queue.write_buffer(&self.buffer, 0, &bytes);
    }

    /// Puts `map` in the colour-map texture, unless it is there already.
    pub fn load_colour_map(&mut self, ctx: &GpuContext, map: crate::ColourMap) {
        if self.colour_map_loaded == Some(map) {
            return;
        }
        let table = map.table();
        ctx.queue.write_texture(
            self.colour_map.as_image_copy(),
            bytemuck::cast_slice(&table),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * table.len() as u32),
                rows_per_image: None,
            },
            wgpu::Extent3d { width: table.len() as u32, height: 1, depth_or_array_layers: 1 },
        );
        self.colour_map_loaded = Some(map);
    }
}

fn uniform_buffer(device: &wgpu::Device, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("uniforms"),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn uniforms_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &wgpu::Buffer,
    colour_map: &wgpu::TextureView,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("uniforms"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: uniforms,
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                }),
            },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(colour_map) },
        ],
    })
}

pub(super) fn linear4(c: Srgb) -> [f32; 4] {
    let [r, g, b] = c.to_linear();
    [r, g, b, 1.0]
}

pub(super) fn uniforms(mesh: &GpuMesh, model: Mat4, camera: &FrameCamera, options: &RenderOptions) -> Uniforms {
    let model_view = camera.view * model;
    let normal = Mat3::from_mat4(model_view).inverse().transpose();
    let light = match options.light.kind {
        LightKind::Headlight => [0.0, 0.0, 0.0, 1.0],
        LightKind::Directional { direction } => {
            let d = Vec3::from(direction).try_normalize().unwrap_or(Vec3::Z);
            [d.x, d.y, d.z, 0.0]
        }
    };
    let (top, bottom) = match options.background {
        Background::Solid(c) => (c, c),
        Background::Gradient { top, bottom } => (top, bottom),
    };
    let m = &options.material;
    Uniforms {
        model_view: model_view.to_cols_array_2d(),
        projection: camera.projection.to_cols_array_2d(),
        normal_matrix: Mat4::from_mat3(normal).to_cols_array_2d(),
        colour: linear4(m.colour),
        light,
        params: [m.ambient, m.specular, m.shininess.max(1.0), options.light.intensity],
        wire_colour: linear4(options.wireframe_colour),
        background_top: linear4(top),
        background_bottom: linear4(bottom),
        mode: [
            options.shading.index(),
            u32::from(mesh.has_colours && m.vertex_colours),
            u32::from(camera.orthographic),
            match options.clip {
                Some(_) => 1 | if mesh.closed { 2 } else { 0 },
                None => 0,
            },
        ],
        scalar: match options.colour_by {
            Some(c) if mesh.has_scalars => {
                [c.range[0], c.range[1], 1.0, f32::from(u8::from(c.map == crate::ColourMap::Categorical))]
            }
            _ => [0.0, 1.0, 0.0, 0.0],
        },
        clip: options.clip.map_or([0.0; 4], |c| c.equation()),
    }
}

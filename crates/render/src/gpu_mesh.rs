//! A mesh on the GPU: uploaded once (vertices, colours, triangle indices), then only bound and drawn.

use wgpu::util::DeviceExt;

use crate::GpuContext;
use crate::gpu_types::Vertex;
use vena_mesh::Mesh;

pub struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub colors: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    pub has_colors: bool,
    /// Edges as a line list for the wireframe overlay, made when first asked for.
    edges: std::sync::OnceLock<(wgpu::Buffer, u32)>,
    triangles_for_edges: Vec<[u32; 3]>,
}

impl GpuMesh {
    pub fn upload(ctx: &GpuContext, mesh: &Mesh) -> GpuMesh {
        let normals =
            mesh.normals.clone().unwrap_or_else(|| vena_mesh::compute_normals(&mesh.positions, &mesh.triangles));
        let vertices: Vec<Vertex> =
            mesh.positions.iter().zip(&normals).map(|(p, n)| Vertex { position: *p, normal: *n }).collect();
        let colors: Vec<[u8; 4]> = match &mesh.colors {
            Some(c) => {
                c.iter().map(|c| [c[0], c[1], c[2], 1.0].map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)).collect()
            }
            None => vec![[255; 4]; mesh.positions.len().max(1)],
        };
        let device = &ctx.device;
        let vertex_bytes: &[u8] = if vertices.is_empty() { &[0; 24] } else { bytemuck::cast_slice(&vertices) };
        let index_bytes: &[u8] =
            if mesh.triangles.is_empty() { &[0; 12] } else { bytemuck::cast_slice(&mesh.triangles) };
        GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh vertices"),
                contents: vertex_bytes,
                usage: wgpu::BufferUsages::VERTEX,
            }),
            colors: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh colours"),
                contents: bytemuck::cast_slice(&colors),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh indices"),
                contents: index_bytes,
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: (mesh.triangles.len() * 3) as u32,
            has_colors: mesh.colors.is_some(),
            edges: std::sync::OnceLock::new(),
            triangles_for_edges: mesh.triangles.clone(),
        }
    }

    /// The line-list index buffer of the triangle edges (each shared edge once).
    pub fn edges(&self, ctx: &GpuContext) -> (&wgpu::Buffer, u32) {
        let (buffer, count) = self.edges.get_or_init(|| {
            let mut edges: Vec<[u32; 2]> = self
                .triangles_for_edges
                .iter()
                .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
                .map(|[a, b]| if a < b { [a, b] } else { [b, a] })
                .collect();
            edges.sort_unstable();
            edges.dedup();
            let bytes: &[u8] = if edges.is_empty() { &[0; 8] } else { bytemuck::cast_slice(&edges) };
            let buffer = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("mesh edges"),
                contents: bytes,
                usage: wgpu::BufferUsages::INDEX,
            });
            (buffer, (edges.len() * 2) as u32)
        });
        (buffer, *count)
    }
}

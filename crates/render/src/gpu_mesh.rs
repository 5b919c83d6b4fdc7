//! A mesh on the GPU: uploaded once (vertices, colours, triangle indices), then only bound and drawn.

use wgpu::util::DeviceExt;

use crate::GpuContext;
use vena_mesh::Mesh;

pub struct GpuMesh {
    /// `VertexIn` location 0 (12-byte positions), 1 (normals) and 2 (RGBA8 colours) in mesh.wgsl.
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub colors: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    pub has_colors: bool,
    /// Closed and outward facing, so back faces can be culled (set by the caller, who knows the
    /// topology; false shows both sides, which is always correct).
    pub closed: bool,
    /// Edges as a line list for the wireframe overlay, made by [`GpuMesh::prepare_wireframe`].
    edges: Option<(wgpu::Buffer, u32)>,
}

impl GpuMesh {
    /// Uploads straight from the mesh's arrays (no interleaving copy).
    pub fn upload(ctx: &GpuContext, mesh: &Mesh) -> GpuMesh {
        let computed;
        let normals = match &mesh.normals {
            Some(n) => n,
            None => {
                computed = vena_mesh::compute_normals(&mesh.positions, &mesh.triangles);
                &computed
            }
        };
        let colors: Vec<[u8; 4]> = match &mesh.colors {
            Some(c) => {
                c.iter().map(|c| [c[0], c[1], c[2], 1.0].map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)).collect()
            }
            None => vec![[255; 4]; mesh.positions.len().max(1)],
        };
        let buffer = |label, bytes: &[u8], usage| {
            ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: if bytes.is_empty() { &[0; 12] } else { bytes },
                usage,
            })
        };
        GpuMesh {
            positions: buffer("mesh positions", bytemuck::cast_slice(&mesh.positions), wgpu::BufferUsages::VERTEX),
            normals: buffer("mesh normals", bytemuck::cast_slice(normals), wgpu::BufferUsages::VERTEX),
            colors: buffer("mesh colours", bytemuck::cast_slice(&colors), wgpu::BufferUsages::VERTEX),
            indices: buffer("mesh indices", bytemuck::cast_slice(&mesh.triangles), wgpu::BufferUsages::INDEX),
            index_count: (mesh.triangles.len() * 3) as u32,
            has_colors: mesh.colors.is_some(),
            closed: false,
            edges: None,
        }
    }

    /// Makes the line-list index buffer of the triangle edges (each shared edge once) that the
    /// wireframe overlay draws; `mesh` must be the mesh this was uploaded from.
    pub fn prepare_wireframe(&mut self, ctx: &GpuContext, mesh: &Mesh) {
        if self.edges.is_some() {
            return;
        }
        let mut edges: Vec<[u32; 2]> = mesh
            .triangles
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
        self.edges = Some((buffer, (edges.len() * 2) as u32));
    }

    /// The wireframe's index buffer and index count, once prepared.
    pub fn edges(&self) -> Option<(&wgpu::Buffer, u32)> {
        self.edges.as_ref().map(|(b, n)| (b, *n))
    }
}

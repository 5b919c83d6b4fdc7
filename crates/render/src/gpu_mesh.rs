//! A mesh on the GPU: uploaded once (vertices, colours, triangle indices), then only bound and drawn.
//! Every buffer's size is checked against the device before it is made, and uploads run inside
//! an error scope, so a model that does not fit is an error to show, never a panic.

use crate::{GpuContext, RenderError};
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
    /// Edges for the wireframe overlay, once made by [`Wireframe::make`] and attached.
    edges: Option<Wireframe>,
}

/// The triangle edges (each shared edge once) as a line-list index buffer: made apart from the
/// mesh, so that a worker thread can make it while the mesh is drawn.
pub struct Wireframe {
    buffer: wgpu::Buffer,
    count: u32,
}

/// Runs `make` in an out-of-memory and validation error scope, so a failed allocation comes back
/// as an error instead of reaching the device's handler.
fn scoped<T>(ctx: &GpuContext, doing: &'static str, make: impl FnOnce() -> T) -> Result<T, RenderError> {
    let oom = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = make();
    let invalid = pollster::block_on(validation.pop());
    let out_of_memory = pollster::block_on(oom.pop());
    match (out_of_memory, invalid) {
        (None, None) => Ok(value),
        (Some(_), _) => Err(RenderError::OutOfMemory(doing)),
        (None, Some(e)) => Err(RenderError::Device(format!("while {doing}: {e}"))),
    }
}

/// How much one submission copies to the GPU: the queue is shared with the UI thread's frames,
/// which must never wait long behind an upload (a software rasteriser copies on the CPU).
const UPLOAD_CHUNK: usize = 8 << 20;

/// A buffer holding `bytes`, copied in chunks of [`UPLOAD_CHUNK`], each submitted and waited for
/// (`create_buffer_init` would leave one copy of everything to whichever thread submits next).
fn buffer(ctx: &GpuContext, label: &'static str, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
    let align = wgpu::COPY_BUFFER_ALIGNMENT as usize;
    let empty: &[u8] = &[0; 12];
    let mut bytes = std::borrow::Cow::Borrowed(if bytes.is_empty() { empty } else { bytes });
    if bytes.len() % align != 0 {
        let padded = bytes.len().next_multiple_of(align);
        bytes.to_mut().resize(padded, 0);
    }
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.len() as u64,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    for (i, chunk) in bytes.chunks(UPLOAD_CHUNK).enumerate() {
        ctx.queue.write_buffer(&buffer, (i * UPLOAD_CHUNK) as u64, chunk);
        ctx.queue.submit([]);
        let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
    }
    buffer
}

impl GpuMesh {
    /// The bytes each buffer of `mesh` takes, for checks and memory budgets.
    pub fn byte_sizes(mesh: &Mesh) -> [(&'static str, u64); 4] {
        let v = mesh.positions.len() as u64;
        [
            ("positions", v * 12),
            ("normals", v * 12),
            ("colours", v * 4),
            ("triangle indices", mesh.triangles.len() as u64 * 12),
        ]
    }

    /// The bytes this mesh holds on the GPU, its wireframe's edges included.
    pub fn gpu_bytes(&self) -> u64 {
        let buffers = [&self.positions, &self.normals, &self.colors, &self.indices];
        buffers.iter().map(|b| b.size()).sum::<u64>() + self.edges.as_ref().map_or(0, |e| e.buffer.size())
    }

    /// Uploads straight from the mesh's arrays (no interleaving copy); refuses, before making
    /// anything, a mesh whose buffers the device cannot hold.
    pub fn upload(ctx: &GpuContext, mesh: &Mesh) -> Result<GpuMesh, RenderError> {
        for (what, bytes) in Self::byte_sizes(mesh) {
            ctx.check_buffer(what, bytes)?;
        }
        let index_count = u32::try_from(mesh.triangles.len() * 3).map_err(|_| RenderError::TooLarge {
            what: "triangle indices",
            bytes: mesh.triangles.len() as u64 * 12,
            max: u64::from(u32::MAX),
        })?;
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
        scoped(ctx, "uploading the model", || GpuMesh {
            positions: buffer(ctx, "mesh positions", bytemuck::cast_slice(&mesh.positions), wgpu::BufferUsages::VERTEX),
            normals: buffer(ctx, "mesh normals", bytemuck::cast_slice(normals), wgpu::BufferUsages::VERTEX),
            colors: buffer(ctx, "mesh colours", bytemuck::cast_slice(&colors), wgpu::BufferUsages::VERTEX),
            indices: buffer(ctx, "mesh indices", bytemuck::cast_slice(&mesh.triangles), wgpu::BufferUsages::INDEX),
            index_count,
            has_colors: mesh.colors.is_some(),
            closed: false,
            edges: None,
        })
    }

    /// Makes and attaches the wireframe's edges on this thread (the command line and tests; the
    /// viewer makes them in a worker with [`Wireframe::make`]).
    pub fn prepare_wireframe(&mut self, ctx: &GpuContext, mesh: &Mesh) -> Result<(), RenderError> {
        if self.edges.is_none() {
            self.edges = Some(Wireframe::make(ctx, mesh)?);
        }
        Ok(())
    }

    pub fn set_wireframe(&mut self, wireframe: Wireframe) {
        self.edges = Some(wireframe);
    }

    pub fn has_wireframe(&self) -> bool {
        self.edges.is_some()
    }

    /// The wireframe's index buffer and index count, once prepared.
    pub fn edges(&self) -> Option<(&wgpu::Buffer, u32)> {
        self.edges.as_ref().map(|w| (&w.buffer, w.count))
    }
}

impl Wireframe {
    /// The edges of `mesh` (the mesh a [`GpuMesh`] was uploaded from), on the GPU.
    pub fn make(ctx: &GpuContext, mesh: &Mesh) -> Result<Wireframe, RenderError> {
        let mut edges: Vec<[u32; 2]> = mesh
            .triangles
            .iter()
            .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
            .map(|[a, b]| if a < b { [a, b] } else { [b, a] })
            .collect();
        edges.sort_unstable();
        edges.dedup();
        ctx.check_buffer("wireframe edges", edges.len() as u64 * 8)?;
        let count = u32::try_from(edges.len() * 2).map_err(|_| RenderError::TooLarge {
            what: "wireframe edges",
            bytes: edges.len() as u64 * 8,
            max: u64::from(u32::MAX),
        })?;
        let bytes: &[u8] = if edges.is_empty() { &[0; 8] } else { bytemuck::cast_slice(&edges) };
        let buffer =
            scoped(ctx, "making the wireframe", || buffer(ctx, "mesh edges", bytes, wgpu::BufferUsages::INDEX))?;
        Ok(Wireframe { buffer, count })
    }
}

//! A mesh on the GPU: uploaded once (vertices, colours, triangle indices), then only bound and drawn.
//! A model larger than the device allows in one buffer goes in chunks of triangles, each with its
//! own vertices, drawn one after the other. Every buffer's size is checked against the device
//! before it is made, and uploads run inside an error scope, so a model that does not fit is an
//! error to show, never a panic.

use std::ops::Range;

use crate::{GpuContext, RenderError};
use vena_mesh::Mesh;

pub struct GpuMesh {
    /// The triangles in runs whose buffers each fit the device: one run unless the model is
    /// larger than the device allows in one buffer.
    chunks: Vec<Chunk>,
    pub index_count: u32,
    pub has_colours: bool,
    /// Whether [`GpuMesh::set_scalars`] gave it values to colour by.
    pub has_scalars: bool,
    /// Closed and outward facing, so back faces can be culled (set by the caller, who knows the
    /// topology; false shows both sides, which is always correct).
    pub closed: bool,
    /// Edges for the wireframe overlay, once made by [`Wireframe::make`] and attached.
    edges: Option<Wireframe>,
    /// Simplified levels over the same vertices, finest first, once attached by
    /// [`GpuMesh::set_levels`] (a model in one chunk only).
    levels: Vec<LevelBuffer>,
    /// The model's bounding sphere in model space: centre and radius.
    sphere: (glam::Vec3, f32),
    /// Each group's run of the model's triangles, in the model's order of groups (empty without
    /// groups), so that [`crate::GroupStyle`]s can hide or colour them.
    groups: Vec<Range<u32>>,
}

/// A mesh's levels of detail on the GPU, made (in a worker, say) to be attached to it.
pub struct Levels(Vec<LevelBuffer>);

impl Levels {
    /// The index buffers of `levels` (see `vena_mesh::lod`) of `mesh`; none for a mesh that is
    /// uploaded in several chunks, which is drawn in full.
    pub fn make(ctx: &GpuContext, mesh: &Mesh, levels: &[vena_mesh::lod::Level]) -> Result<Levels, RenderError> {
        let max = ctx.device.limits().max_buffer_size;
        if chunk_ranges(&GpuMesh::byte_sizes(mesh), mesh.triangles.len(), max).is_some() {
            return Ok(Levels(Vec::new()));
        }
        let buffers = scoped(ctx, "uploading the levels of detail", || {
            levels
                .iter()
                .map(|l| LevelBuffer {
                    indices: buffer(
                        ctx,
                        "level indices",
                        bytemuck::cast_slice(&l.triangles),
                        wgpu::BufferUsages::INDEX,
                    ),
                    triangles: l.triangles.len() as u32,
                    error: l.error,
                    groups: l.groups.clone(),
                })
                .collect()
        })?;
        Ok(Levels(buffers))
    }
}

/// A level of detail on the GPU: its own triangle indices into the mesh's one chunk.
pub(crate) struct LevelBuffer {
    pub indices: wgpu::Buffer,
    pub triangles: u32,
    /// How far it may depart from the model, in model units.
    pub error: f32,
    /// Each group's run of its triangles.
    pub groups: Vec<Range<u32>>,
}

/// A run of the mesh's triangles with buffers of its own: `VertexIn` location 0 (12-byte
/// positions), 1 (normals) and 2 (RGBA8 colours) in mesh.wgsl, and the triangles' indices into them.
pub(crate) struct Chunk {
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub colours: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    /// The value per vertex to colour by, once set.
    pub scalars: Option<wgpu::Buffer>,
    /// Which of the mesh's triangles these are.
    pub triangles: Range<u32>,
}

/// The triangle edges (each shared edge once) as line-list index buffers: made apart from the
/// mesh, so that a worker thread can make it while the mesh is drawn.
pub struct Wireframe {
    pieces: Vec<Piece>,
    count: u32,
}

/// Lines into one chunk's vertices.
pub(crate) struct Piece {
    pub chunk: usize,
    pub buffer: wgpu::Buffer,
    /// Which of the wireframe's lines these are.
    pub lines: Range<u32>,
}

/// How `triangles` triangles are cut into chunks whose buffers fit `max` bytes each, given the
/// whole mesh's buffer sizes: `None` when every buffer fits whole (no copies, no renumbering).
fn chunk_ranges(sizes: &[(&'static str, u64)], triangles: usize, max: u64) -> Option<Vec<Range<usize>>> {
    if sizes.iter().all(|&(_, bytes)| bytes <= max) {
        return None;
    }
    // A triangle brings at most three vertices (12 bytes each of positions and of normals) and
    // 12 bytes of indices; its edges take at most 24.
    let per = (max / 36).max(1) as usize;
    Some((0..triangles).step_by(per).map(|s| s..(s + per).min(triangles)).collect())
}

/// A chunk's own vertices, in order of first use, and its triangles numbered by them. `slot` is
/// `u32::MAX` for every vertex of the mesh, and is left so.
fn localise(triangles: &[[u32; 3]], slot: &mut [u32]) -> (Vec<u32>, Vec<[u32; 3]>) {
    let mut vertices = Vec::new();
    let local = triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                let s = &mut slot[v as usize];
                if *s == u32::MAX {
                    *s = vertices.len() as u32;
                    vertices.push(v);
                }
                *s
            })
        })
        .collect();
    for &v in &vertices {
        slot[v as usize] = u32::MAX;
    }
    (vertices, local)
}

/// Each shared edge once, from `triangles` over `vertices` vertices: the mesh crate's edge
/// numbering, the one subdivision uses.
fn unique_edges(vertices: usize, triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    vena_mesh::Topology::build_with_edges(vertices, triangles).1.ends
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
        let chunks = self.chunks.iter().flat_map(|c| [&c.positions, &c.normals, &c.colours, &c.indices]);
        let edges = self.edges.iter().flat_map(|e| e.pieces.iter().map(|p| &p.buffer));
        chunks.chain(edges).map(wgpu::Buffer::size).sum()
    }

    /// How many runs of triangles, each with buffers of its own, the mesh is drawn in.
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    pub(crate) fn chunks(&self) -> &[Chunk] {
        &self.chunks
    }

    /// Refuses, before any work, a mesh that no chunking can put on this device; its index count
    /// otherwise.
    pub fn check_fits(ctx: &GpuContext, mesh: &Mesh) -> Result<u32, RenderError> {
        let index_count = u32::try_from(mesh.triangles.len() * 3).map_err(|_| RenderError::TooLarge {
            what: "triangle indices",
            bytes: mesh.triangles.len() as u64 * 12,
            max: u64::from(u32::MAX),
        })?;
        let max = ctx.device.limits().max_buffer_size;
        if let Some(first) =
            chunk_ranges(&Self::byte_sizes(mesh), mesh.triangles.len(), max).and_then(|r| r.first().cloned())
        {
            // The worst case of a chunk: every triangle with vertices of its own.
            let n = first.len() as u64;
            for (what, bytes) in [("positions", 36 * n), ("triangle indices", 12 * n)] {
                ctx.check_buffer(what, bytes)?;
            }
        }
        Ok(index_count)
    }

    /// Uploads straight from the mesh's arrays (no interleaving copy) when each fits one buffer;
    /// a larger model goes in chunks of triangles with their own vertices, drawn one after the
    /// other. Refuses, before making anything, only what no chunking can fit.
    pub fn upload(ctx: &GpuContext, mesh: &Mesh) -> Result<GpuMesh, RenderError> {
        let index_count = Self::check_fits(ctx, mesh)?;
        let max = ctx.device.limits().max_buffer_size;
        let ranges = chunk_ranges(&Self::byte_sizes(mesh), mesh.triangles.len(), max);
        let computed;
        let normals = match &mesh.normals {
            Some(n) => n,
            None => {
                computed = vena_mesh::compute_normals(&mesh.positions, &mesh.triangles);
                &computed
            }
        };
        let colours: Vec<[u8; 4]> = match &mesh.colours {
            Some(c) => {
                c.iter().map(|c| [c[0], c[1], c[2], 1.0].map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)).collect()
            }
            None => vec![[255; 4]; mesh.positions.len().max(1)],
        };
        let chunk = |positions: &[[f32; 3]],
                     normals: &[[f32; 3]],
                     colours: &[[u8; 4]],
                     triangles: &[[u32; 3]],
                     range: Range<usize>| {
            Chunk {
                positions: buffer(ctx, "mesh positions", bytemuck::cast_slice(positions), wgpu::BufferUsages::VERTEX),
                normals: buffer(ctx, "mesh normals", bytemuck::cast_slice(normals), wgpu::BufferUsages::VERTEX),
                colours: buffer(ctx, "mesh colours", bytemuck::cast_slice(colours), wgpu::BufferUsages::VERTEX),
                indices: buffer(ctx, "mesh indices", bytemuck::cast_slice(triangles), wgpu::BufferUsages::INDEX),
                scalars: None,
                triangles: range.start as u32..range.end as u32,
            }
        };
        let chunks = scoped(ctx, "uploading the model", || match &ranges {
            None => vec![chunk(&mesh.positions, normals, &colours, &mesh.triangles[..], 0..mesh.triangles.len())],
            Some(ranges) => {
                let mut slot = vec![u32::MAX; mesh.positions.len()];
                ranges
                    .iter()
                    .map(|r| {
                        let (vertices, local) = localise(&mesh.triangles[r.clone()], &mut slot);
                        let c: Vec<[u8; 4]> = vertices.iter().map(|&v| colours[v as usize]).collect();
                        let pick = |a: &[[f32; 3]]| vertices.iter().map(|&v| a[v as usize]).collect::<Vec<_>>();
                        chunk(&pick(&mesh.positions), &pick(normals), &c, &local[..], r.clone())
                    })
                    .collect()
            }
        })?;
        let bounds = mesh.bounds();
        let sphere = (bounds.center(), bounds.size().length() * 0.5);
        Ok(GpuMesh {
            chunks,
            index_count,
            has_colours: mesh.colours.is_some(),
            has_scalars: false,
            closed: false,
            edges: None,
            levels: Vec::new(),
            sphere,
            groups: mesh.groups.iter().map(|g| g.triangles.clone()).collect(),
        })
    }

    /// Sets the value per vertex that [`crate::ColourBy`] colours the surface by (NaN: no value).
    /// Only a model in one chunk can be coloured; a larger one is refused with the reason.
    pub fn set_scalars(&mut self, ctx: &GpuContext, values: &[f32]) -> Result<(), RenderError> {
        let [chunk] = &mut self.chunks[..] else {
            return Err(RenderError::TooLarge { what: "colours by value", bytes: values.len() as u64 * 4, max: 0 });
        };
        let vertices = chunk.positions.size() / 12;
        if values.len() as u64 != vertices {
            return Err(RenderError::Device(format!("{} values for {vertices} vertices", values.len())));
        }
        chunk.scalars = Some(buffer(ctx, "mesh scalars", bytemuck::cast_slice(values), wgpu::BufferUsages::VERTEX));
        self.has_scalars = true;
        Ok(())
    }

    /// Makes and attaches the wireframe's edges on this thread (the command line and tests; the
    /// viewer makes them in a worker with [`Wireframe::make`]).
    pub fn prepare_wireframe(&mut self, ctx: &GpuContext, mesh: &Mesh) -> Result<(), RenderError> {
        if self.edges.is_none() {
            self.edges = Some(Wireframe::make(ctx, mesh)?);
        }
        Ok(())
    }

    /// Attaches levels of detail made by [`Levels::make`] for the mesh this was uploaded from. A
    /// model uploaded in several chunks keeps drawing in full.
    pub fn set_levels(&mut self, levels: Levels) {
        if self.chunks.len() == 1 {
            self.levels = levels.0;
        }
    }

    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// The triangles drawn at `level` (0: the model itself, `k`: its `k`th level of detail).
    pub fn triangles_at(&self, level: usize) -> u32 {
        match level {
            0 => self.index_count / 3,
            k => self.levels[k - 1].triangles,
        }
    }

    /// Gives the groups' runs of triangles when this mesh stands in for another (a coarse copy
    /// whose groups are not all there): one run per group of the model the styles are for.
    pub fn set_group_runs(&mut self, runs: Vec<Range<u32>>) {
        self.groups = runs;
    }

    /// Each group's run of the triangles drawn at `level`.
    pub fn group_runs(&self, level: usize) -> &[Range<u32>] {
        match self.level(level) {
            Some(l) => &l.groups,
            None => &self.groups,
        }
    }

    pub(crate) fn level(&self, level: usize) -> Option<&LevelBuffer> {
        level.checked_sub(1).and_then(|k| self.levels.get(k))
    }

    /// The coarsest level (0: the model itself) whose error, seen by `camera` through a picture
    /// `height` pixels high with the model placed by `model`, is at most `max_pixels` pixels
    /// anywhere on the model: measured at the model's nearest point, where a model unit looks largest.
    pub fn level_for(
        &self,
        model: glam::Mat4,
        camera: &vena_camera::FrameCamera,
        height: u32,
        max_pixels: f32,
    ) -> usize {
        let scale = model
            .x_axis
            .truncate()
            .length()
            .max(model.y_axis.truncate().length())
            .max(model.z_axis.truncate().length());
        let centre = camera.view.transform_point3(model.transform_point3(self.sphere.0));
        let radius = self.sphere.1 * scale;
        let focal = camera.projection.y_axis.y * height as f32 * 0.5;
        // Model units per pixel at the nearest point (perspective) or anywhere (orthographic).
        let per_pixel = if camera.orthographic {
            1.0 / focal
        } else {
            let nearest = -centre.z - radius;
            if nearest <= 0.0 {
                return 0;
            }
            nearest / focal
        };
        let allowed = max_pixels * per_pixel / scale.max(f32::MIN_POSITIVE);
        self.levels.iter().rposition(|l| l.error <= allowed).map_or(0, |k| k + 1)
    }

    pub fn set_wireframe(&mut self, wireframe: Wireframe) {
        self.edges = Some(wireframe);
    }

    pub fn has_wireframe(&self) -> bool {
        self.edges.is_some()
    }

    /// The wireframe's pieces and line count, once prepared.
    pub(crate) fn edges(&self) -> Option<(&[Piece], u32)> {
        self.edges.as_ref().map(|w| (&w.pieces[..], w.count / 2))
    }
}

impl Wireframe {
    /// The edges of `mesh` (the mesh a [`GpuMesh`] was uploaded from, on the same device: the
    /// chunks are cut the same way), on the GPU.
    pub fn make(ctx: &GpuContext, mesh: &Mesh) -> Result<Wireframe, RenderError> {
        let max = ctx.device.limits().max_buffer_size;
        // Each piece's chunk and its edges (numbered by that chunk's vertices).
        let lists: Vec<(usize, Vec<[u32; 2]>)> =
            match chunk_ranges(&GpuMesh::byte_sizes(mesh), mesh.triangles.len(), max) {
                None => {
                    let edges = unique_edges(mesh.positions.len(), &mesh.triangles);
                    let per = (max / 8).max(1) as usize;
                    if edges.len() <= per {
                        vec![(0, edges)]
                    } else {
                        edges.chunks(per).map(|e| (0, e.to_vec())).collect()
                    }
                }
                Some(ranges) => {
                    let mut slot = vec![u32::MAX; mesh.positions.len()];
                    let local = |r: &Range<usize>| localise(&mesh.triangles[r.clone()], &mut slot);
                    ranges.iter().map(local).map(|(v, t)| unique_edges(v.len(), &t)).enumerate().collect()
                }
            };
        let total: usize = lists.iter().map(|(_, e)| e.len()).sum();
        let count = u32::try_from(total * 2).map_err(|_| RenderError::TooLarge {
            what: "wireframe edges",
            bytes: total as u64 * 8,
            max: u64::from(u32::MAX),
        })?;
        for (_, edges) in &lists {
            ctx.check_buffer("wireframe edges", edges.len() as u64 * 8)?;
        }
        let pieces = scoped(ctx, "making the wireframe", || {
            let mut first = 0u32;
            lists
                .iter()
                .map(|(chunk, edges)| {
                    let bytes: &[u8] = if edges.is_empty() { &[0; 8] } else { bytemuck::cast_slice(edges) };
                    let lines = first..first + edges.len() as u32;
                    first = lines.end;
                    Piece { chunk: *chunk, buffer: buffer(ctx, "mesh edges", bytes, wgpu::BufferUsages::INDEX), lines }
                })
                .collect()
        })?;
        Ok(Wireframe { pieces, count })
    }
}

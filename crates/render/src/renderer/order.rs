//! The order a picture's triangles are drawn in: the group styles become uniform blocks and runs
//! of triangles (opaque, then transparent, then hidden, never drawn), a part of the picture
//! takes its pieces of those runs, and the pieces are drawn chunk by chunk (or from a level of
//! detail's indices).

use std::ops::Range;

use super::uniforms::linear4;
use crate::GpuMesh;
use crate::gpu_types::Uniforms;
use crate::options::RenderOptions;

/// Whether a run is drawn, and in which pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Kind {
    Opaque,
    Transparent,
    Hidden,
}

/// A run of the triangles drawn with one uniform block (`slot`).
#[derive(Debug, Clone)]
pub(super) struct Run {
    pub triangles: Range<u32>,
    pub slot: u32,
    pub kind: Kind,
}

/// Part of a run that one part of a picture draws.
pub(super) struct Piece {
    pub triangles: Range<u32>,
    pub slot: u32,
    pub transparent: bool,
}

/// The part of `wanted` (of the whole mesh's triangles or lines) that lies in `held` (a chunk's
/// or piece's), counted from the start of `held`.
pub(super) fn overlap(wanted: &Range<u32>, held: &Range<u32>) -> Option<Range<u32>> {
    let (start, end) = (wanted.start.max(held.start), wanted.end.min(held.end));
    (start < end).then(|| start - held.start..end - held.start)
}

/// The uniform blocks and the runs of triangles of a picture, in the order its parts draw them:
/// the opaque groups, then the transparent ones (which must come after every opaque surface that
/// may hide them), then the hidden ones, which are never drawn. Without group styles, the whole
/// model is one run.
pub(super) fn draw_order(
    base: Uniforms,
    runs: &[Range<u32>],
    total: u32,
    options: &RenderOptions,
) -> (Vec<Uniforms>, Vec<Run>) {
    let mut blocks = vec![base];
    let styled = !options.groups.is_empty() && !runs.is_empty();
    let whole = 0..total;
    let runs = if styled { runs } else { std::slice::from_ref(&whole) };
    let mut order: Vec<Run> = runs
        .iter()
        .enumerate()
        .map(|(k, run)| {
            let style = if styled { options.groups.get(k).copied().unwrap_or_default() } else { Default::default() };
            let opacity = (style.opacity * options.opacity).clamp(0.0, 1.0);
            let kind = if !style.visible || opacity <= 0.0 {
                Kind::Hidden
            } else if opacity < 1.0 {
                Kind::Transparent
            } else {
                Kind::Opaque
            };
            let slot = if style.colour.is_some() || kind == Kind::Transparent {
                let [r, g, b, _] = style.colour.map_or(base.colour, linear4);
                blocks.push(Uniforms { colour: [r, g, b, opacity], ..base });
                blocks.len() as u32 - 1
            } else {
                0
            };
            Run { triangles: run.clone(), slot, kind }
        })
        .collect();
    order.sort_by_key(|r| r.kind);
    (blocks, order)
}

/// What of `order` the `range`th triangles of the picture (counted in that order) are.
pub(super) fn pieces_of(order: &[Run], range: &Range<u32>) -> Vec<Piece> {
    let mut at = 0u32;
    let mut out = Vec::new();
    for run in order {
        let len = run.triangles.end - run.triangles.start;
        let (start, end) = (range.start.max(at), range.end.min(at + len));
        if start < end && run.kind != Kind::Hidden {
            let s = run.triangles.start + (start - at);
            let triangles = s..s + (end - start);
            out.push(Piece { triangles, slot: run.slot, transparent: run.kind == Kind::Transparent });
        }
        at += len;
    }
    out
}

/// Draws `pieces` of `mesh` at `level` with the pipeline set: each chunk's own triangles, or a
/// level of detail's over the one chunk's vertices.
pub(super) fn draw_pieces<'a>(
    pass: &mut wgpu::RenderPass<'_>,
    mesh: &GpuMesh,
    level: usize,
    pieces: impl Iterator<Item = &'a Piece>,
    bind_group: &wgpu::BindGroup,
    stride: u32,
) {
    let mut bound = 0;
    for piece in pieces {
        let draws: Vec<(&crate::gpu_mesh::Chunk, &wgpu::Buffer, Range<u32>)> = match mesh.level(level) {
            Some(simpler) => vec![(&mesh.chunks()[0], &simpler.indices, piece.triangles.clone())],
            None => mesh
                .chunks()
                .iter()
                .filter_map(|c| overlap(&piece.triangles, &c.triangles).map(|r| (c, &c.indices, r)))
                .collect(),
        };
        if piece.slot != bound {
            pass.set_bind_group(0, bind_group, &[piece.slot * stride]);
            bound = piece.slot;
        }
        for (chunk, indices, r) in draws {
            pass.set_vertex_buffer(0, chunk.positions.slice(..));
            pass.set_vertex_buffer(1, chunk.normals.slice(..));
            pass.set_vertex_buffer(2, chunk.colours.slice(..));
            // Without values the colours stand in (same stride); the shader ignores them.
            pass.set_vertex_buffer(3, chunk.scalars.as_ref().unwrap_or(&chunk.colours).slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(r.start * 3..r.end * 3, 0, 0..1);
        }
    }
    if bound != 0 {
        pass.set_bind_group(0, bind_group, &[0]);
    }
}

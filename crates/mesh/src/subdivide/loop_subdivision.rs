//! Loop subdivision (Loop 1987) with Loop's own β: a smooth vertex of valence n moves to
//! (1 − nβ)·P + β·Σ neighbours, β = (5/8 − (3/8 + ¼·cos(2π/n))²)/n; a smooth edge's new point is
//! ⅜·(a + b) + ⅛·(c + d), c and d the corners across it. Four triangles per triangle.

use glam::Vec3;
use rayon::prelude::*;

use super::{Creases, across, crease_rule, gather_rings};
use crate::mesh::Mesh;
use crate::topology::{Edges, Topology};

/// Loop's β for a smooth vertex of valence `n`.
pub fn beta(n: u32) -> f32 {
    let n = n as f32;
    let c = 0.375 + 0.25 * (std::f32::consts::TAU / n).cos();
    (0.625 - c * c) / n
}

pub(super) fn level(
    mesh: &Mesh,
    topology: &Topology,
    edges: &Edges,
    creases: &Creases,
) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let p = |v: u32| Vec3::from(mesh.positions[v as usize]);
    let v_count = mesh.positions.len();
    let rings = gather_rings(mesh, edges, creases, |h| (p(mesh.triangles[h / 3][(h + 1) % 3]), Vec3::ZERO));
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(v_count + edges.count());
    positions.par_extend(rings.par_iter().enumerate().map(|(v, ring)| {
        let pv = p(v as u32);
        let moved = crease_rule(pv, ring).unwrap_or_else(|| {
            if ring.valence < 3 {
                return pv;
            }
            let b = beta(ring.valence);
            pv * (1.0 - ring.valence as f32 * b) + ring.sum * b
        });
        moved.to_array()
    }));
    drop(rings);
    positions.par_extend(edges.ends.par_iter().enumerate().map(|(e, &[a, b])| {
        if creases.crease[e] {
            return ((p(a) + p(b)) * 0.5).to_array();
        }
        let h = edges.first_half[e] as usize;
        let o = topology.opposite[h] as usize;
        ((p(a) + p(b)) * 0.375 + (p(across(mesh, h)) + p(across(mesh, o))) * 0.125).to_array()
    }));
    let base = v_count as u32;
    let mut triangles = vec![[0u32; 3]; mesh.triangles.len() * 4];
    triangles.par_chunks_mut(4).enumerate().with_min_len(1 << 12).for_each(|(t, out)| {
        let [a, b, c] = mesh.triangles[t];
        let e = |i: usize| base + edges.of_half_edge[3 * t + i];
        let (ab, bc, ca) = (e(0), e(1), e(2));
        out[0] = [a, ab, ca];
        out[1] = [ab, b, bc];
        out[2] = [ca, bc, c];
        out[3] = [ab, bc, ca];
    });
    (positions, triangles)
}

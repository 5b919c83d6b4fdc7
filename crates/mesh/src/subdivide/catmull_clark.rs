//! The original scheme (SPEC §2.2a), a Catmull–Clark variant on triangles. Face point F: the mean
//! of the triangle's corners. Edge point E: the mean of the edge's two ends and the face points of
//! its two triangles. A smooth vertex P with n edges and n faces moves to
//! (F_avg + 2·E_avg + (n − 3)·P) / n, F_avg the mean of its faces' points and E_avg the mean of the
//! edge points around it (the original's rule) or of the edge midpoints (the textbook rule). Each
//! triangle becomes six: corner, edge point, face point, in the parent's winding.

use glam::Vec3;
use rayon::prelude::*;

use super::{Creases, VertexRule, crease_rule, gather_rings};
use crate::mesh::Mesh;
use crate::topology::{Edges, Topology};

pub(super) fn level(
    mesh: &Mesh,
    topology: &Topology,
    edges: &Edges,
    creases: &Creases,
    rule: VertexRule,
) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let p = |v: u32| Vec3::from(mesh.positions[v as usize]);
    let v_count = mesh.positions.len();
    let face: Vec<Vec3> = mesh.triangles.par_iter().map(|t| (p(t[0]) + p(t[1]) + p(t[2])) / 3.0).collect();
    let edge_point: Vec<Vec3> = edges
        .ends
        .par_iter()
        .enumerate()
        .map(|(e, &[a, b])| {
            if creases.crease[e] {
                return (p(a) + p(b)) * 0.5;
            }
            let h = edges.first_half[e] as usize;
            let o = topology.opposite[h] as usize;
            (p(a) + p(b) + face[h / 3] + face[o / 3]) * 0.25
        })
        .collect();
    // Around each vertex: the edge points (or midpoints) and face points of the half-edges leaving it.
    let rings = gather_rings(mesh, edges, creases, |h| {
        let e = edges.of_half_edge[h] as usize;
        let around = match rule {
            VertexRule::Original => edge_point[e],
            VertexRule::Textbook => {
                let [a, b] = edges.ends[e];
                (p(a) + p(b)) * 0.5
            }
        };
        (around, face[h / 3])
    });
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(v_count + edges.count() + mesh.triangles.len());
    positions.par_extend(rings.par_iter().enumerate().map(|(v, ring)| {
        let pv = p(v as u32);
        let moved = crease_rule(pv, ring).unwrap_or_else(|| {
            let n = ring.valence as f32;
            if ring.valence < 3 {
                return pv;
            }
            let (e_avg, f_avg) = (ring.sum / n, ring.sum2 / n);
            (f_avg + 2.0 * e_avg + (n - 3.0) * pv) / n
        });
        moved.to_array()
    }));
    drop(rings);
    positions.par_extend(edge_point.par_iter().map(|e| e.to_array()));
    positions.par_extend(face.par_iter().map(|f| f.to_array()));
    let edge_base = v_count as u32;
    let face_base = (v_count + edges.count()) as u32;
    let mut triangles = vec![[0u32; 3]; mesh.triangles.len() * 6];
    triangles.par_chunks_mut(6).enumerate().with_min_len(1 << 12).for_each(|(t, out)| {
        let [a, b, c] = mesh.triangles[t];
        let e = |i: usize| edge_base + edges.of_half_edge[3 * t + i];
        let (ab, bc, ca) = (e(0), e(1), e(2));
        let f = face_base + t as u32;
        out[0] = [a, ab, f];
        out[1] = [ab, b, f];
        out[2] = [b, bc, f];
        out[3] = [bc, c, f];
        out[4] = [c, ca, f];
        out[5] = [ca, a, f];
    });
    (positions, triangles)
}

//! Vertex normals (SPEC §2.1): each triangle adds its unnormalised `AB × AC` to its three corners,
//! so larger triangles weigh more, and each vertex's sum is normalised at the end.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Area-weighted vertex normals, unit length or exactly zero (isolated vertices, vertices whose
/// triangles are all degenerate or cancel out). Never NaN, whatever the coordinates.
pub fn compute_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    normals_and::<true, false>(positions, triangles).0.unwrap_or_default()
}

/// The signed volume enclosed by the triangles as they are wound (six times it), measured from
/// `origin`, a point inside the model's box that keeps the sum well conditioned. Orientation
/// needs it of a surface that is one patch; the normals' pass reads the same corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WoundVolume {
    pub origin: DVec3,
    pub six_times: f64,
}

/// What the normals' pass finds of the triangles as wound: their volume, and the vertices where
/// the winding does not close up (an open end's rim, an edge wound twice the same way or shared
/// by three triangles), found without matching edges: each half-edge `a → b` adds a hash of `b`
/// at `a` and takes one of `a` from `b`, so every vertex whose edges all pair up sums to zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Winding {
    pub volume: WoundVolume,
    /// In ascending order; none for a closed, consistently wound surface.
    pub open_vertices: Vec<u32>,
}

/// [`compute_normals`], and the [`Winding`] in the same pass over the triangles.
pub fn compute_normals_and_winding(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> (Vec<[f32; 3]>, Winding) {
    let (normals, winding) = normals_and::<true, true>(positions, triangles);
    (normals.unwrap_or_default(), winding.expect("measured"))
}

/// The [`Winding`] alone, for a mesh whose normals come from its file.
pub fn winding(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Winding {
    normals_and::<false, true>(positions, triangles).1.expect("measured")
}

/// A vertex's hash for [`Winding`]: mixed (murmur3's finaliser), so that sums over different
/// neighbours cancel only by a 1 in 2³² chance.
#[inline]
fn mix(v: u32) -> u32 {
    let mut h = v ^ 0x9e37_79b9;
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

fn normals_and<const NORMALS: bool, const WINDING: bool>(
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> (Option<Vec<[f32; 3]>>, Option<Winding>) {
    let n = positions.len();
    let origin = if WINDING { crate::orient::inner_point(positions, triangles) } else { DVec3::ZERO };
    // Each worker sums its share of triangles into private arrays; the arrays are then added.
    // On few cores this beats both atomics and a gather over a vertex → triangle table.
    let parts = rayon::current_num_threads().clamp(1, 8).min(triangles.len() / 100_000 + 1);
    let part_len = triangles.len().div_ceil(parts).max(1);
    type Part = (Vec<Vec3>, Vec<u32>, f64);
    let mut sums: Vec<Part> = triangles
        .par_chunks(part_len)
        .map(|part| {
            let mut acc = if NORMALS { vec![Vec3::ZERO; n] } else { Vec::new() };
            let mut hash = if WINDING { vec![0u32; n] } else { Vec::new() };
            let mut volume = 0.0f64;
            let o = origin.as_vec3();
            for t in part {
                // (A − O) · (AB × AC) is six times the cone from O, so the normal's weight
                // serves the volume too (in f64 only for coordinates too large for f32).
                let (w, exact) = face_weight(positions, t);
                if NORMALS {
                    for &v in t {
                        acc[v as usize] += w;
                    }
                }
                if WINDING {
                    let [a, b, c] = t.map(mix);
                    hash[t[0] as usize] = hash[t[0] as usize].wrapping_add(b.wrapping_sub(c));
                    hash[t[1] as usize] = hash[t[1] as usize].wrapping_add(c.wrapping_sub(a));
                    hash[t[2] as usize] = hash[t[2] as usize].wrapping_add(a.wrapping_sub(b));
                    let six = (Vec3::from(positions[t[0] as usize]) - o).dot(w);
                    volume += if exact && six.is_finite() {
                        f64::from(six)
                    } else {
                        let p = |v: u32| DVec3::from(positions[v as usize].map(f64::from)) - origin;
                        p(t[0]).dot(p(t[1]).cross(p(t[2])))
                    };
                }
            }
            (acc, hash, volume)
        })
        .collect();
    let six_times: f64 = sums.iter().map(|s| s.2).sum();
    let (mut total, mut total_hash, _) = sums.pop().unwrap_or_else(|| {
        (if NORMALS { vec![Vec3::ZERO; n] } else { Vec::new() }, if WINDING { vec![0; n] } else { Vec::new() }, 0.0)
    });
    const CHUNK: usize = 64 * 1024;
    if NORMALS {
        total.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
            let base = c * CHUNK;
            for (k, s) in out.iter_mut().enumerate() {
                let mut sum = *s;
                for other in &sums {
                    sum += other.0[base + k];
                }
                *s = normalize_or_zero(sum);
            }
        });
    }
    let winding = WINDING.then(|| {
        let open: Vec<Vec<u32>> = total_hash
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, out)| {
                let base = c * CHUNK;
                let mut open = Vec::new();
                for (k, h) in out.iter_mut().enumerate() {
                    let sum = sums.iter().fold(*h, |s, other| s.wrapping_add(other.1[base + k]));
                    if sum != 0 {
                        open.push((base + k) as u32);
                    }
                }
                open
            })
            .collect();
        Winding { volume: WoundVolume { origin, six_times }, open_vertices: open.concat() }
    });
    // Vec3 and [f32; 3] share a layout, so this reuses the allocation.
    (NORMALS.then(|| total.into_iter().map(|v| v.to_array()).collect()), winding)
}

/// The triangle's `AB × AC`, finite even for absurdly large coordinates (then scaled down, and
/// not exact: the flag).
#[inline(always)]
fn face_weight(positions: &[[f32; 3]], t: &[u32; 3]) -> (Vec3, bool) {
    let a = Vec3::from(positions[t[0] as usize]);
    let b = Vec3::from(positions[t[1] as usize]);
    let c = Vec3::from(positions[t[2] as usize]);
    let n = (b - a).cross(c - a);
    if n.is_finite() {
        return (n, true);
    }
    let n = (b.as_dvec3() - a.as_dvec3()).cross(c.as_dvec3() - a.as_dvec3());
    (scale_into_f32(n), false)
}

fn scale_into_f32(n: DVec3) -> Vec3 {
    let m = n.abs().max_element();
    if !m.is_finite() || m == 0.0 { Vec3::ZERO } else { (n / m * f64::from(f32::MAX) * 1e-3).as_vec3() }
}

/// `v / |v|`, or zero when `v` has no usable direction. A squared length that overflows or is
/// sub-normal (which loses digits and gives a vector that is not unit) is avoided by scaling by
/// the largest component first; the common case divides once.
#[inline]
pub fn normalize_or_zero(v: Vec3) -> Vec3 {
    let squared = v.length_squared();
    if squared.is_finite() && squared >= f32::MIN_POSITIVE {
        return v / squared.sqrt();
    }
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return Vec3::ZERO;
    }
    let w = v / m;
    let u = w / w.length();
    if u.is_finite() { u } else { Vec3::ZERO }
}

//! Vertex normals (SPEC §2.1): each triangle adds its unnormalised `AB × AC` to its three corners,
//! so larger triangles weigh more, and each vertex's sum is normalised at the end.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Area-weighted vertex normals, unit length or exactly zero (isolated vertices, vertices whose
/// triangles are all degenerate or cancel out). Never NaN, whatever the coordinates.
pub fn compute_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    normals_and::<false>(positions, triangles).0
}

/// The signed volume enclosed by the triangles as they are wound (six times it), measured from
/// `origin`, a point inside the model's box that keeps the sum well conditioned. Orientation
/// needs it of a surface that is one patch; the normals' pass reads the same corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WoundVolume {
    pub origin: DVec3,
    pub six_times: f64,
}

/// [`compute_normals`], and the [`WoundVolume`] in the same pass over the triangles.
pub fn compute_normals_and_volume(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> (Vec<[f32; 3]>, WoundVolume) {
    let (normals, origin, six_times) = normals_and::<true>(positions, triangles);
    (normals, WoundVolume { origin, six_times })
}

fn normals_and<const VOLUME: bool>(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> (Vec<[f32; 3]>, DVec3, f64) {
    let n = positions.len();
    let origin = if VOLUME { crate::orient::inner_point(positions, triangles) } else { DVec3::ZERO };
    // Each worker sums its share of triangles into a private array; the arrays are then added.
    // On few cores this beats both atomics and a gather over a vertex → triangle table.
    let parts = rayon::current_num_threads().clamp(1, 8).min(triangles.len() / 100_000 + 1);
    let part_len = triangles.len().div_ceil(parts).max(1);
    let (mut sums, volumes): (Vec<Vec<Vec3>>, Vec<f64>) = triangles
        .par_chunks(part_len)
        .map(|part| {
            let mut acc = vec![Vec3::ZERO; n];
            let mut volume = 0.0f64;
            for t in part {
                let w = face_weight(positions, t);
                for &v in t {
                    acc[v as usize] += w;
                }
                if VOLUME {
                    let p = |v: u32| DVec3::from(positions[v as usize].map(f64::from)) - origin;
                    volume += p(t[0]).dot(p(t[1]).cross(p(t[2])));
                }
            }
            (acc, volume)
        })
        .unzip();
    let mut total = sums.pop().unwrap_or_else(|| vec![Vec3::ZERO; n]);
    let others = &sums;
    total.par_chunks_mut(64 * 1024).enumerate().for_each(|(c, out)| {
        let base = c * 64 * 1024;
        for (k, s) in out.iter_mut().enumerate() {
            let mut sum = *s;
            for other in others {
                sum += other[base + k];
            }
            *s = normalize_or_zero(sum);
        }
    });
    // Vec3 and [f32; 3] share a layout, so this reuses the allocation.
    (total.into_iter().map(|v| v.to_array()).collect(), origin, volumes.iter().sum())
}

/// The triangle's `AB × AC`, finite even for absurdly large coordinates (then scaled down).
#[inline]
fn face_weight(positions: &[[f32; 3]], t: &[u32; 3]) -> Vec3 {
    let a = Vec3::from(positions[t[0] as usize]);
    let b = Vec3::from(positions[t[1] as usize]);
    let c = Vec3::from(positions[t[2] as usize]);
    let n = (b - a).cross(c - a);
    if n.is_finite() {
        return n;
    }
    let n = (b.as_dvec3() - a.as_dvec3()).cross(c.as_dvec3() - a.as_dvec3());
    scale_into_f32(n)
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

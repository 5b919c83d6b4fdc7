//! The loop a plane cuts through a surface, walked from one triangle to the next across the edges
//! the plane crosses: its cost is the loop's length, not the mesh's size. Centreline refinement
//! (the section's area) and measuring (diameters) both walk it.

use glam::Vec3;

use crate::topology::{BOUNDARY, NON_MANIFOLD};

/// Why there is no closed loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoLoop {
    /// The plane does not cross the starting triangle (it only touches it, or misses).
    Touches,
    /// The loop runs into an open or non-manifold edge, or does not close.
    Open,
}

/// The points where the plane through `p` across `normal` cuts the edges of the loop of triangles
/// through `start`, in order; `opposite` is the topology's opposite half-edge of each half-edge.
pub fn plane_loop(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    opposite: &[u32],
    p: Vec3,
    normal: Vec3,
    start: u32,
) -> Result<Vec<Vec3>, NoLoop> {
    let side = |v: u32| (positions[v as usize] - p).dot(normal) >= 0.0;
    let point = |a: u32, b: u32| {
        let (a, b) = (a.min(b), a.max(b));
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        let (sa, sb) = ((pa - p).dot(normal), (pb - p).dot(normal));
        pa.lerp(pb, if sa != sb { sa / (sa - sb) } else { 0.5 })
    };
    // The two half-edges of triangle `t` the plane crosses, if exactly two.
    let crossing = |t: u32| -> Option<[u32; 2]> {
        let tri = triangles[t as usize];
        let mut out = [0; 2];
        let mut n = 0;
        for k in 0..3 {
            if side(tri[k]) != side(tri[(k + 1) % 3]) {
                if n < 2 {
                    out[n] = 3 * t + k as u32;
                }
                n += 1;
            }
        }
        (n == 2).then_some(out)
    };
    let ends = |h: u32| {
        let tri = triangles[h as usize / 3];
        (tri[h as usize % 3], tri[(h as usize % 3 + 1) % 3])
    };
    let [h0, mut out] = crossing(start).ok_or(NoLoop::Touches)?;
    let (a, b) = ends(h0);
    let mut ring = vec![point(a, b)];
    for _ in 0..triangles.len() {
        let (a, b) = ends(out);
        ring.push(point(a, b));
        let across = opposite[out as usize];
        if across == BOUNDARY || across == NON_MANIFOLD {
            return Err(NoLoop::Open);
        }
        if across == h0 {
            ring.pop(); // back at the first edge
            return if ring.len() >= 3 { Ok(ring) } else { Err(NoLoop::Open) };
        }
        out = match crossing(across / 3) {
            Some([x, y]) if x == across => y,
            Some([x, y]) if y == across => x,
            _ => return Err(NoLoop::Open),
        };
    }
    Err(NoLoop::Open)
}

/// Whether a closed loop, given in plane coordinates about a point, goes around that point: a ray
/// from it crosses the loop an odd number of times.
pub fn goes_around_origin(flat: &[[f64; 2]]) -> bool {
    let mut inside = false;
    for k in 0..flat.len() {
        let (a, b) = (flat[k], flat[(k + 1) % flat.len()]);
        if (a[1] > 0.0) != (b[1] > 0.0) && 0.0 < a[0] - a[1] * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

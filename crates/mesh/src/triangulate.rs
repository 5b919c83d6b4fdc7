//! Triangulating polygon faces in their own plane: a fan when the polygon is convex (the result other
//! readers give, so files compare equal), ear clipping (the `earcut` crate) when it is concave, and a
//! fan again for polygons that keep revisiting their own corners (not simple polygons at all, on
//! which ear clipping can take quadratic time).

use glam::DVec3;

/// How a polygon was split.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    Convex,
    Concave,
    /// It revisits its corners more than a bridge between holes would: split as a fan.
    Degenerate,
}

/// Writes the `corners.len() - 2` triangles of a polygon into `out`.
pub fn triangulate_polygon(positions: &[[f32; 3]], corners: &[u32], out: &mut [[u32; 3]]) -> Split {
    debug_assert_eq!(out.len() + 2, corners.len());
    let n = corners.len();
    if n > 8 && revisits(corners) > 2 + n / 16 {
        fan(corners, out);
        return Split::Degenerate;
    }
    let p = |i: usize| DVec3::from(positions[corners[i] as usize].map(f64::from));
    // Newell's normal: robust for non-planar and nearly degenerate polygons.
    let mut normal = DVec3::ZERO;
    for i in 0..n {
        let (a, b) = (p(i), p((i + 1) % n));
        normal += DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    let projected = project(&normal, n, p);
    let convex = match &projected {
        None => true,
        Some(pts) => is_convex(pts),
    };
    if !convex
        && let Some(pts) = projected
        && ear_clip(&pts, corners, out)
    {
        return Split::Concave;
    }
    fan(corners, out);
    if convex { Split::Convex } else { Split::Degenerate }
}

/// How many corners repeat an earlier corner's vertex.
fn revisits(corners: &[u32]) -> usize {
    let mut sorted = corners.to_vec();
    sorted.sort_unstable();
    sorted.windows(2).filter(|w| w[0] == w[1]).count()
}

fn fan(corners: &[u32], out: &mut [[u32; 3]]) {
    for (k, t) in out.iter_mut().enumerate() {
        *t = [corners[0], corners[k + 1], corners[k + 2]];
    }
}

/// The polygon in 2D, dropping the normal's largest axis and keeping it counter-clockwise.
fn project(normal: &DVec3, n: usize, p: impl Fn(usize) -> DVec3) -> Option<Vec<[f64; 2]>> {
    let a = normal.abs();
    if a.max_element().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !a.is_finite() {
        return None;
    }
    let (axis, sign) = if a.x >= a.y && a.x >= a.z {
        (0, normal.x)
    } else if a.y >= a.z {
        (1, normal.y)
    } else {
        (2, normal.z)
    };
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    Some(
        (0..n)
            .map(|i| {
                let q = p(i).to_array();
                if sign >= 0.0 { [q[u], q[v]] } else { [q[v], q[u]] }
            })
            .collect(),
    )
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Every turn of a counter-clockwise polygon goes left (collinear corners allowed).
fn is_convex(pts: &[[f64; 2]]) -> bool {
    let n = pts.len();
    let scale = pts.iter().fold(0.0f64, |m, q| m.max(q[0].abs()).max(q[1].abs())).max(f64::MIN_POSITIVE);
    let eps = 1e-12 * scale * scale;
    (0..n).all(|i| cross(pts[i], pts[(i + 1) % n], pts[(i + 2) % n]) >= -eps)
}

/// Ear clipping; false when the polygon is too degenerate to give `n - 2` triangles.
fn ear_clip(pts: &[[f64; 2]], corners: &[u32], out: &mut [[u32; 3]]) -> bool {
    let mut triangles: Vec<u32> = Vec::with_capacity(out.len() * 3);
    earcut::Earcut::new().earcut(pts.iter().copied(), &[] as &[u32], &mut triangles);
    if triangles.len() != out.len() * 3 {
        return false;
    }
    for (t, tri) in out.iter_mut().zip(triangles.chunks_exact(3)) {
        let (i, j, k) = (tri[0] as usize, tri[1] as usize, tri[2] as usize);
        // Keep the polygon's winding: counter-clockwise in the projection.
        *t = if cross(pts[i], pts[j], pts[k]) >= 0.0 {
            [corners[i], corners[j], corners[k]]
        } else {
            [corners[i], corners[k], corners[j]]
        };
    }
    true
}

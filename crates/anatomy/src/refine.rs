//! From voxel staircases to centrelines: smoothing, centring on the surface's exact distance
//! ridge in the plane across the vessel, and resampling at a step of a fraction of the radius.

use glam::Vec3;

use crate::surface::Surface;

/// Points at equal arc-length steps of about `step(point)` along `points`, keeping both ends.
pub(crate) fn resample(points: &[Vec3], step: impl Fn(Vec3) -> f32) -> Vec<Vec3> {
    if points.len() < 2 {
        return points.to_vec();
    }
    let mut cumulative = vec![0.0f32];
    for w in points.windows(2) {
        cumulative.push(cumulative.last().copied().unwrap_or(0.0) + (w[1] - w[0]).length());
    }
    let total = *cumulative.last().unwrap_or(&0.0);
    if total <= 0.0 {
        return vec![points[0], points[points.len() - 1]];
    }
    let at = |s: f32| {
        let k = cumulative.partition_point(|&c| c <= s).clamp(1, points.len() - 1);
        let (s0, s1) = (cumulative[k - 1], cumulative[k]);
        let t = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        points[k - 1].lerp(points[k], t.clamp(0.0, 1.0))
    };
    let mut stations = vec![0.0f32];
    let mut s = 0.0;
    loop {
        let h = step(at(s)).max(total * 1e-4);
        s += h;
        if s >= total - 0.5 * h {
            break;
        }
        stations.push(s);
        if stations.len() > 1_000_000 {
            break;
        }
    }
    // Spread the last shortfall over all steps, so the spacing has no odd last gap.
    let last = *stations.last().unwrap_or(&0.0);
    let n = stations.len();
    let scale = if n > 1 && last > 0.0 { total * (n as f32 - 1.0) / n as f32 / last } else { 1.0 };
    let mut out: Vec<Vec3> = stations.iter().map(|&s| at((s * scale).min(total))).collect();
    out.push(points[points.len() - 1]);
    out
}

/// The line with its last stretch (within 1.5 radii of its end, where the wall closes in) replaced
/// by a straight run along its direction before that stretch, to where that meets the wall.
pub(crate) fn reach_wall(surface: &Surface, points: &[Vec3]) -> Vec<Vec3> {
    let n = points.len();
    if n < 3 {
        return points.to_vec();
    }
    let mut along = 0.0;
    let mut k = n - 1;
    while k > 1 {
        along += (points[k] - points[k - 1]).length();
        k -= 1;
        if along >= 1.5 * surface.distance(points[k]) {
            break;
        }
    }
    let back = k.saturating_sub(3);
    let dir = (points[k] - points[back]).normalize_or_zero();
    match surface.ray(points[k], dir) {
        Some(t) if dir != Vec3::ZERO => {
            let mut out = points[..=k].to_vec();
            out.push(points[k] + dir * t);
            out
        }
        _ => points.to_vec(),
    }
}

/// Laplacian smoothing with both ends fixed.
pub(crate) fn smooth(points: &mut [Vec3], iterations: usize, weight: f32) {
    let n = points.len();
    if n < 3 {
        return;
    }
    let mut next = points.to_vec();
    for _ in 0..iterations {
        for i in 1..n - 1 {
            next[i] = points[i].lerp((points[i - 1] + points[i + 1]) * 0.5, weight);
        }
        points[1..n - 1].copy_from_slice(&next[1..n - 1]);
    }
}

/// The unit tangent at each point (central differences).
pub(crate) fn tangents(points: &[Vec3]) -> Vec<Vec3> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i.saturating_sub(1)], points[(i + 1).min(n - 1)]);
            (b - a).normalize_or_zero()
        })
        .collect()
}

/// Moves `p` within the plane across `tangent` (or freely, when the tangent is zero) up the
/// distance to the wall, to where it is largest nearby: the centre of the largest inscribed circle
/// (or sphere). It moves at most `reach`, so that it does not leave its vessel for a wider one.
pub(crate) fn centre(surface: &Surface, p: Vec3, tangent: Vec3, reach: f32) -> Vec3 {
    let start = p;
    let (mut d, mut q) = surface.closest(p);
    // The nearest wall lies ahead or behind (a flat cap, the far wall of a tight bend): the
    // section's wall centres the point instead.
    let g = p - q;
    if tangent != Vec3::ZERO
        && (g - tangent * g.dot(tangent)).length() < 0.7 * g.length()
        && let Some(c) = centre_in_section(surface, p, tangent, reach)
    {
        return c;
    }
    let mut best = p;
    let mut step = 0.5 * d;
    for _ in 0..40 {
        let mut g = best - q;
        g -= tangent * g.dot(tangent);
        let len = g.length();
        if len <= 1e-12 * d.max(f32::MIN_POSITIVE) || step <= 1e-3 * d {
            break;
        }
        let mut candidate = best + g / len * step;
        let offset = candidate - start;
        if offset.length() > reach {
            candidate = start + offset * (reach / offset.length());
        }
        let (dc, qc) = surface.closest(candidate);
        if dc > d {
            best = candidate;
            d = dc;
            q = qc;
        } else {
            step *= 0.5;
        }
    }
    best
}

/// The circle-equivalent radius √(A/π) of the section of the surface by the plane through `p`
/// across `normal` ([`section`]).
pub(crate) fn section_radius(surface: &Surface, p: Vec3, normal: Vec3) -> Option<f32> {
    let ring = section(surface, p, normal)?;
    let mut area = 0.0;
    for k in 0..ring.points.len() {
        let (a, b) = (ring.points[k], ring.points[(k + 1) % ring.points.len()]);
        area += a[0] * b[1] - b[0] * a[1];
    }
    Some(((area.abs() * 0.5) as f32 / std::f32::consts::PI).sqrt())
}

/// The wall points of the closed section of the surface by the plane through `p` across
/// `normal` ([`section`]).
pub(crate) fn section_wall(surface: &Surface, p: Vec3, normal: Vec3) -> Option<Vec<Vec3>> {
    let ring = section(surface, p, normal)?;
    Some(ring.points.iter().map(|&[x, y]| p + ring.u * x as f32 + ring.w * y as f32).collect())
}

/// A closed section of the surface around a point, in the plane's coordinates from that point.
struct Ring {
    points: Vec<[f64; 2]>,
    u: Vec3,
    w: Vec3,
}

/// The closed loop of the section of the surface by the plane through `p` across `normal` that
/// goes around `p`: found where a ray from `p` in the plane meets the wall and followed from
/// triangle to triangle across the edges the plane cuts, so the cost is the loop's length, not
/// the mesh's size. `None` when that loop runs into an open boundary or a non-manifold edge, or
/// does not go around `p`.
fn section(surface: &Surface, p: Vec3, normal: Vec3) -> Option<Ring> {
    let normal = normal.normalize_or_zero();
    if normal == Vec3::ZERO {
        return None;
    }
    let u = normal.any_orthonormal_vector();
    let w = normal.cross(u);
    for dir in [u, -u, w, -w] {
        let Some(start) = surface.hit(p, dir) else { continue };
        if let Some(ring) = walk_section(surface, p, normal, start) {
            let points: Vec<[f64; 2]> = ring
                .iter()
                .map(|&q| {
                    let d = q - p;
                    [f64::from(d.dot(u)), f64::from(d.dot(w))]
                })
                .collect();
            if vena_mesh::section::goes_around_origin(&points) {
                return Some(Ring { points, u, w });
            }
        }
    }
    None
}

/// The centre of the largest circle inside the section through `p` across `tangent`, at most
/// `reach` from `p`: where a flat cap ahead is the nearest wall, the distance to the surface is
/// the same all over the plane and cannot centre the point, but the section's own wall can.
fn centre_in_section(surface: &Surface, p: Vec3, tangent: Vec3, reach: f32) -> Option<Vec3> {
    let ring = section(surface, p, tangent)?;
    let n = ring.points.len();
    // The nearest point of the ring to x, and the distance to it.
    let nearest = |x: [f64; 2]| {
        let mut best = (f64::INFINITY, x);
        for k in 0..n {
            let (a, b) = (ring.points[k], ring.points[(k + 1) % n]);
            let (ab, ax) = ([b[0] - a[0], b[1] - a[1]], [x[0] - a[0], x[1] - a[1]]);
            let len2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = if len2 > 0.0 { ((ax[0] * ab[0] + ax[1] * ab[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
            let d = ((x[0] - q[0]).powi(2) + (x[1] - q[1]).powi(2)).sqrt();
            if d < best.0 {
                best = (d, q);
            }
        }
        best
    };
    let reach = f64::from(reach);
    let (mut x, (mut d, mut q)) = ([0.0, 0.0], nearest([0.0, 0.0]));
    let mut step = 0.5 * d;
    for _ in 0..60 {
        let g = [x[0] - q[0], x[1] - q[1]];
        let len = (g[0] * g[0] + g[1] * g[1]).sqrt();
        if len <= 1e-12 * d.max(f64::MIN_POSITIVE) || step <= 1e-4 * d {
            break;
        }
        let mut c = [x[0] + g[0] / len * step, x[1] + g[1] / len * step];
        let far = (c[0] * c[0] + c[1] * c[1]).sqrt();
        if far > reach {
            c = [c[0] * reach / far, c[1] * reach / far];
        }
        let (dc, qc) = nearest(c);
        if dc > d {
            (x, d, q) = (c, dc, qc);
        } else {
            step *= 0.5;
        }
    }
    Some(p + ring.u * x[0] as f32 + ring.w * x[1] as f32)
}

/// The points where the plane cuts the edges of the loop of triangles through `start`.
fn walk_section(surface: &Surface, p: Vec3, normal: Vec3, start: u32) -> Option<Vec<Vec3>> {
    let s = surface;
    vena_mesh::section::plane_loop(&s.positions, &s.triangles, &s.topology.opposite, p, normal, start).ok()
}

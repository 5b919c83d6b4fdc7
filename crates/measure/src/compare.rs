//! Surface-to-surface distance, for comparing a follow-up model with the first or a model before
//! and after an intervention: for every vertex of one surface the distance to the closest point of
//! the other's triangles (not to its vertices), as VTK's vtkDistancePolyDataFilter gives it;
//! signed by the other surface's outward side through angle-weighted pseudo-normals
//! (J. A. Bærentzen and H. Aanæs, "Signed distance computation using the angle weighted
//! pseudonormal", IEEE TVCG 11(3), 2005), which give the right side where the closest point is on
//! an edge or a corner and a triangle's own normal does not; the distances' statistics; and a
//! rigid, optionally scaled, alignment by iterative closest points measured to the tangent plane
//! at each closest point (Y. Chen and G. Medioni, "Object modelling by registration of multiple
//! range images", Image and Vision Computing 10(3), 1992), each step the small-angle least-squares
//! solution of K.-L. Low ("Linear least-squares optimization for point-to-plane ICP surface
//! registration", UNC TR04-004, 2004). Point-to-point ICP (Besl and McKay) took over 100 steps to
//! turn the real artery back by 8°; this takes a handful.

use std::collections::HashMap;

use glam::{DMat4, DQuat, DVec3, Vec3};
use rayon::prelude::*;
use serde::Serialize;
use vena_mesh::{Cancel, Progress};

use crate::pick::Feature;
use crate::{MeasureError, Picker};

/// A surface to measure distances to: its hierarchy, and the pseudo-normals that sign them.
pub struct Target {
    picker: Picker,
    /// Unit normal of each triangle, in the mesh's order.
    face: Vec<DVec3>,
    /// Each vertex's incident unit normals weighted by the triangle's angle there.
    vertex: Vec<DVec3>,
    /// Each edge's (lower vertex first) incident unit normals, summed.
    edge: HashMap<(u32, u32), DVec3>,
    size: f64,
}

impl Target {
    /// The hierarchy and pseudo-normals of a surface; its triangles should be wound outward (as
    /// Vena loads them) for the sign to say outside (+) and inside (−).
    pub fn new(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<Target, MeasureError> {
        let picker = Picker::new(positions, triangles)?;
        let at = |v: u32| Vec3::from(positions[v as usize]).as_dvec3();
        let mut face = Vec::with_capacity(triangles.len());
        let mut vertex = vec![DVec3::ZERO; positions.len()];
        let mut edge: HashMap<(u32, u32), DVec3> = HashMap::with_capacity(triangles.len() * 3 / 2 + 1);
        for t in triangles {
            let p = t.map(at);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            face.push(n);
            for k in 0..3 {
                let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
                let angle = (b - a).angle_between(c - a);
                if angle.is_finite() {
                    vertex[t[k] as usize] += angle * n;
                }
                let (u, v) = (t[k], t[(k + 1) % 3]);
                *edge.entry((u.min(v), u.max(v))).or_default() += n;
            }
        }
        let (lo, hi) = positions.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
            let p = Vec3::from(p).as_dvec3();
            (lo.min(p), hi.max(p))
        });
        Ok(Target { picker, face, vertex, edge, size: (hi - lo).length() })
    }

    /// The length of the diagonal of the surface's box.
    pub fn size(&self) -> f64 {
        self.size
    }

    /// From `p` to the closest point of the surface, that point, and its triangle's unit normal.
    pub fn closest(&self, p: Vec3) -> (f64, DVec3, DVec3) {
        let hit = self.picker.closest(p);
        let q = hit.point.as_dvec3();
        ((p.as_dvec3() - q).length(), q, self.face[hit.triangle as usize])
    }

    /// From `p` to the closest point of the surface, and that point; negative inside when
    /// `signed` (by the pseudo-normal of the face, edge or corner the closest point is on).
    pub fn distance(&self, p: Vec3, signed: bool) -> (f64, Vec3) {
        if !p.is_finite() {
            return (f64::NAN, p);
        }
        let (hit, feature) = self.picker.closest_feature(p);
        let d = (p.as_dvec3() - hit.point.as_dvec3()).length();
        if !signed || d == 0.0 {
            return (d, hit.point);
        }
        let normal = match feature {
            Feature::Face => self.face[hit.triangle as usize],
            Feature::Edge(u, v) => self.edge.get(&(u.min(v), u.max(v))).copied().unwrap_or_default(),
            Feature::Vertex(v) => self.vertex[v as usize],
        };
        let side = (p.as_dvec3() - hit.point.as_dvec3()).dot(normal);
        (if side < 0.0 { -d } else { d }, hit.point)
    }
}

/// The distance from every one of `points` to `target`, worked in parallel in blocks so that
/// progress is reported and a cancel is heard within a block. A point that is not finite gets NaN.
pub fn distances(
    points: &[[f32; 3]],
    target: &Target,
    signed: bool,
    progress: &Progress,
    cancel: &Cancel,
) -> Result<Vec<f64>, MeasureError> {
    let mut out = Vec::with_capacity(points.len());
    const BLOCK: usize = 1 << 14;
    for (k, block) in points.chunks(BLOCK).enumerate() {
        if cancel.is_cancelled() {
            return Err(MeasureError::Cancelled);
        }
        progress.report("Measuring distances", (k * BLOCK) as f32 / points.len().max(1) as f32);
        out.par_extend(block.par_iter().with_min_len(256).map(|&p| target.distance(Vec3::from(p), signed).0));
    }
    Ok(out)
}

/// Each vertex's share of the surface: a third of the area of every triangle it is a corner of
/// (0 for a vertex of no triangle), the weights of an area-weighted mean.
pub fn vertex_areas(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<f64> {
    let mut area = vec![0.0f64; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| Vec3::from(positions[v as usize]).as_dvec3());
        let third = (b - a).cross(c - a).length() / 6.0;
        for &v in t {
            area[v as usize] += third;
        }
    }
    area
}

/// The statistics of one direction's distances (all of the size of the distance, |d|).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DistanceStats {
    /// The vertices measured (those with a finite distance).
    pub count: usize,
    pub mean: f64,
    /// Each vertex weighted by its share of the surface: the mean over the surface, which a
    /// finely meshed part does not outweigh.
    pub area_weighted_mean: f64,
    pub rms: f64,
    pub median: f64,
    /// The 95th percentile (linear between ranks, as NumPy's default).
    pub p95: f64,
    pub max: f64,
    /// Of the signed distances, when they were signed.
    pub signed: Option<SignedStats>,
}

/// Signed distances: negative inside the other surface, positive outside.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SignedStats {
    pub mean: f64,
    pub area_weighted_mean: f64,
    /// The deepest inside (most negative).
    pub min: f64,
    /// The farthest outside.
    pub max: f64,
    /// Vertices inside and outside (on the surface: neither).
    pub inside: usize,
    pub outside: usize,
}

/// The statistics of `distances` (NaN left out), `weights` being each vertex's area; `None` when
/// no distance is finite.
pub fn statistics(distances: &[f64], weights: &[f64], signed: bool) -> Option<DistanceStats> {
    let finite: Vec<(f64, f64)> = distances
        .iter()
        .zip(weights.iter().chain(std::iter::repeat(&0.0)))
        .filter(|(d, _)| d.is_finite())
        .map(|(&d, &w)| (d, w))
        .collect();
    if finite.is_empty() {
        return None;
    }
    let n = finite.len() as f64;
    let total_weight: f64 = finite.iter().map(|p| p.1).sum();
    let weighted = |f: &dyn Fn(f64) -> f64| {
        if total_weight > 0.0 {
            finite.iter().map(|&(d, w)| f(d) * w).sum::<f64>() / total_weight
        } else {
            finite.iter().map(|&(d, _)| f(d)).sum::<f64>() / n
        }
    };
    let mut sizes: Vec<f64> = finite.iter().map(|p| p.0.abs()).collect();
    sizes.sort_unstable_by(f64::total_cmp);
    let signed = signed.then(|| SignedStats {
        mean: finite.iter().map(|p| p.0).sum::<f64>() / n,
        area_weighted_mean: weighted(&|d| d),
        min: finite.iter().map(|p| p.0).fold(f64::INFINITY, f64::min),
        max: finite.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max),
        inside: finite.iter().filter(|p| p.0 < 0.0).count(),
        outside: finite.iter().filter(|p| p.0 > 0.0).count(),
    });
    Some(DistanceStats {
        count: finite.len(),
        mean: sizes.iter().sum::<f64>() / n,
        area_weighted_mean: weighted(&f64::abs),
        rms: (sizes.iter().map(|d| d * d).sum::<f64>() / n).sqrt(),
        median: percentile(&sizes, 0.5),
        p95: percentile(&sizes, 0.95),
        max: sizes[sizes.len() - 1],
        signed,
    })
}

/// The `q` quantile of sorted values, linear between the two nearest ranks.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let at = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo as f64)
}

/// How [`align`] works.
#[derive(Debug, Clone, Copy)]
pub struct IcpOptions {
    /// Allow a uniform scale as well as the rotation and translation.
    pub scale: bool,
    pub max_iterations: u32,
    /// The vertices of the moving surface used for the pairs (evenly spread), at most.
    pub samples: usize,
    /// Stop when the RMS of the pairs changes by less than this fraction of the target's size.
    pub tolerance: f64,
}

impl Default for IcpOptions {
    fn default() -> Self {
        IcpOptions { scale: false, max_iterations: 100, samples: 20_000, tolerance: 1e-7 }
    }
}

/// A transform that puts the moving surface onto the target, and how well.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alignment {
    /// Row after row: a point x goes to `matrix · (x, 1)`.
    pub matrix: [[f64; 4]; 4],
    pub scale: f64,
    /// The rotation's angle about its axis.
    pub rotation_degrees: f64,
    pub translation: [f64; 3],
    pub iterations: u32,
    /// Whether the pairs' RMS settled before `max_iterations`.
    pub converged: bool,
    /// The RMS distance of the sampled vertices to the target before and after.
    pub rms_before: f64,
    pub rms_after: f64,
    /// The pairs the last step was solved from (the farthest left out: see [`align`]).
    pub pairs: usize,
}

impl Alignment {
    pub fn transform(&self) -> DMat4 {
        DMat4::from_cols_array_2d(&self.matrix).transpose()
    }
}

/// Iterative closest points: pairs each sampled vertex of `moving` (as moved so far) with its
/// closest point on `target`, leaves out pairs farther apart than three times their median (the
/// parts one model has and the other does not: a longer vessel, a cut end), and moves the vertices
/// to bring each onto its pair's tangent plane, until the pairs' RMS settles. It is started both
/// where the models are and with their centres put together, and the better end is kept: a local
/// method, it finds a turn of tens of degrees, not of any size.
pub fn align(
    moving: &[[f32; 3]],
    target: &Target,
    options: &IcpOptions,
    progress: &Progress,
    cancel: &Cancel,
) -> Result<Alignment, MeasureError> {
    let finite: Vec<DVec3> = moving.iter().map(|&p| Vec3::from(p).as_dvec3()).filter(|p| p.is_finite()).collect();
    if finite.is_empty() {
        return Err(MeasureError::Empty);
    }
    let stride = finite.len().div_ceil(options.samples.max(3));
    let samples: Vec<DVec3> = finite.iter().step_by(stride).copied().collect();
    // Each sample as moved by `t`, its closest point, that point's normal and the distance.
    let pairs = |t: &DMat4| -> Vec<Pair> {
        samples
            .par_iter()
            .with_min_len(256)
            .map(|&p| {
                let x = t.transform_point3(p);
                let (d, q, n) = target.closest(x.as_vec3());
                Pair { x, q, n, d }
            })
            .collect()
    };
    let rms = |pairs: &[Pair]| (pairs.iter().map(|p| p.d * p.d).sum::<f64>() / pairs.len().max(1) as f64).sqrt();
    let rms_before = rms(&pairs(&DMat4::IDENTITY));
    let centre = |points: &[DVec3]| points.iter().sum::<DVec3>() / points.len() as f64;
    let target_centre = centre(&target.picker.positions().iter().map(|p| p.as_dvec3()).collect::<Vec<_>>());
    let mut starts = vec![DMat4::IDENTITY];
    let offset = target_centre - centre(&finite);
    if offset.length() > 1e-3 * target.size {
        starts.push(DMat4::from_translation(offset));
    }
    let mut best: Option<(DMat4, f64, u32, bool, usize)> = None;
    let total = options.max_iterations.max(1) as f32 * starts.len() as f32;
    for (s, start) in starts.iter().enumerate() {
        let mut t = *start;
        let mut last = f64::INFINITY;
        let (mut iterations, mut converged, mut used, mut now) = (0, false, 0, f64::INFINITY);
        while iterations < options.max_iterations {
            if cancel.is_cancelled() {
                return Err(MeasureError::Cancelled);
            }
            progress.report("Aligning", (s as f32 * options.max_iterations as f32 + iterations as f32) / total);
            let all = pairs(&t);
            let mut sizes: Vec<f64> = all.iter().map(|p| p.d).collect();
            sizes.sort_unstable_by(f64::total_cmp);
            let limit = 3.0 * percentile(&sizes, 0.5);
            let kept: Vec<Pair> = all.into_iter().filter(|p| p.d <= limit || limit == 0.0).collect();
            now = rms(&kept);
            used = kept.len();
            iterations += 1;
            if (last - now).abs() <= options.tolerance * target.size {
                converged = true;
                break;
            }
            last = now;
            let Some(step) = plane_step(&kept, options.scale) else { break };
            t = step * t;
        }
        if best.as_ref().is_none_or(|b| now < b.1) {
            best = Some((t, now, iterations, converged, used));
        }
    }
    let Some((t, _, iterations, converged, used)) = best else { return Err(MeasureError::Empty) };
    let rms_after = rms(&pairs(&t));
    let (scale, rotation, translation) = t.to_scale_rotation_translation();
    let (_, angle) = rotation.to_axis_angle();
    Ok(Alignment {
        matrix: t.transpose().to_cols_array_2d(),
        scale: scale.x,
        rotation_degrees: angle.to_degrees(),
        translation: translation.to_array(),
        iterations,
        converged,
        rms_before,
        rms_after,
        pairs: used,
    })
}

/// A moved sample `x`, its closest point `q` on the target, the unit normal `n` there and the
/// distance `d` between them.
struct Pair {
    x: DVec3,
    q: DVec3,
    n: DVec3,
    d: f64,
}

/// The small move (a turn ω and a shift about the pairs' centre, and a scale when asked) that
/// brings each pair's point nearest its pair's tangent plane in the least-squares sense, the turn
/// linearised (Low 2004): `None` when the pairs cannot fix it (fewer than the unknowns, or all
/// on one plane).
fn plane_step(pairs: &[Pair], scale: bool) -> Option<DMat4> {
    let unknowns = if scale { 7 } else { 6 };
    if pairs.len() < unknowns {
        return None;
    }
    let c = pairs.iter().map(|p| p.x).sum::<DVec3>() / pairs.len() as f64;
    let mut ata = [[0.0f64; 7]; 7];
    let mut atb = [0.0f64; 7];
    for p in pairs {
        let y = p.x - c;
        let turn = y.cross(p.n);
        let row = [turn.x, turn.y, turn.z, p.n.x, p.n.y, p.n.z, p.n.dot(y)];
        let b = -p.n.dot(p.x - p.q);
        for i in 0..unknowns {
            for j in 0..unknowns {
                ata[i][j] += row[i] * row[j];
            }
            atb[i] += row[i] * b;
        }
    }
    let solution = solve(&ata, &atb, unknowns)?;
    let omega = DVec3::new(solution[0], solution[1], solution[2]);
    let shift = DVec3::new(solution[3], solution[4], solution[5]);
    let grow = if scale { 1.0 + solution[6] } else { 1.0 };
    if !(grow.is_finite() && grow > 0.0) {
        return None;
    }
    Some(
        DMat4::from_translation(c + shift)
            * DMat4::from_scale_rotation_translation(DVec3::splat(grow), DQuat::from_scaled_axis(omega), DVec3::ZERO)
            * DMat4::from_translation(-c),
    )
}

/// `a · x = b` for the first `n` unknowns, by Gaussian elimination with partial pivoting; `None`
/// when `a` is singular (to rounding).
fn solve(a: &[[f64; 7]; 7], b: &[f64; 7], n: usize) -> Option<[f64; 7]> {
    let (mut a, mut b) = (*a, *b);
    let largest = (0..n).map(|i| a[i][i].abs()).fold(0.0f64, f64::max);
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() <= 1e-12 * largest {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..n {
            let f = a[row][col] / a[col][col];
            for k in col..n {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0f64; 7];
    for row in (0..n).rev() {
        let rest: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / a[row][row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis-aligned box from `lo` to `hi`, wound outward.
    fn cuboid(lo: Vec3, hi: Vec3) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let p: Vec<[f32; 3]> = (0..8)
            .map(|k| {
                [
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                ]
            })
            .collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let t = quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect();
        (p, t)
    }

    /// A closed ellipsoid of semi-axes 1, 2 and 3 with a bump, fine enough to align.
    fn lumpy(n: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let mut p = vec![[0.0, 0.0, 3.0]];
        for i in 1..n {
            let theta = std::f32::consts::PI * i as f32 / n as f32;
            for j in 0..2 * n {
                let phi = std::f32::consts::PI * j as f32 / n as f32;
                let bump = 1.0 + 0.3 * (-((theta - 1.0).powi(2) + (phi - 0.5).powi(2)) * 8.0).exp();
                p.push([
                    bump * theta.sin() * phi.cos(),
                    2.0 * bump * theta.sin() * phi.sin(),
                    3.0 * bump * theta.cos(),
                ]);
            }
        }
        p.push([0.0, 0.0, -3.0]);
        let ring = |i: u32, j: u32| 1 + (i - 1) * 2 * n + j % (2 * n);
        let last = p.len() as u32 - 1;
        let mut t = Vec::new();
        for j in 0..2 * n {
            t.push([0, ring(1, j), ring(1, j + 1)]);
            t.push([last, ring(n - 1, j + 1), ring(n - 1, j)]);
        }
        for i in 1..n - 1 {
            for j in 0..2 * n {
                t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        (p, t)
    }

    #[test]
    fn distances_to_a_box_are_to_its_faces_edges_and_corners_with_the_side() {
        let (p, t) = cuboid(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let target = Target::new(&p, &t).unwrap();
        // Over a face's middle (not near any vertex), past an edge, past a corner, inside.
        let cases = [
            (Vec3::new(0.5, 1.0, 3.5), 0.5),
            (Vec3::new(1.3, 1.0, -0.4), 0.5),
            (Vec3::new(-0.2, -0.2, -0.1), 0.3),
            (Vec3::new(0.5, 1.0, 1.4), -0.5),
            (Vec3::new(0.9, 1.9, 2.8), -0.1),
            (Vec3::new(0.5, 1.0, 3.0), 0.0),
        ];
        for (q, want) in cases {
            let (d, _) = target.distance(q, true);
            assert!((d - want).abs() < 1e-6, "{q}: {d} (want {want})");
            assert!((target.distance(q, false).0 - want.abs()).abs() < 1e-6);
        }
        // Every point of a grid around the box is on the right side of it.
        for i in -3..=7 {
            for j in -3..=7 {
                for k in -3..=7 {
                    let q = Vec3::new(i as f32 * 0.17 - 0.05, j as f32 * 0.33 - 0.05, k as f32 * 0.5 - 0.05);
                    let inside = (0.0..=1.0).contains(&q.x) && (0.0..=2.0).contains(&q.y) && (0.0..=3.0).contains(&q.z);
                    let (d, _) = target.distance(q, true);
                    assert_eq!(d < 0.0, inside, "{q}: {d}");
                }
            }
        }
    }

    #[test]
    fn statistics_of_known_distances() {
        let d = [1.0, -2.0, 3.0, -4.0, f64::NAN];
        let w = [1.0, 1.0, 1.0, 5.0, 1.0];
        let s = statistics(&d, &w, true).unwrap();
        assert_eq!(s.count, 4);
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert!((s.area_weighted_mean - 26.0 / 8.0).abs() < 1e-12);
        assert!((s.rms - 7.5f64.sqrt()).abs() < 1e-12);
        assert!((s.median - 2.5).abs() < 1e-12);
        assert!((s.p95 - 3.85).abs() < 1e-12, "{}", s.p95);
        assert_eq!(s.max, 4.0);
        let signed = s.signed.unwrap();
        assert_eq!((signed.min, signed.max, signed.inside, signed.outside), (-4.0, 3.0, 2, 2));
        assert!((signed.mean + 0.5).abs() < 1e-12);
        assert!((signed.area_weighted_mean + 18.0 / 8.0).abs() < 1e-12);
        assert!(statistics(&[f64::NAN], &[1.0], false).is_none());
    }

    #[test]
    fn vertex_areas_sum_to_the_area() {
        let (p, t) = cuboid(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let total: f64 = vertex_areas(&p, &t).iter().sum();
        assert!((total - 22.0).abs() < 1e-9, "{total}");
    }

    #[test]
    fn a_moved_scaled_copy_is_put_back() {
        let (p, t) = lumpy(40);
        let target = Target::new(&p, &t).unwrap();
        let truth = DMat4::from_scale_rotation_translation(
            DVec3::splat(1.08),
            DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 12f64.to_radians()),
            DVec3::new(0.4, -0.3, 0.7),
        );
        let moved: Vec<[f32; 3]> =
            p.iter().map(|&q| truth.transform_point3(Vec3::from(q).as_dvec3()).as_vec3().to_array()).collect();
        let options = IcpOptions { scale: true, ..IcpOptions::default() };
        let a = align(&moved, &target, &options, &Progress::none(), &Cancel::never()).unwrap();
        let back = a.transform() * truth;
        let off = (back - DMat4::IDENTITY).to_cols_array().iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(off < 2e-3, "{a:?}");
        assert!(a.rms_after < 1e-3 && a.rms_before > 0.3, "{a:?}");
        assert!((a.scale - 1.0 / 1.08).abs() < 1e-3 && (a.rotation_degrees - 12.0).abs() < 0.1, "{a:?}");
        // Without scale it still turns it back, and says it cannot shrink it.
        let rigid = align(&moved, &target, &IcpOptions::default(), &Progress::none(), &Cancel::never()).unwrap();
        assert!((rigid.scale - 1.0).abs() < 1e-9 && (rigid.rotation_degrees - 12.0).abs() < 1.0, "{rigid:?}");
        assert!(rigid.rms_after > a.rms_after);
    }

    #[test]
    fn the_solver_is_exact_and_cancel_is_heard() {
        let mut a = [[0.0f64; 7]; 7];
        for i in 0..7 {
            for j in 0..7 {
                a[i][j] = 1.0 / (1 + i + j) as f64 + if i == j { 1.0 } else { 0.0 };
            }
        }
        let want = [1.0, -2.0, 3.0, 0.5, -0.25, 4.0, 2.0];
        let b: [f64; 7] = std::array::from_fn(|i| (0..7).map(|j| a[i][j] * want[j]).sum());
        let x = solve(&a, &b, 7).unwrap();
        assert!(x.iter().zip(want).all(|(x, w)| (x - w).abs() < 1e-9), "{x:?}");
        assert!(solve(&[[0.0; 7]; 7], &b, 6).is_none());
        let (p, t) = lumpy(10);
        let target = Target::new(&p, &t).unwrap();
        let cancel = Cancel::new();
        cancel.cancel();
        assert_eq!(distances(&p, &target, true, &Progress::none(), &cancel), Err(MeasureError::Cancelled));
        assert!(matches!(
            align(&p, &target, &IcpOptions::default(), &Progress::none(), &cancel),
            Err(MeasureError::Cancelled)
        ));
    }
}

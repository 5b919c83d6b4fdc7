//! Picking: the surface point, triangle and normal a ray meets first, and the surface point nearest
//! a point (for snapping a landmark to the surface), through obvhs's PLOC-built bounding volume
//! hierarchy, built over runs of triangles in Morton order: about 0.21 s for 3.76 M triangles on two
//! cores, a few microseconds a query.

use std::time::Duration;

use glam::{DVec3, Mat4, Vec3, Vec3A, Vec4};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::ray::{Ray as BvhRay, RayHit};
use rayon::prelude::*;
use serde::Serialize;

use crate::MeasureError;

/// A half-line in the model's coordinates; `direction` need not be unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
}

impl Ray {
    /// The ray through the centre of pixel `pixel` (x right, y down, from the top-left corner) of a
    /// picture `size` pixels large, drawn with `clip = projection · view · model` (wgpu's depth
    /// range 0..1): from the near plane towards the far one, in the model's coordinates. Works for
    /// perspective, orthographic and the off-axis frusta of stereo eyes alike.
    pub fn through_pixel(clip: Mat4, pixel: [f32; 2], size: [u32; 2]) -> Option<Ray> {
        let x = (pixel[0] + 0.5) / size[0].max(1) as f32 * 2.0 - 1.0;
        let y = 1.0 - (pixel[1] + 0.5) / size[1].max(1) as f32 * 2.0;
        Ray::through_ndc(clip, x, y)
    }

    /// The ray through a point given in normalised device coordinates (x right, y up, −1..1).
    pub fn through_ndc(clip: Mat4, x: f32, y: f32) -> Option<Ray> {
        let inverse = clip.inverse();
        let unproject = |z: f32| {
            let p: Vec4 = inverse * Vec4::new(x, y, z, 1.0);
            (p.w.abs() > f32::EPSILON * p.truncate().abs().max_element().max(1.0)).then(|| p.truncate() / p.w)
        };
        let (near, far) = (unproject(0.0)?, unproject(1.0)?);
        let direction = (far - near).try_normalize()?;
        near.is_finite().then_some(Ray { origin: near, direction })
    }
}

/// Where a ray meets the surface, or the surface point nearest a point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Hit {
    pub point: Vec3,
    pub triangle: u32,
    /// The triangle's unit normal as it is wound (outward once the model is oriented).
    pub normal: Vec3,
    /// From the ray's origin (or the queried point) to `point`.
    pub distance: f32,
}

/// Which part of its triangle a closest point is on: the inside, an edge or a corner (by the mesh's
/// vertex numbers), for the pseudo-normal that says which side of the surface a point is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    Face,
    Edge(u32, u32),
    Vertex(u32),
}

/// The hierarchy over one mesh's triangles, with its own copy of the geometry so it can be shared
/// with worker threads while the model changes: about 22 bytes per triangle for the geometry
/// (positions, triangles, each triangle's number in the mesh) and 4 for the hierarchy.
pub struct Picker {
    bvh: Bvh2,
    positions: Vec<Vec3>,
    /// In the hierarchy's order.
    triangles: Vec<[u32; 3]>,
    /// The mesh's number of each of `triangles`.
    original: Vec<u32>,
}

/// Triangles per leaf primitive of the hierarchy.
const RUN: usize = 16;

/// The bits of a 10-bit number spread three apart.
fn morton(x: u32) -> u32 {
    let mut x = x.min(1023);
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    (x | (x << 2)) & 0x0924_9249
}

impl Picker {
    /// Builds the hierarchy; triangles must index `positions`.
    pub fn new(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<Picker, MeasureError> {
        if triangles.is_empty() {
            return Err(MeasureError::Empty);
        }
        if let Some(t) = triangles.iter().flatten().find(|&&v| v as usize >= positions.len()) {
            return Err(MeasureError::Hierarchy(format!("a triangle uses vertex {t} of {}", positions.len())));
        }
        let positions: Vec<Vec3> = positions.iter().map(|&p| Vec3::from(p)).collect();
        if positions.iter().any(|p| !p.is_finite()) {
            return Err(MeasureError::Hierarchy("a vertex is not a finite number".to_owned()));
        }
        // Triangles in Morton order of their centres, then in runs of `RUN`: the hierarchy is
        // built over the runs' boxes, a sixteenth as many primitives, which is most of its cost.
        let (lo, hi) =
            positions.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let scale = 1023.0 / (hi - lo).max_element().max(f32::MIN_POSITIVE);
        let mut order: Vec<u64> = triangles
            .par_iter()
            .enumerate()
            .with_min_len(1 << 14)
            .map(|(k, t)| {
                let centre = t.iter().map(|&v| positions[v as usize]).sum::<Vec3>() / 3.0;
                let cell = ((centre - lo) * scale).as_uvec3();
                (u64::from(morton(cell.x) | morton(cell.y) << 1 | morton(cell.z) << 2) << 32) | k as u64
            })
            .collect();
        order.par_sort_unstable();
        let sorted: Vec<[u32; 3]> =
            order.par_iter().with_min_len(1 << 14).map(|&o| triangles[o as u32 as usize]).collect();
        let original: Vec<u32> = order.into_par_iter().with_min_len(1 << 14).map(|o| o as u32).collect();
        let boxes: Vec<Aabb> = sorted
            .par_chunks(RUN)
            .with_min_len(1 << 12)
            .map(|run| {
                let mut b = Aabb::empty();
                for t in run {
                    for &v in t {
                        b.extend(Vec3A::from(positions[v as usize]));
                    }
                }
                b
            })
            .collect();
        let bvh = obvhs::bvh2::builder::build_bvh2(&boxes, BvhBuildParams::fastest_build(), &mut Duration::default());
        Ok(Picker { bvh, positions, triangles: sorted, original })
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The first triangle the ray meets, from either side.
    pub fn cast(&self, ray: &Ray) -> Option<Hit> {
        self.cast_where(ray, |_, _| true)
    }

    /// The nearest hit that `drawn(triangle, point)` keeps: picking through what a picture does
    /// not show (a clipped part, a hidden or fully transparent group), so the point picked is the
    /// point seen. `triangle` is the mesh's own number.
    pub fn cast_where(&self, ray: &Ray, drawn: impl Fn(u32, Vec3) -> bool) -> Option<Hit> {
        let direction = ray.direction.try_normalize()?;
        let r = BvhRay::new_inf(ray.origin.into(), direction.into());
        let mut hit = RayHit::none();
        let ids = &self.bvh.primitive_indices;
        let mut nearest = (f32::INFINITY, 0usize);
        self.bvh.ray_traverse(r, &mut hit, |r, id| {
            let (o, d) = (Vec3::from(r.origin), Vec3::from(r.direction));
            let run = ids[id] as usize * RUN;
            let mut t_min = f32::INFINITY;
            for k in run..(run + RUN).min(self.triangles.len()) {
                let [a, b, c] = self.triangles[k].map(|v| self.positions[v as usize]);
                if let Some(t) =
                    intersect(o, d, a, b, c).filter(|&t| t < nearest.0 && drawn(self.original[k], o + d * t))
                {
                    nearest = (t, k);
                    t_min = t;
                }
            }
            t_min
        });
        let (t, k) = nearest;
        if !t.is_finite() {
            return None;
        }
        let triangle = self.original[k];
        Some(Hit { point: ray.origin + direction * t, triangle, normal: self.normal_at(k), distance: t })
    }

    /// The surface point nearest `p`: the hierarchy's boxes in order of their distance, pruned by
    /// the nearest point found so far. Worked in float64: from far away (1e5 model units) the
    /// squared distances of float32 tie over several units of the surface, and the snap moved
    /// by 5.2 there.
    pub fn closest(&self, p: Vec3) -> Hit {
        self.closest_feature(p).0
    }

    /// [`Picker::closest`], and which part of the triangle the point is on.
    pub fn closest_feature(&self, p: Vec3) -> (Hit, Feature) {
        let nodes = &self.bvh.nodes;
        let pd = p.as_dvec3();
        let box_distance = |k: usize| {
            let b = nodes[k].aabb();
            let q = pd.clamp(Vec3::from(b.min).as_dvec3(), Vec3::from(b.max).as_dvec3());
            (q - pd).length_squared()
        };
        let mut best = (f64::INFINITY, 0u32, pd, Region::Face);
        let mut stack = vec![(0.0f64, 0usize)];
        while let Some((d, k)) = stack.pop() {
            if d >= best.0 {
                continue;
            }
            let node = &nodes[k];
            if node.is_leaf() {
                for slot in node.first_index..node.first_index + node.prim_count {
                    let run = self.bvh.primitive_indices[slot as usize] as usize * RUN;
                    for k in run..(run + RUN).min(self.triangles.len()) {
                        let [a, b, c] = self.triangles[k].map(|v| self.positions[v as usize].as_dvec3());
                        let (q, region) = closest_on_triangle(pd, a, b, c);
                        let e = (q - pd).length_squared();
                        if e < best.0 {
                            best = (e, k as u32, q, region);
                        }
                    }
                }
            } else {
                let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
                let (dl, dr) = (box_distance(l), box_distance(r));
                // The nearer child goes on top, so it is searched first.
                if dl < dr {
                    stack.extend([(dr, r), (dl, l)]);
                } else {
                    stack.extend([(dl, l), (dr, r)]);
                }
            }
        }
        let (e, k, q, region) = best;
        let triangle = self.original[k as usize];
        let v = self.triangles[k as usize];
        let feature = match region {
            Region::Face => Feature::Face,
            Region::Corner(i) => Feature::Vertex(v[i]),
            Region::Edge(i, j) => Feature::Edge(v[i], v[j]),
        };
        let hit = Hit { point: q.as_vec3(), triangle, normal: self.normal_at(k as usize), distance: e.sqrt() as f32 };
        (hit, feature)
    }

    /// The mesh's vertices, as the hierarchy holds them.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The unit normal, as wound (zero for a degenerate triangle), of the triangle in `slot`.
    fn normal_at(&self, slot: usize) -> Vec3 {
        let [a, b, c] = self.triangles[slot].map(|v| self.positions[v as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    }
}

/// Möller–Trumbore, from either side: the distance along the unit `d`, if the ray meets the triangle.
fn intersect(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < f32::MIN_POSITIVE {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    let t = e2.dot(q) * inv;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t >= 0.0).then_some(t)
}

/// Where on triangle `abc` its point nearest a point is: a corner or an edge (by the corners'
/// places 0, 1, 2) or the inside.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Region {
    Face,
    Edge(usize, usize),
    Corner(usize),
}

/// The point of triangle `abc` nearest `p`, and where on the triangle it is (Ericson, Real-Time
/// Collision Detection, 5.1.5).
fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Region) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Region::Corner(0));
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Region::Corner(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (a + ab * (d1 / (d1 - d3)), Region::Edge(0, 1));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Region::Corner(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (a + ac * (d2 / (d2 - d6)), Region::Edge(0, 2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), Region::Edge(1, 2));
    }
    let denom = 1.0 / (va + vb + vc);
    (a + ab * (vb * denom) + ac * (vc * denom), Region::Face)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        (vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]], vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn a_ray_down_the_axis_meets_the_square_at_its_centre() {
        let (p, t) = square();
        let picker = Picker::new(&p, &t).unwrap();
        let hit = picker.cast(&Ray { origin: Vec3::new(0.2, 0.5, 5.0), direction: Vec3::new(0.0, 0.0, -2.0) }).unwrap();
        assert!((hit.point - Vec3::new(0.2, 0.5, 0.0)).length() < 1e-5);
        assert!((hit.distance - 5.0).abs() < 1e-5);
        assert_eq!(hit.triangle, 1);
        assert!((hit.normal - Vec3::Z).length() < 1e-6);
        assert!(picker.cast(&Ray { origin: Vec3::new(3.0, 0.0, 5.0), direction: -Vec3::Z }).is_none());
        let near = picker.closest(Vec3::new(2.0, 0.0, 1.0));
        assert!((near.point - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-5, "{near:?}");
    }

    #[test]
    fn a_ray_goes_on_through_what_is_not_drawn() {
        // Two squares, at z = 0 and z = -2 (triangles 2 and 3).
        let (mut p, mut t) = square();
        p.extend([[-1.0, -1.0, -2.0], [1.0, -1.0, -2.0], [1.0, 1.0, -2.0], [-1.0, 1.0, -2.0]]);
        t.extend([[4, 5, 6], [4, 6, 7]]);
        let picker = Picker::new(&p, &t).unwrap();
        let ray = Ray { origin: Vec3::new(0.2, 0.5, 5.0), direction: -Vec3::Z };
        assert_eq!(picker.cast(&ray).unwrap().point.z, 0.0);
        // The near square clipped away (keep z < -1), or its triangles hidden.
        let far = picker.cast_where(&ray, |_, q| q.z < -1.0).unwrap();
        assert!((far.point.z + 2.0).abs() < 1e-6 && far.triangle == 3, "{far:?}");
        assert_eq!(picker.cast_where(&ray, |tri, _| tri >= 2).unwrap().triangle, 3);
        assert!(picker.cast_where(&ray, |_, _| false).is_none());
    }

    #[test]
    fn empty_and_broken_meshes_are_refused() {
        assert_eq!(Picker::new(&[], &[]).err(), Some(MeasureError::Empty));
        assert!(matches!(Picker::new(&[[0.0; 3]], &[[0, 1, 2]]), Err(MeasureError::Hierarchy(_))));
    }

    #[test]
    fn pixel_rays_pass_through_what_the_projection_puts_there() {
        let eye = glam::Quat::from_rotation_y(0.3) * glam::Quat::from_rotation_x(-0.2);
        let view = Mat4::from_rotation_translation(eye, Vec3::new(1.0, 2.0, 6.0)).inverse();
        for proj in [frustum(-0.06, 0.06, -0.04, 0.04), frustum(-0.05, 0.08, -0.04, 0.04), orthographic(3.0, 2.0)] {
            let clip = proj * view;
            let target = Vec3::new(0.3, -0.2, 0.1);
            let ndc = clip.project_point3(target);
            let size = [300u32, 200u32];
            let pixel = [(ndc.x + 1.0) * 0.5 * 300.0 - 0.5, (1.0 - ndc.y) * 0.5 * 200.0 - 0.5];
            let ray = Ray::through_pixel(clip, pixel, size).unwrap();
            let to = target - ray.origin;
            let off = (to - ray.direction * to.dot(ray.direction)).length();
            assert!(off < 1e-4, "{off}");
            assert!(to.dot(ray.direction) > 0.0);
        }
    }

    /// A perspective frustum from the near plane's bounds (off-axis ones as stereo eyes use), depth 0..1.
    fn frustum(l: f32, r: f32, b: f32, t: f32) -> Mat4 {
        let (n, f) = (0.1f32, 50.0f32);
        Mat4::from_cols(
            Vec4::new(2.0 * n / (r - l), 0.0, 0.0, 0.0),
            Vec4::new(0.0, 2.0 * n / (t - b), 0.0, 0.0),
            Vec4::new((r + l) / (r - l), (t + b) / (t - b), f / (n - f), -1.0),
            Vec4::new(0.0, 0.0, n * f / (n - f), 0.0),
        )
    }

    fn orthographic(w: f32, h: f32) -> Mat4 {
        let (n, f) = (0.1f32, 50.0f32);
        Mat4::from_cols(
            Vec4::new(1.0 / w, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 1.0 / h, 0.0, 0.0),
            Vec4::new(0.0, 0.0, 1.0 / (n - f), 0.0),
            Vec4::new(0.0, 0.0, n / (n - f), 1.0),
        )
    }
}

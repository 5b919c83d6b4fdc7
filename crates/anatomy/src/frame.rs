//! The frame a part of the model is worked on in: its centre, taken in float64, and (when that
//! makes its bounding box smaller) its principal axes.
//!
//! Two reasons. The grid is a box: a vessel lying along the box's diagonal (a hairpin, a long
//! straight carotid turned 45°) fills little of it, so the voxel limit forces voxels coarser than
//! the vessel and paths jump between walls; in the vessel's own axes the box fits it, and the
//! answer no longer depends on how the model lies. And float32 coordinates far from the origin
//! (scanner coordinates put models 1e3–1e4 mm out) lose digits in every sum and difference;
//! relative to the centre they keep them.
//!
//! The axes are the eigenvectors of the vertices' covariance, found by cyclic Jacobi rotations
//! (Golub & Van Loan, *Matrix Computations*, §8.5), which for a 3×3 symmetric matrix converge
//! to machine precision in a handful of sweeps.

use glam::{DMat3, DVec3, Vec3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub centre: DVec3,
    /// Columns: the frame's x, y and z axes in model coordinates (orthonormal, right-handed).
    pub axes: DMat3,
}

impl Frame {
    /// The frame for `positions` (the vertices of one part).
    pub fn of(positions: &[[f32; 3]]) -> Frame {
        let n = positions.len().max(1) as f64;
        let centre = positions.iter().map(|p| Vec3::from(*p).as_dvec3()).sum::<DVec3>() / n;
        let mut cov = [[0.0f64; 3]; 3];
        for p in positions {
            let d = Vec3::from(*p).as_dvec3() - centre;
            let d = d.to_array();
            for i in 0..3 {
                for j in 0..3 {
                    cov[i][j] += d[i] * d[j];
                }
            }
        }
        let principal = eigenvectors(cov);
        let turned = Frame { centre, axes: principal };
        let straight = Frame { centre, axes: DMat3::IDENTITY };
        // Keep the model's own axes unless the principal ones fit it clearly better, so that an
        // axis-aligned model is worked on exactly as it lies.
        if turned.box_volume(positions) < 0.95 * straight.box_volume(positions) { turned } else { straight }
    }

    fn box_volume(self, positions: &[[f32; 3]]) -> f64 {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in positions {
            let q = self.axes.transpose() * (Vec3::from(*p).as_dvec3() - self.centre);
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let size = (hi - lo).max(DVec3::splat(1e-12 * (hi - lo).max_element()));
        size.x * size.y * size.z
    }

    pub fn to_local(self, p: [f32; 3]) -> [f32; 3] {
        (self.axes.transpose() * (Vec3::from(p).as_dvec3() - self.centre)).as_vec3().to_array()
    }

    pub fn to_world(self, p: [f32; 3]) -> [f32; 3] {
        (self.axes * Vec3::from(p).as_dvec3() + self.centre).as_vec3().to_array()
    }

    pub fn direction_to_world(self, d: [f32; 3]) -> [f32; 3] {
        (self.axes * Vec3::from(d).as_dvec3()).as_vec3().to_array()
    }
}

/// The eigenvectors of a symmetric 3×3 matrix as the columns of a rotation, largest eigenvalue
/// first.
fn eigenvectors(m: [[f64; 3]; 3]) -> DMat3 {
    let mut a = m;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let scale = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // a ← Jᵀ a J, v ← v J, with J the rotation in the (p, q) plane.
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let column = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]).normalize_or(DVec3::X);
    let x = column(order[0]);
    let y = column(order[1]);
    // Right-handed by construction, whatever sign the iteration gave the third.
    let z = x.cross(y).normalize_or(DVec3::Z);
    let y = z.cross(x);
    DMat3::from_cols(x, y, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_axes_of_a_turned_box() {
        // Points of a 10 × 2 × 1 box, turned about z by 30° and about x by 40°, far from the origin.
        let turn = DMat3::from_rotation_x(40f64.to_radians()) * DMat3::from_rotation_z(30f64.to_radians());
        let offset = DVec3::new(1e4, -2e4, 5e3);
        let mut points = Vec::new();
        for i in 0..=10 {
            for j in 0..=4 {
                for k in 0..=2 {
                    let p = DVec3::new(i as f64 - 5.0, 0.5 * j as f64 - 1.0, 0.5 * k as f64 - 0.5);
                    points.push((turn * p + offset).as_vec3().to_array());
                }
            }
        }
        let f = Frame::of(&points);
        assert!((f.centre - offset).length() < 1e-2, "{:?}", f.centre);
        for (k, want) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
            let got = f.axes.col(k);
            assert!(got.dot(turn * want).abs() > 0.9999, "axis {k}: {got:?}");
        }
        assert!((f.axes.determinant() - 1.0).abs() < 1e-9);
        let p = points[17];
        let back = f.to_world(f.to_local(p));
        assert!((Vec3::from(back) - Vec3::from(p)).length() < 2e-3, "{back:?} {p:?}");
    }

    #[test]
    fn an_axis_aligned_model_keeps_its_axes() {
        let points: Vec<[f32; 3]> =
            (0..100).map(|i| [(i % 10) as f32, (i / 10) as f32 * 3.0, if i % 2 == 0 { 0.0 } else { 1.0 }]).collect();
        assert_eq!(Frame::of(&points).axes, DMat3::IDENTITY);
    }
}

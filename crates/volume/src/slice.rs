//! Slices of a volume across the patient's axes, as radiology viewers show them: axial (across
//! S, anterior up, the patient's right on the left), coronal (across P, superior up) and sagittal
//! (across L, superior up, anterior on the left). Each is resampled on a square grid of the
//! volume's finest spacing over the volume's extent in that plane (trilinear between voxel
//! centres, NaN outside), whatever the volume's own axes: an oblique or tilted series slices the
//! same way. Window and level turn the values into grey; the presets are those of CT angiography,
//! soft tissue and bone, and for MR the 1st to 99th percentile of the values.

use glam::{DVec3, DVec4};

use crate::Volume;

/// One of the three patient planes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Plane {
    Axial,
    Coronal,
    Sagittal,
}

impl Plane {
    pub const ALL: [Plane; 3] = [Plane::Axial, Plane::Coronal, Plane::Sagittal];

    pub fn name(self) -> &'static str {
        match self {
            Plane::Axial => "axial",
            Plane::Coronal => "coronal",
            Plane::Sagittal => "sagittal",
        }
    }

    pub fn parse(s: &str) -> Option<Plane> {
        Plane::ALL.into_iter().find(|p| p.name() == s.trim().to_ascii_lowercase())
    }

    /// The LPS axis across the plane (0 L, 1 P, 2 S), and the axes along its columns and rows
    /// with the direction each runs in on screen.
    fn axes(self) -> (usize, (usize, f64), (usize, f64)) {
        match self {
            // Columns run toward the patient's left, rows toward posterior: anterior up.
            Plane::Axial => (2, (0, 1.0), (1, 1.0)),
            // Rows run toward inferior: superior up.
            Plane::Coronal => (1, (0, 1.0), (2, -1.0)),
            // Columns run toward posterior: anterior on the left.
            Plane::Sagittal => (0, (1, 1.0), (2, -1.0)),
        }
    }

    /// The LPS letter of the axis across it, for readouts ("S 12.0 mm").
    pub fn letter(self) -> char {
        ['L', 'P', 'S'][self.axes().0]
    }
}

/// A slice: values on a grid of `width` × `height` pixels, row by row from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    pub plane: Plane,
    /// Where it is along the plane's axis, mm (LPS).
    pub at: f64,
    pub width: usize,
    pub height: usize,
    /// The side of a pixel, mm.
    pub pixel: f64,
    /// NaN outside the volume.
    pub values: Vec<f32>,
    /// The LPS point of the top-left pixel's centre, and the steps of one column and one row.
    pub corner: DVec3,
    pub step_column: DVec3,
    pub step_row: DVec3,
}

impl Slice {
    /// The LPS point at a pixel position (fractional; pixel centres at whole numbers).
    pub fn point(&self, column: f64, row: f64) -> DVec3 {
        self.corner + self.step_column * column + self.step_row * row
    }

    /// The pixel position of an LPS point (its distance from the plane ignored).
    pub fn pixel_of(&self, p: DVec3) -> (f64, f64) {
        let d = p - self.corner;
        (d.dot(self.step_column) / self.pixel / self.pixel, d.dot(self.step_row) / self.pixel / self.pixel)
    }

    /// The value at a pixel, if it is inside the volume.
    pub fn value(&self, column: usize, row: usize) -> Option<f32> {
        (column < self.width && row < self.height)
            .then(|| self.values[row * self.width + column])
            .filter(|v| !v.is_nan())
    }

    /// Grey RGBA pixels for `window` (the width of the values shown from black to white) and
    /// `level` (its centre); outside the volume is transparent.
    pub fn rgba(&self, window: f32, level: f32) -> Vec<u8> {
        let w = window.max(f32::MIN_POSITIVE);
        let low = level - 0.5 * w;
        let mut out = Vec::with_capacity(self.values.len() * 4);
        for &v in &self.values {
            if v.is_nan() {
                out.extend_from_slice(&[0, 0, 0, 0]);
            } else {
                let g = (((v - low) / w).clamp(0.0, 1.0) * 255.0).round() as u8;
                out.extend_from_slice(&[g, g, g, 255]);
            }
        }
        out
    }
}

/// The volume's extent along the LPS axes (of its voxel centres), mm.
pub fn extent(volume: &Volume) -> (DVec3, DVec3) {
    let [nx, ny, nz] = volume.dims.map(|n| n.saturating_sub(1) as f64);
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for c in 0..8 {
        let ijk = DVec3::new(
            if c & 1 == 0 { 0.0 } else { nx },
            if c & 2 == 0 { 0.0 } else { ny },
            if c & 4 == 0 { 0.0 } else { nz },
        );
        let p = volume.position(ijk);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}

/// The most pixels a slice has along a side.
pub const MAX_SIDE: usize = 1024;

/// The slice of `plane` at `at` mm along its axis (clamped to the volume), resampled at the
/// volume's finest spacing (coarser when a side would pass [`MAX_SIDE`]).
pub fn slice(volume: &Volume, plane: Plane, at: f64) -> Slice {
    let (across, (cu, cs), (ru, rs)) = plane.axes();
    let (lo, hi) = extent(volume);
    let spacing = volume.spacing();
    let finest = spacing.iter().copied().fold(f64::INFINITY, f64::min).max(1e-6);
    let span = hi - lo;
    let pixel = finest.max(span[cu] / MAX_SIDE as f64).max(span[ru] / MAX_SIDE as f64);
    let width = ((span[cu] / pixel).round() as usize + 1).clamp(1, MAX_SIDE);
    let height = ((span[ru] / pixel).round() as usize + 1).clamp(1, MAX_SIDE);
    let at = if at.is_finite() { at.clamp(lo[across], hi[across]) } else { 0.5 * (lo[across] + hi[across]) };
    let mut corner = DVec3::ZERO;
    corner[across] = at;
    corner[cu] = if cs > 0.0 { lo[cu] } else { hi[cu] };
    corner[ru] = if rs > 0.0 { lo[ru] } else { hi[ru] };
    let mut step_column = DVec3::ZERO;
    step_column[cu] = cs * pixel;
    let mut step_row = DVec3::ZERO;
    step_row[ru] = rs * pixel;
    let to_ijk = volume.ijk_to_lps.inverse();
    let mut values = vec![f32::NAN; width * height];
    let [nx, ny, nz] = volume.dims;
    let get = |i: usize, j: usize, k: usize| volume.values.get(i + nx * (j + ny * k));
    use rayon::prelude::*;
    values.par_chunks_mut(width).enumerate().for_each(|(row, out)| {
        for (column, o) in out.iter_mut().enumerate() {
            let p = corner + step_column * column as f64 + step_row * row as f64;
            let q = to_ijk * DVec4::new(p.x, p.y, p.z, 1.0);
            *o = trilinear([q.x, q.y, q.z], [nx, ny, nz], &get);
        }
    });
    Slice { plane, at, width, height, pixel, values, corner, step_column, step_row }
}

/// The value at fractional voxel indices (NaN outside the voxel centres' box, with half a voxel
/// of tolerance at the faces, where the nearest centre's value is taken).
fn trilinear(q: [f64; 3], dims: [usize; 3], get: &impl Fn(usize, usize, usize) -> f32) -> f32 {
    let mut base = [0usize; 3];
    let mut frac = [0.0f64; 3];
    for a in 0..3 {
        let n = dims[a] as f64;
        if !(q[a] >= -0.5 && q[a] <= n - 0.5) {
            return f32::NAN;
        }
        let x = q[a].clamp(0.0, n - 1.0);
        let b = (x.floor() as usize).min(dims[a].saturating_sub(2));
        base[a] = b;
        frac[a] = if dims[a] > 1 { x - b as f64 } else { 0.0 };
    }
    let mut sum = 0.0f64;
    for c in 0..8 {
        let mut w = 1.0;
        let mut idx = [0usize; 3];
        for a in 0..3 {
            let up = (c >> a) & 1 == 1;
            w *= if up { frac[a] } else { 1.0 - frac[a] };
            idx[a] = (base[a] + usize::from(up)).min(dims[a] - 1);
        }
        if w > 0.0 {
            sum += w * f64::from(get(idx[0], idx[1], idx[2]));
        }
    }
    sum as f32
}

/// Window and level presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// CT angiography: contrast-filled vessels bright, bone brighter (W 600, L 170 HU).
    CtAngio,
    SoftTissue,
    Bone,
    /// The 1st to 99th percentile of the volume's values (MR, or anything without units).
    Auto,
}

impl Preset {
    pub const ALL: [Preset; 4] = [Preset::CtAngio, Preset::SoftTissue, Preset::Bone, Preset::Auto];

    pub fn name(self) -> &'static str {
        match self {
            Preset::CtAngio => "CT angio",
            Preset::SoftTissue => "soft tissue",
            Preset::Bone => "bone",
            Preset::Auto => "MR / auto",
        }
    }

    /// (window, level).
    pub fn window(self, volume: &Volume) -> (f32, f32) {
        match self {
            Preset::CtAngio => (600.0, 170.0),
            Preset::SoftTissue => (400.0, 40.0),
            Preset::Bone => (1800.0, 400.0),
            Preset::Auto => {
                let (lo, hi) = percentiles(volume);
                ((hi - lo).max(f32::MIN_POSITIVE), 0.5 * (lo + hi))
            }
        }
    }
}

/// The 1st and 99th percentiles of (a sample of at most a million of) the volume's finite values.
fn percentiles(volume: &Volume) -> (f32, f32) {
    let n = volume.values.len();
    let stride = (n / 1_000_000).max(1);
    let mut v: Vec<f32> = (0..n).step_by(stride).map(|i| volume.values.get(i)).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_unstable_by(f32::total_cmp);
    let at = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    (at(0.01), at(0.99))
}

/// The default window of a volume: CT angio for CT values (a minimum at or below −900, air in
/// Hounsfield units), else the percentiles.
pub fn default_window(volume: &Volume) -> (f32, f32) {
    default_preset(volume).window(volume)
}

/// The preset [`default_window`] takes.
pub fn default_preset(volume: &Volume) -> Preset {
    let [lo, _] = volume.range();
    if lo <= -900.0 { Preset::CtAngio } else { Preset::Auto }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat4;

    /// A volume whose value is its voxel's LPS x + 10 y + 100 z (mm), on a grid turned 90° about
    /// S and spaced 1, 2, 3 mm.
    fn ramp() -> Volume {
        let dims = [4, 5, 6];
        // i runs toward posterior (y), j toward right (−x), k toward superior (z).
        let m = DMat4::from_cols(
            DVec4::new(0.0, 1.0, 0.0, 0.0),
            DVec4::new(-2.0, 0.0, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 3.0, 0.0),
            DVec4::new(10.0, 20.0, 30.0, 1.0),
        );
        let mut values = Vec::new();
        for k in 0..6 {
            for j in 0..5 {
                for i in 0..4 {
                    let p = m.transform_point3(DVec3::new(i as f64, j as f64, k as f64));
                    values.push((p.x + 10.0 * p.y + 100.0 * p.z) as f32);
                }
            }
        }
        Volume::made(dims, values, m, "a ramp")
    }

    #[test]
    fn each_plane_is_laid_out_as_radiology_shows_it_and_holds_the_values_there() {
        let v = ramp();
        let (lo, hi) = extent(&v);
        assert_eq!((lo, hi), (DVec3::new(2.0, 20.0, 30.0), DVec3::new(10.0, 23.0, 45.0)));
        let a = slice(&v, Plane::Axial, 36.0);
        assert_eq!((a.width, a.height, a.pixel), (9, 4, 1.0));
        // Top left: the patient's right (least x) and anterior (least y).
        assert_eq!(a.point(0.0, 0.0), DVec3::new(2.0, 20.0, 36.0));
        for (c, r) in [(0usize, 0usize), (3, 2), (8, 3)] {
            let p = a.point(c as f64, r as f64);
            let want = (p.x + 10.0 * p.y + 100.0 * p.z) as f32;
            assert!((a.value(c, r).unwrap() - want).abs() < 1e-3, "axial ({c}, {r})");
        }
        let c = slice(&v, Plane::Coronal, 21.5);
        // Superior up: the top row is the greatest z.
        assert_eq!(c.point(0.0, 0.0), DVec3::new(2.0, 21.5, 45.0));
        assert!((c.value(2, 3).unwrap() - (4.0 + 215.0 + 4200.0)).abs() < 1e-3);
        let s = slice(&v, Plane::Sagittal, 1e9);
        assert_eq!(s.at, 10.0, "clamped into the volume");
        assert_eq!(s.point(0.0, 0.0), DVec3::new(10.0, 20.0, 45.0), "anterior on the left, superior up");
        let (col, row) = s.pixel_of(DVec3::new(10.0, 22.0, 40.0));
        assert!((col - 2.0).abs() < 1e-9 && (row - 5.0).abs() < 1e-9);
        // Grey from the window; outside the volume is transparent.
        let rgba = a.rgba(100.0, a.values[0]);
        assert_eq!(&rgba[..4], &[128, 128, 128, 255]);
        assert_eq!(Plane::parse("Coronal"), Some(Plane::Coronal));
        assert_eq!(Plane::Axial.letter(), 'S');
    }

    #[test]
    fn the_default_window_is_ct_angio_for_hounsfield_units() {
        let mut v = ramp();
        assert_eq!(default_window(&v).1, {
            let (lo, hi) = percentiles(&v);
            0.5 * (lo + hi)
        });
        v.values = (0..v.values.len()).map(|i| if i == 0 { -1024.0 } else { 40.0 }).collect::<Vec<f32>>().into();
        assert_eq!(default_window(&v), (600.0, 170.0));
    }
}

//! Seeded vessel segmentation of a grey-level volume (a CT or MR angiogram): confidence-connected
//! region growing, as ITK's ConfidenceConnectedImageFilter does it (Yoo et al., "Confidence
//! connected region growing", ITK Software Guide §9.1.3): the voxels connected to the seeds
//! (6-connected) whose values lie within the mean ± a multiple of the standard deviation of the
//! region so far, the statistics taken first around the seeds and then again over the grown
//! region, a few times. Every seed grows in the same pass, so several branches come in one run
//! (VMTK's level sets take a branch at a time). Stoppers are balls the region may not enter, and
//! a box of interest bounds it. Contrast-filled vessels lie far above soft tissue and far below
//! bone in Hounsfield units, so the range keeps the region out of both where they touch at a
//! CTA's resolution. The wall is then the image's own iso-surface at the half-maximum between the
//! region's mean and the mean just outside it, near the region only ([`wall_field`]): the middle
//! of the wall's partial-volume ramp, between voxel centres, not the voxels' faces, which region
//! growing alone would give (it leaves out the wall's half-bright voxels: 78 % of a 3 mm tube).
//!
//! Tuned on synthetic CTAs only (branching tubes of contrast over soft tissue with noise, blur and
//! a touching bone, in the tests); no real CT was used.

use std::collections::VecDeque;

use glam::DVec3;

use crate::Volume;
use crate::error::ErrorKind;

/// How to segment.
#[derive(Clone)]
pub struct SegmentOptions {
    /// Where the vessel is, LPS mm (at least one).
    pub seeds: Vec<DVec3>,
    /// Where the region must stop, LPS mm: a ball of `stop_radius` around each.
    pub stops: Vec<DVec3>,
    pub stop_radius: f64,
    /// The values that belong (inclusive); `None`: from the seeds' statistics.
    pub threshold: Option<(f32, f32)>,
    /// The multiple of the standard deviation around the mean (ITK's default is 2.5).
    pub multiplier: f32,
    /// Times the statistics are taken again over the grown region.
    pub iterations: u32,
    /// The box of interest, two LPS corners; the region stays inside.
    pub roi: Option<(DVec3, DVec3)>,
    pub cancel: vena_mesh::Cancel,
    pub progress: vena_mesh::Progress,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        SegmentOptions {
            seeds: Vec::new(),
            stops: Vec::new(),
            stop_radius: 2.0,
            threshold: None,
            multiplier: 2.5,
            iterations: 3,
            roi: None,
            cancel: vena_mesh::Cancel::never(),
            progress: vena_mesh::Progress::none(),
        }
    }
}

/// The segmented region.
#[derive(Debug, Clone)]
pub struct Segmented {
    /// 1 inside, 0 outside, on the volume's grid.
    pub mask: Vec<u8>,
    pub voxels: u64,
    /// The range of values taken in the end.
    pub range: (f32, f32),
    /// The region's mean and standard deviation.
    pub mean: f32,
    pub deviation: f32,
}

/// The voxel index nearest an LPS point, if it is inside the grid.
fn voxel(volume: &Volume, p: DVec3) -> Option<[usize; 3]> {
    let q = volume.ijk_to_lps.inverse().transform_point3(p).round();
    let d = volume.dims;
    (q.x >= 0.0 && q.y >= 0.0 && q.z >= 0.0 && (q.x as usize) < d[0] && (q.y as usize) < d[1] && (q.z as usize) < d[2])
        .then(|| [q.x as usize, q.y as usize, q.z as usize])
}

pub fn segment(volume: &Volume, options: &SegmentOptions) -> Result<Segmented, ErrorKind> {
    let [nx, ny, nz] = volume.dims;
    let n = nx * ny * nz;
    if options.seeds.is_empty() {
        return Err(ErrorKind::Unsupported("give a seed inside the vessel (--seed x,y,z in LPS mm)".into()));
    }
    let mut seeds = Vec::new();
    for s in &options.seeds {
        let v = voxel(volume, *s).ok_or_else(|| {
            ErrorKind::Unsupported(format!("the seed {:.1},{:.1},{:.1} mm is outside the volume", s.x, s.y, s.z))
        })?;
        seeds.push(v);
    }
    let index = |[i, j, k]: [usize; 3]| i + nx * (j + ny * k);
    // Voxels the region may not enter: outside the box of interest, or within a stopper.
    let to_ijk = volume.ijk_to_lps.inverse();
    let (lo, hi) = match options.roi {
        Some((a, b)) => {
            let (a, b) = (to_ijk.transform_point3(a), to_ijk.transform_point3(b));
            let (l, h) = (a.min(b).floor().max(DVec3::ZERO), a.max(b).ceil());
            (
                [l.x as usize, l.y as usize, l.z as usize],
                [(h.x as usize).min(nx - 1), (h.y as usize).min(ny - 1), (h.z as usize).min(nz - 1)],
            )
        }
        None => ([0; 3], [nx - 1, ny - 1, nz - 1]),
    };
    let mut barred = vec![false; 0];
    if !options.stops.is_empty() {
        barred = vec![false; n];
        let r = options.stop_radius.max(0.0);
        let reach = volume.spacing().map(|s| (r / s.max(1e-9)).ceil() as i64 + 1);
        for s in &options.stops {
            let c = to_ijk.transform_point3(*s).round();
            for dk in -reach[2]..=reach[2] {
                for dj in -reach[1]..=reach[1] {
                    for di in -reach[0]..=reach[0] {
                        let (i, j, k) = (c.x as i64 + di, c.y as i64 + dj, c.z as i64 + dk);
                        if i < 0 || j < 0 || k < 0 || i >= nx as i64 || j >= ny as i64 || k >= nz as i64 {
                            continue;
                        }
                        let p = volume.position(DVec3::new(i as f64, j as f64, k as f64));
                        if p.distance(*s) <= r {
                            barred[index([i as usize, j as usize, k as usize])] = true;
                        }
                    }
                }
            }
        }
    }
    for (s, v) in options.seeds.iter().zip(&seeds) {
        if (0..3).any(|a| v[a] < lo[a] || v[a] > hi[a]) {
            return Err(ErrorKind::Unsupported(format!(
                "the seed {:.1},{:.1},{:.1} mm is outside the box of interest (--roi)",
                s.x, s.y, s.z
            )));
        }
        if !barred.is_empty() && barred[index(*v)] {
            return Err(ErrorKind::Unsupported(format!(
                "the seed {:.1},{:.1},{:.1} mm is within a stopper (--stop)",
                s.x, s.y, s.z
            )));
        }
    }
    // The first statistics: the seeds' neighbourhoods (a radius of one voxel), as ITK takes them.
    let mut around = Vec::new();
    for &[i, j, k] in &seeds {
        for dk in -1i64..=1 {
            for dj in -1i64..=1 {
                for di in -1i64..=1 {
                    let (a, b, c) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                    if a >= 0 && b >= 0 && c >= 0 && (a as usize) < nx && (b as usize) < ny && (c as usize) < nz {
                        let v = volume.values.get(index([a as usize, b as usize, c as usize]));
                        if v.is_finite() {
                            around.push(f64::from(v));
                        }
                    }
                }
            }
        }
    }
    let stats = |values: &mut dyn Iterator<Item = f64>| {
        let (mut count, mut sum, mut sq) = (0u64, 0.0f64, 0.0f64);
        for v in values {
            count += 1;
            sum += v;
            sq += v * v;
        }
        let mean = sum / count.max(1) as f64;
        let var = (sq / count.max(1) as f64 - mean * mean).max(0.0);
        (mean, var.sqrt())
    };
    let (mut mean, mut deviation) = stats(&mut around.iter().copied());
    let mut range = match options.threshold {
        Some(r) => r,
        None => {
            let m = f64::from(options.multiplier);
            ((mean - m * deviation) as f32, (mean + m * deviation) as f32)
        }
    };
    let rounds = if options.threshold.is_some() { 1 } else { options.iterations.max(1) + 1 };
    let mut mask = vec![0u8; n];
    for round in 0..rounds {
        options.progress.report("Growing the region", round as f32 / rounds as f32);
        mask.iter_mut().for_each(|m| *m = 0);
        let inside = |v: f32| v.is_finite() && v >= range.0 && v <= range.1;
        let mut queue: VecDeque<[usize; 3]> = VecDeque::new();
        for &s in &seeds {
            if mask[index(s)] == 0 {
                mask[index(s)] = 1;
                queue.push_back(s);
            }
        }
        let mut grown = 0u64;
        while let Some([i, j, k]) = queue.pop_front() {
            grown += 1;
            if grown % (1 << 20) == 0 && options.cancel.is_cancelled() {
                return Err(ErrorKind::Cancelled);
            }
            let mut visit = |a: usize, b: usize, c: usize| {
                let at = index([a, b, c]);
                if mask[at] == 0 && (barred.is_empty() || !barred[at]) && inside(volume.values.get(at)) {
                    mask[at] = 1;
                    queue.push_back([a, b, c]);
                }
            };
            if i > lo[0] {
                visit(i - 1, j, k);
            }
            if i < hi[0] {
                visit(i + 1, j, k);
            }
            if j > lo[1] {
                visit(i, j - 1, k);
            }
            if j < hi[1] {
                visit(i, j + 1, k);
            }
            if k > lo[2] {
                visit(i, j, k - 1);
            }
            if k < hi[2] {
                visit(i, j, k + 1);
            }
        }
        (mean, deviation) = stats(&mut (0..n).filter(|&i| mask[i] == 1).map(|i| f64::from(volume.values.get(i))));
        if round + 1 < rounds {
            let m = f64::from(options.multiplier);
            range = ((mean - m * deviation) as f32, (mean + m * deviation) as f32);
        }
    }
    let voxels = mask.iter().map(|&m| u64::from(m)).sum();
    Ok(Segmented { mask, voxels, range, mean: mean as f32, deviation: deviation as f32 })
}

/// The field whose iso-surface at the returned level is the vessel's wall: the image's own values
/// in the region and two voxels around it, at the level halfway between the region's mean and
/// the mean of the voxels just outside it (the half-maximum of the wall's partial-volume ramp, so
/// the surface lies between voxel centres where the wall is, not on the voxels' faces). Values
/// above the region's range (bone, calcium beside the vessel) and everything farther away read as
/// the outside's mean, so they do not join the surface.
pub fn wall_field(volume: &Volume, seg: &Segmented) -> (Volume, f32) {
    let [nx, ny, nz] = volume.dims;
    let n = nx * ny * nz;
    let mut near = seg.mask.clone();
    for _ in 0..2 {
        let was = near.clone();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let at = i + nx * (j + ny * k);
                    if was[at] != 0 {
                        continue;
                    }
                    let touches = (i > 0 && was[at - 1] != 0)
                        || (i + 1 < nx && was[at + 1] != 0)
                        || (j > 0 && was[at - nx] != 0)
                        || (j + 1 < ny && was[at + nx] != 0)
                        || (k > 0 && was[at - nx * ny] != 0)
                        || (k + 1 < nz && was[at + nx * ny] != 0);
                    if touches {
                        near[at] = 2;
                    }
                }
            }
        }
    }
    let (mut sum, mut count) = (0.0f64, 0u64);
    for at in 0..n {
        let v = volume.values.get(at);
        if near[at] == 2 && v.is_finite() && v < seg.range.0 {
            sum += f64::from(v);
            count += 1;
        }
    }
    let outside = if count > 0 { (sum / count as f64) as f32 } else { seg.range.0 - 3.0 * seg.deviation.max(1.0) };
    let level = 0.5 * (seg.mean + outside);
    // Far above the region (six of its deviations: bone, calcium) is not vessel; a voxel of noise
    // just above the range, inside the vessel, is.
    let bright = seg.range.1.max(seg.mean + 6.0 * seg.deviation);
    let values: Vec<f32> = (0..n)
        .map(|at| {
            let v = volume.values.get(at);
            match near[at] {
                0 => outside,
                _ if !v.is_finite() || v > bright && seg.mask[at] == 0 => outside,
                _ => v.min(seg.range.1),
            }
        })
        .collect();
    // Only what joins the region: a bright voxel of noise in the shell is not a piece of vessel.
    let mut values = values;
    let mut joined = seg.mask.clone();
    let mut queue: VecDeque<usize> = (0..n).filter(|&at| joined[at] != 0).collect();
    while let Some(at) = queue.pop_front() {
        let (i, j, k) = (at % nx, (at / nx) % ny, at / (nx * ny));
        let mut step = |to: usize| {
            if joined[to] == 0 && near[to] != 0 && values[to] >= level {
                joined[to] = 1;
                queue.push_back(to);
            }
        };
        if i > 0 {
            step(at - 1);
        }
        if i + 1 < nx {
            step(at + 1);
        }
        if j > 0 {
            step(at - nx);
        }
        if j + 1 < ny {
            step(at + nx);
        }
        if k > 0 {
            step(at - nx * ny);
        }
        if k + 1 < nz {
            step(at + nx * ny);
        }
    }
    for (v, &j) in values.iter_mut().zip(&joined) {
        if j == 0 && *v >= level {
            *v = outside;
        }
    }
    (Volume::made(volume.dims, values, volume.ijk_to_lps, &volume.placement), level)
}

/// The Dice coefficient of two masks on one grid.
pub fn dice(a: &[u8], b: &[u8]) -> f64 {
    let (mut both, mut sum) = (0u64, 0u64);
    for (&x, &y) in a.iter().zip(b) {
        both += u64::from(x != 0 && y != 0);
        sum += u64::from(x != 0) + u64::from(y != 0);
    }
    if sum == 0 { 1.0 } else { 2.0 * both as f64 / sum as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat4, DVec4};

    /// A synthetic CTA: a Y of contrast (300 HU, radius 4 mm) over soft tissue (40 HU), noise of
    /// σ 20 HU, a bone block (1000 HU) touching one branch; 1 mm voxels.
    fn cta() -> (Volume, Vec<u8>) {
        let dims = [48, 48, 60];
        let m = DMat4::from_cols(DVec4::X, DVec4::Y, DVec4::Z, DVec4::new(-24.0, -24.0, 0.0, 1.0));
        let trunk = (DVec3::new(0.0, 0.0, 2.0), DVec3::new(0.0, 0.0, 30.0));
        let left = (DVec3::new(0.0, 0.0, 30.0), DVec3::new(-14.0, 0.0, 58.0));
        let right = (DVec3::new(0.0, 0.0, 30.0), DVec3::new(14.0, 0.0, 58.0));
        let dist = |p: DVec3, (a, b): (DVec3, DVec3)| {
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            p.distance(a + (b - a) * t)
        };
        let mut values = Vec::new();
        let mut truth = Vec::new();
        let mut state = 12345u64;
        let mut noise = || {
            // A sum of uniforms: close enough to a Gaussian of σ 1.
            let mut s = 0.0;
            for _ in 0..12 {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                s += (state >> 11) as f64 / (1u64 << 53) as f64;
            }
            s - 6.0
        };
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let p = m.transform_point3(DVec3::new(i as f64, j as f64, k as f64));
                    let d = dist(p, trunk).min(dist(p, left)).min(dist(p, right));
                    let vessel = d <= 4.0;
                    // The bone touches the right branch from outside.
                    let bone = p.x > 12.0 && p.x < 20.0 && p.y > 4.0 - 1.0 && p.z > 44.0 && p.z < 54.0 && !vessel;
                    // Partial volume across the wall: a ramp over one voxel.
                    let wall = (4.5 - d).clamp(0.0, 1.0);
                    let v = if bone { 1000.0 } else { 40.0 + 260.0 * wall };
                    values.push((v + 20.0 * noise()) as f32);
                    truth.push(u8::from(vessel));
                }
            }
        }
        (Volume::made(dims, values, m, "a synthetic CTA"), truth)
    }

    #[test]
    fn one_seed_follows_both_branches_and_stays_out_of_the_bone() {
        let (volume, truth) = cta();
        let options = SegmentOptions { seeds: vec![DVec3::new(0.0, 0.0, 10.0)], ..Default::default() };
        let seg = segment(&volume, &options).unwrap();
        let d = dice(&seg.mask, &truth);
        assert!(d > 0.9, "Dice {d} (range {:?})", seg.range);
        // Nothing of the bone.
        let bone = (0..seg.mask.len()).filter(|&i| seg.mask[i] == 1 && volume.values.get(i) > 700.0).count();
        assert_eq!(bone, 0);
        // Both branches' ends are reached.
        for end in [DVec3::new(-13.0, 0.0, 56.0), DVec3::new(13.0, 0.0, 56.0)] {
            let v = voxel(&volume, end).unwrap();
            assert_eq!(seg.mask[v[0] + 48 * (v[1] + 48 * v[2])], 1, "{end}");
        }
        // A stopper at the left branch keeps the region out of what lies past it.
        let stopped = segment(
            &volume,
            &SegmentOptions { stops: vec![DVec3::new(-7.0, 0.0, 44.0)], stop_radius: 6.0, ..options.clone() },
        )
        .unwrap();
        let past = voxel(&volume, DVec3::new(-13.0, 0.0, 56.0)).unwrap();
        assert_eq!(stopped.mask[past[0] + 48 * (past[1] + 48 * past[2])], 0);
        assert!(stopped.voxels < seg.voxels);
        // The box of interest bounds it; a seed outside is refused with the reason.
        let boxed = segment(
            &volume,
            &SegmentOptions {
                roi: Some((DVec3::new(-24.0, -24.0, 0.0), DVec3::new(24.0, 24.0, 20.0))),
                ..options.clone()
            },
        )
        .unwrap();
        assert!(boxed.voxels < seg.voxels / 2);
        let e =
            segment(&volume, &SegmentOptions { seeds: vec![DVec3::splat(500.0)], ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("outside the volume"), "{e}");
        // The wall's surface is one closed vessel, its volume within 6 % of the true one (the
        // half-maximum of the partial-volume ramp is where the wall is).
        let (field, level) = wall_field(&volume, &seg);
        let made = crate::surface(
            &field,
            &crate::SurfaceOptions {
                level: Some(level),
                inside: crate::Inside::Above,
                smooth: 10,
                ..Default::default()
            },
        )
        .unwrap();
        let topology = vena_mesh::Topology::build(made.mesh.positions.len(), &made.mesh.triangles);
        assert!(topology.is_closed_and_consistent());
        let enclosed: f64 = made
            .mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| DVec3::from(made.mesh.positions[i as usize].map(f64::from)));
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        let truth_volume = truth.iter().map(|&t| f64::from(t)).sum::<f64>();
        assert!((enclosed / truth_volume - 1.0).abs() < 0.06, "{enclosed} mm³ against {truth_volume}");
    }
}

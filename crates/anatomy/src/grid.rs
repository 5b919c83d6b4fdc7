//! The inside of the (capped) surface on a voxel grid, and each inside voxel's distance to the
//! wall (an exact Euclidean distance transform). The paths run through this grid; the exact
//! geometry comes back afterwards from the surface itself.

use glam::Vec3;
use rayon::prelude::*;

use crate::AnatomyError;
use crate::Cancel;

/// Voxels of empty space kept around the surface, so that every inside voxel has 26 neighbours.
const MARGIN: usize = 2;

pub(crate) struct Grid {
    /// The centre of voxel (0, 0, 0).
    pub origin: Vec3,
    pub voxel: f32,
    pub dims: [usize; 3],
    pub inside: Vec<bool>,
    /// Voxels inside the surface twice (where it passes through itself): by parity they are
    /// outside, a hole where two of its parts cross, which the caller must warn of.
    pub twice: usize,
    /// Distance to the wall (world units) of each inside voxel's centre, about; 0 outside.
    pub radius: Vec<f32>,
}

impl Grid {
    pub fn dims_for(lo: Vec3, hi: Vec3, voxel: f32) -> [usize; 3] {
        ((hi - lo) / voxel).ceil().as_uvec3().to_array().map(|d| d as usize + 1 + 2 * MARGIN)
    }

    /// Voxelises the closed surface `triangles` by ray parity along z, one ray per column of
    /// voxels (whichever way the triangles face), and counts the voxels that parity leaves out
    /// though the winding number of an outward surface says they are inside (twice).
    pub fn build(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        lo: Vec3,
        voxel: f32,
        dims: [usize; 3],
        cancel: &Cancel,
    ) -> Result<Grid, AnatomyError> {
        let origin = lo - Vec3::splat(MARGIN as f32 * voxel);
        let [nx, ny, nz] = dims;
        // Every ray crossing: (column, z, +1 entering an outward surface upward or -1 leaving).
        let mut crossings: Vec<(u32, f32, i8)> = triangles
            .par_chunks(4096)
            .flat_map_iter(|chunk| {
                let mut out = Vec::new();
                for t in chunk {
                    column_crossings(positions, *t, origin, voxel, [nx, ny], &mut out);
                }
                out
            })
            .collect();
        cancel.check()?;
        crossings.par_sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let mut inside = vec![false; nx * ny * nz];
        let mut twice = 0;
        let mut k = 0;
        while k < crossings.len() {
            let column = crossings[k].0;
            let mut end = k;
            while end < crossings.len() && crossings[end].0 == column {
                end += 1;
            }
            let zs = &crossings[k..end];
            // An odd count means a hole the caps did not close: the column is left outside.
            if zs.len().is_multiple_of(2) {
                let (x, y) = (column as usize % nx, column as usize / nx);
                let mut winding = 0i32;
                for (c, pair) in zs.windows(2).enumerate() {
                    winding += i32::from(pair[0].2);
                    let odd = c % 2 == 0;
                    if !odd && winding == 0 {
                        continue;
                    }
                    // The union of a surface that passes through itself would join parts of the
                    // vessel that only cross (and shortcut a loop): parity keeps them apart.
                    let first = ((pair[0].1 - origin.z) / voxel).ceil().max(0.0) as usize;
                    let last = ((pair[1].1 - origin.z) / voxel).floor().min((nz - 1) as f32);
                    if last < 0.0 {
                        continue;
                    }
                    if odd {
                        for z in first..=last as usize {
                            inside[x + nx * (y + ny * z)] = true;
                        }
                    } else {
                        twice += (last as usize + 1).saturating_sub(first);
                    }
                }
            }
            k = end;
        }
        cancel.check()?;
        let squared = distance_transform(&inside, dims);
        let radius = squared
            .par_iter()
            .zip(inside.par_iter())
            .map(|(&d2, &is)| if is { ((d2.sqrt() - 0.5) * voxel).max(0.25 * voxel) } else { 0.0 })
            .collect();
        Ok(Grid { origin, voxel, dims, inside, twice, radius })
    }

    pub fn index(&self, [x, y, z]: [usize; 3]) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    pub fn coords(&self, i: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [i % nx, (i / nx) % ny, i / (nx * ny)]
    }

    pub fn centre(&self, i: usize) -> Vec3 {
        let [x, y, z] = self.coords(i);
        self.origin + Vec3::new(x as f32, y as f32, z as f32) * self.voxel
    }

    /// The inside voxel nearest `p` within `reach` (world units), if any.
    pub fn nearest_inside(&self, p: Vec3, reach: f32) -> Option<usize> {
        let c = ((p - self.origin) / self.voxel).round();
        let r = ((reach / self.voxel).ceil() + 1.0).min(1e9) as i64;
        // The search box, clipped to the grid: however large the reach, the work is bounded by it.
        let span = |axis: usize, centre: f32| {
            let centre = (centre as f64).clamp(-1e12, 1e12) as i64;
            let lo = (centre - r).max(0);
            let hi = (centre + r).min(self.dims[axis] as i64 - 1);
            lo..=hi
        };
        let mut best: Option<(f32, usize)> = None;
        for z in span(2, c.z) {
            for y in span(1, c.y) {
                for x in span(0, c.x) {
                    let i = self.index([x as usize, y as usize, z as usize]);
                    if !self.inside[i] {
                        continue;
                    }
                    let d = (self.centre(i) - p).length_squared();
                    if best.is_none_or(|(b, _)| d < b) {
                        best = Some((d, i));
                    }
                }
            }
        }
        best.map(|(_, i)| i)
    }

    pub fn inside_count(&self) -> usize {
        self.inside.par_iter().filter(|&&b| b).count()
    }
}

/// The sign of the 2-D edge function of the edge between vertices `ia` and `ib` at `p`, with
/// ties broken by Simulation of Simplicity (p moved by (ε, ε²)), computed in one canonical vertex
/// order so that the two triangles of an edge agree exactly: every column ray then meets a closed
/// surface an even number of times, through edges and vertices too.
fn edge_sign(p: [f64; 2], (ia, a): (u32, [f64; 2]), (ib, b): (u32, [f64; 2])) -> i8 {
    let (lo, hi, flip) = if ia < ib { (a, b, false) } else { (b, a, true) };
    let w = (hi[0] - lo[0]) * (p[1] - lo[1]) - (hi[1] - lo[1]) * (p[0] - lo[0]);
    let s = if w > 0.0 {
        1
    } else if w < 0.0 {
        -1
    } else {
        let d = -(hi[1] - lo[1]);
        if d > 0.0 {
            1
        } else if d < 0.0 {
            -1
        } else if hi[0] > lo[0] {
            1
        } else if hi[0] < lo[0] {
            -1
        } else {
            0
        }
    };
    if flip { -s } else { s }
}

fn column_crossings(
    positions: &[Vec3],
    t: [u32; 3],
    origin: Vec3,
    voxel: f32,
    [nx, ny]: [usize; 2],
    out: &mut Vec<(u32, f32, i8)>,
) {
    let p = t.map(|i| positions[i as usize]);
    let xy = p.map(|v| [f64::from(v.x), f64::from(v.y)]);
    let (o, h) = ([f64::from(origin.x), f64::from(origin.y)], f64::from(voxel));
    let min = [xy[0][0].min(xy[1][0]).min(xy[2][0]), xy[0][1].min(xy[1][1]).min(xy[2][1])];
    let max = [xy[0][0].max(xy[1][0]).max(xy[2][0]), xy[0][1].max(xy[1][1]).max(xy[2][1])];
    let i0 = ((min[0] - o[0]) / h).ceil().max(0.0) as usize;
    let i1 = ((max[0] - o[0]) / h).floor().min((nx - 1) as f64);
    let j0 = ((min[1] - o[1]) / h).ceil().max(0.0) as usize;
    let j1 = ((max[1] - o[1]) / h).floor().min((ny - 1) as f64);
    if i1 < 0.0 || j1 < 0.0 {
        return;
    }
    let edge = |k: usize| (t[k], xy[k]);
    for j in j0..=j1 as usize {
        for i in i0..=i1 as usize {
            let q = [o[0] + i as f64 * h, o[1] + j as f64 * h];
            let s = [edge_sign(q, edge(1), edge(2)), edge_sign(q, edge(2), edge(0)), edge_sign(q, edge(0), edge(1))];
            if s[0] == 0 || s[0] != s[1] || s[1] != s[2] {
                continue;
            }
            // Barycentric weights (opposite each corner) give the height of the crossing.
            let area = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
            let w = [area(xy[1], xy[2]), area(xy[2], xy[0]), area(xy[0], xy[1])];
            let sum = w[0] + w[1] + w[2];
            let z = if sum.abs() > 0.0 {
                (w[0] * f64::from(p[0].z) + w[1] * f64::from(p[1].z) + w[2] * f64::from(p[2].z)) / sum
            } else {
                f64::from(p[0].z + p[1].z + p[2].z) / 3.0
            };
            // Seen from above, a counter-clockwise triangle faces up: an upward ray leaves there.
            out.push(((i + nx * j) as u32, z as f32, -s[0]));
        }
    }
}

/// Squared distance (in voxels) from each voxel to the nearest outside voxel: Felzenszwalb and
/// Huttenlocher's separable transform, one pass per axis.
fn distance_transform(inside: &[bool], [nx, ny, nz]: [usize; 3]) -> Vec<f32> {
    let mut d: Vec<f32> = inside.par_iter().map(|&b| if b { FAR } else { 0.0 }).collect();
    d.par_chunks_mut(nx).for_each(|line| {
        let mut s = Scratch::new(nx);
        s.transform(line);
    });
    d.par_chunks_mut(nx * ny).for_each(|slice| {
        let mut s = Scratch::new(ny);
        let mut line = vec![0.0; ny];
        for x in 0..nx {
            for y in 0..ny {
                line[y] = slice[x + nx * y];
            }
            s.transform(&mut line);
            for y in 0..ny {
                slice[x + nx * y] = line[y];
            }
        }
    });
    let mut s = Scratch::new(nz);
    let mut line = vec![0.0; nz];
    for i in 0..nx * ny {
        for z in 0..nz {
            line[z] = d[i + nx * ny * z];
        }
        s.transform(&mut line);
        for z in 0..nz {
            d[i + nx * ny * z] = line[z];
        }
    }
    d
}

/// What stands for "no outside voxel yet"; anything at or above [`FINITE`] is not a parabola.
const FAR: f32 = 1e20;
const FINITE: f32 = 1e19;

struct Scratch {
    v: Vec<usize>,
    z: Vec<f32>,
    f: Vec<f32>,
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        Scratch { v: vec![0; n], z: vec![0.0; n + 1], f: vec![0.0; n] }
    }

    /// The lower envelope of parabolas: line[q] = min_p (q - p)² + line[p], over the finite p.
    fn transform(&mut self, line: &mut [f32]) {
        let n = line.len();
        self.f[..n].copy_from_slice(line);
        let (v, z, f) = (&mut self.v, &mut self.z, &self.f);
        let mut k: isize = -1;
        for q in 0..n {
            if f[q] >= FINITE {
                continue;
            }
            loop {
                if k < 0 {
                    k = 0;
                    v[0] = q;
                    z[0] = f32::NEG_INFINITY;
                    z[1] = f32::INFINITY;
                    break;
                }
                let p = v[k as usize];
                let s = ((f[q] + (q * q) as f32) - (f[p] + (p * p) as f32)) / (2.0 * (q as f32 - p as f32));
                if s <= z[k as usize] {
                    k -= 1;
                    continue;
                }
                k += 1;
                v[k as usize] = q;
                z[k as usize] = s;
                z[k as usize + 1] = f32::INFINITY;
                break;
            }
        }
        if k < 0 {
            return;
        }
        let mut k = 0;
        for q in 0..n {
            while z[k + 1] < q as f32 {
                k += 1;
            }
            let p = v[k];
            line[q] = (q as f32 - p as f32).powi(2) + f[p];
        }
    }
}

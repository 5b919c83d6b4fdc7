//! The built-in sample: a neck-vein tree made the way segmentation pipelines make real ones — an
//! implicit surface (here a smooth union of tapered tubes along spline centre lines) contoured on a
//! voxel grid. It is closed, one component and outward facing, and each vessel is a group.
//!
//! Coordinates are millimetres in a patient frame: +x is the patient's left, +y superior, +z anterior.
//! The surface is extracted with [`crate::contour`]'s marching tetrahedra.

use std::collections::HashMap;

use glam::Vec3;

use crate::mesh::{Group, Mesh};
use crate::normals::compute_normals;

/// A centre-line point (mm) and the vessel's radius there.
type ControlPoint = ([f32; 3], f32);

/// A vessel: centre-line control points with the radius at each.
struct Vessel {
    name: &'static str,
    points: &'static [ControlPoint],
}

/// Right-side vessels; the left side mirrors them across x = 0 (slightly smaller, as the left
/// internal jugular usually is), and the central veins are listed on their own.
const RIGHT: &[Vessel] = &[
    Vessel {
        name: "internal jugular vein",
        points: &[
            ([-40.0, 126.0, -12.0], 6.8),
            ([-44.0, 112.0, -10.0], 5.6),
            ([-44.0, 90.0, -6.0], 5.4),
            ([-40.0, 62.0, -1.0], 6.0),
            ([-35.0, 34.0, 2.0], 6.6),
            ([-31.0, 12.0, 3.0], 7.4),
            ([-29.0, 0.0, 3.0], 7.6),
        ],
    },
    Vessel {
        name: "external jugular vein",
        points: &[
            ([-60.0, 108.0, 10.0], 2.6),
            ([-66.0, 84.0, 15.0], 3.0),
            ([-65.0, 56.0, 17.0], 3.2),
            ([-60.0, 28.0, 13.0], 3.4),
            ([-54.0, 8.0, 6.0], 3.5),
            ([-52.0, 1.0, 3.0], 3.6),
        ],
    },
    Vessel {
        name: "facial vein",
        points: &[
            ([-60.0, 116.0, 32.0], 2.2),
            ([-55.0, 104.0, 22.0], 2.5),
            ([-48.0, 94.0, 6.0], 2.8),
            ([-43.0, 88.0, -4.0], 3.0),
        ],
    },
    Vessel {
        name: "anterior jugular vein",
        points: &[
            ([-10.0, 92.0, 24.0], 1.8),
            ([-12.0, 60.0, 26.0], 2.0),
            ([-16.0, 28.0, 22.0], 2.2),
            ([-34.0, 8.0, 12.0], 2.4),
            ([-48.0, 2.0, 5.0], 2.6),
        ],
    },
    Vessel {
        name: "subclavian vein",
        points: &[
            ([-124.0, -10.0, -4.0], 5.4),
            ([-98.0, -5.0, 1.0], 5.6),
            ([-72.0, -1.0, 4.0], 6.0),
            ([-48.0, 0.5, 4.0], 6.4),
            ([-29.0, 0.0, 3.0], 7.2),
        ],
    },
    Vessel {
        name: "brachiocephalic vein",
        points: &[([-29.0, 0.0, 3.0], 7.6), ([-25.0, -18.0, 2.0], 8.0), ([-15.0, -40.0, 0.0], 8.6)],
    },
];

const LEFT_BRACHIOCEPHALIC: Vessel = Vessel {
    name: "left brachiocephalic vein",
    points: &[([29.0, 0.0, 3.0], 7.2), ([18.0, -13.0, 6.0], 7.2), ([2.0, -28.0, 5.0], 7.4), ([-15.0, -40.0, 0.0], 7.8)],
};

const SUPERIOR_VENA_CAVA: Vessel = Vessel {
    name: "superior vena cava",
    points: &[([-15.0, -40.0, 0.0], 9.2), ([-16.0, -66.0, -2.0], 9.8), ([-17.0, -98.0, -4.0], 10.2)],
};

/// A tapered tube piece: the straight segment a→b with radius ra→rb.
#[derive(Clone, Copy)]
struct Segment {
    a: Vec3,
    b: Vec3,
    ra: f32,
    rb: f32,
    vessel: u16,
}

impl Segment {
    #[inline]
    fn distance(&self, p: Vec3) -> f32 {
        let ab = self.b - self.a;
        let t = ((p - self.a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
        (p - (self.a + ab * t)).length() - (self.ra + (self.rb - self.ra) * t)
    }
}

/// Blend radius of the smooth union between vessels (mm): the fillet at each confluence.
const BLEND: f32 = 4.0;

/// The name that stands for the built-in sample wherever a file name is taken (`vena sample`,
/// `vena render sample`, the viewer's command line), unless a file of that name exists.
pub const SAMPLE_NAME: &str = "sample";

/// Whether `path` names the built-in sample (and no file of that name exists): the one place
/// the command line and the viewer resolve the name.
pub fn names_sample(path: &std::path::Path) -> bool {
    path.as_os_str() == SAMPLE_NAME && !path.exists()
}

/// The built-in sample when `path` names it, else `None`.
pub fn named(path: &std::path::Path) -> Option<Mesh> {
    names_sample(path).then(neck_veins)
}

/// The sample model at its default resolution (1.5 mm voxels).
pub fn neck_veins() -> Mesh {
    neck_veins_with_voxel(1.5)
}

/// The sample model contoured with the given voxel size in millimetres (0.5 to 10).
pub fn neck_veins_with_voxel(voxel: f32) -> Mesh {
    let voxel = voxel.clamp(0.5, 10.0);
    let (names, segments) = centre_lines();
    let field = Field::new(&segments, voxel);
    let (positions, triangles) =
        crate::contour::marching_tetrahedra(&field.values, field.dims, field.origin, field.voxel);
    // Each triangle belongs to the vessel nearest its centre; group them.
    let mut owned: Vec<(u16, [u32; 3])> = triangles
        .iter()
        .map(|t| {
            let c = t.iter().map(|&i| Vec3::from(positions[i as usize])).sum::<Vec3>() / 3.0;
            (field.nearest_vessel(c), *t)
        })
        .collect();
    owned.sort_by_key(|(v, _)| *v); // stable: keeps the contour order inside a group
    let mut groups: Vec<Group> = Vec::new();
    for (i, (v, _)) in owned.iter().enumerate() {
        match groups.last_mut() {
            Some(g) if g.name == names[*v as usize] => g.triangles.end = i as u32 + 1,
            _ => groups.push(Group::new(names[*v as usize].clone(), i as u32..i as u32 + 1)),
        }
    }
    let triangles: Vec<[u32; 3]> = owned.into_iter().map(|(_, t)| t).collect();
    let normals = compute_normals(&positions, &triangles);
    Mesh { positions, triangles, normals: Some(normals), groups, ..Mesh::default() }
}

/// Vessel names and their centre lines as short tapered segments along Catmull–Rom splines.
fn centre_lines() -> (Vec<String>, Vec<Segment>) {
    let mut vessels: Vec<(String, Vec<ControlPoint>)> = Vec::new();
    for v in RIGHT {
        vessels.push((format!("right {}", v.name), v.points.to_vec()));
        let scale = if v.name == "internal jugular vein" { 0.85 } else { 0.95 };
        if v.name != "brachiocephalic vein" {
            let mirrored = v.points.iter().map(|(p, r)| ([-p[0], p[1], p[2]], r * scale)).collect();
            vessels.push((format!("left {}", v.name), mirrored));
        }
    }
    for v in [LEFT_BRACHIOCEPHALIC, SUPERIOR_VENA_CAVA] {
        vessels.push((v.name.to_owned(), v.points.to_vec()));
    }
    let mut segments = Vec::new();
    for (k, (_, pts)) in vessels.iter().enumerate() {
        let n = pts.len();
        let get = |i: isize| pts[i.clamp(0, n as isize - 1) as usize];
        for i in 0..n - 1 {
            let (p0, p1, p2, p3) = (get(i as isize - 1), get(i as isize), get(i as isize + 1), get(i as isize + 2));
            let length = (Vec3::from(p2.0) - Vec3::from(p1.0)).length();
            let steps = (length / 2.0).ceil().max(1.0) as usize;
            let point = |t: f32| {
                let c = |a: f32, b: f32, c: f32, d: f32| {
                    0.5 * ((2.0 * b)
                        + (-a + c) * t
                        + (2.0 * a - 5.0 * b + 4.0 * c - d) * t * t
                        + (-a + 3.0 * b - 3.0 * c + d) * t * t * t)
                };
                let p = Vec3::new(
                    c(p0.0[0], p1.0[0], p2.0[0], p3.0[0]),
                    c(p0.0[1], p1.0[1], p2.0[1], p3.0[1]),
                    c(p0.0[2], p1.0[2], p2.0[2], p3.0[2]),
                );
                // A gentle, deterministic wobble of the radius, as segmented walls have.
                let r = p1.1 + (p2.1 - p1.1) * t;
                let wobble = 1.0 + 0.04 * (p.y * 0.21 + k as f32).sin() * (p.x * 0.13).cos();
                (p, r * wobble)
            };
            for s in 0..steps {
                let (a, ra) = point(s as f32 / steps as f32);
                let (b, rb) = point((s + 1) as f32 / steps as f32);
                segments.push(Segment { a, b, ra, rb, vessel: k as u16 });
            }
        }
    }
    (vessels.into_iter().map(|(n, _)| n).collect(), segments)
}

/// The signed distance field on a grid, with segments binned for fast evaluation.
struct Field<'a> {
    segments: &'a [Segment],
    origin: Vec3,
    voxel: f32,
    dims: [usize; 3],
    values: Vec<f32>,
    bins: Bins,
}

struct Bins {
    origin: Vec3,
    size: f32,
    dims: [usize; 3],
    cells: Vec<Vec<u32>>,
}

impl Bins {
    fn new(segments: &[Segment], lo: Vec3, hi: Vec3, size: f32, reach: f32) -> Bins {
        let dims = ((hi - lo) / size).ceil().as_uvec3().max(glam::UVec3::ONE).to_array().map(|d| d as usize);
        let mut cells = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
        for (i, s) in segments.iter().enumerate() {
            let r = s.ra.max(s.rb) + reach;
            let smin = ((s.a.min(s.b) - r - lo) / size).floor().max(Vec3::ZERO).as_uvec3();
            let smax = ((s.a.max(s.b) + r - lo) / size).floor().as_uvec3();
            for z in smin.z as usize..=(smax.z as usize).min(dims[2] - 1) {
                for y in smin.y as usize..=(smax.y as usize).min(dims[1] - 1) {
                    for x in smin.x as usize..=(smax.x as usize).min(dims[0] - 1) {
                        cells[x + dims[0] * (y + dims[1] * z)].push(i as u32);
                    }
                }
            }
        }
        Bins { origin: lo, size, dims, cells }
    }

    fn candidates(&self, p: Vec3) -> &[u32] {
        let c = ((p - self.origin) / self.size).floor();
        if c.min_element() < 0.0 {
            return &[];
        }
        let c = c.as_uvec3();
        let [x, y, z] = [c.x as usize, c.y as usize, c.z as usize];
        if x >= self.dims[0] || y >= self.dims[1] || z >= self.dims[2] {
            return &[];
        }
        &self.cells[x + self.dims[0] * (y + self.dims[1] * z)]
    }
}

/// Polynomial smooth minimum: equal to `min` when the two differ by more than `k`.
fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// Distances further than this are not needed exactly: only their sign matters.
const FAR: f32 = 1.0e3;

impl<'a> Field<'a> {
    fn new(segments: &'a [Segment], voxel: f32) -> Field<'a> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for s in segments {
            let r = s.ra.max(s.rb);
            lo = lo.min(s.a.min(s.b) - r);
            hi = hi.max(s.a.max(s.b) + r);
        }
        let margin = 2.0 * voxel + BLEND;
        let (lo, hi) = (lo - margin, hi + margin);
        let dims = ((hi - lo) / voxel).ceil().as_uvec3().to_array().map(|d| d as usize + 1);
        let reach = BLEND + 2.0 * voxel;
        let bins = Bins::new(segments, lo, hi, 8.0, reach + 8.0 * 3f32.sqrt());
        let mut field = Field { segments, origin: lo, voxel, dims, values: Vec::new(), bins };
        use rayon::prelude::*;
        let [nx, ny, _] = dims;
        let values: Vec<f32> = (0..dims[2])
            .into_par_iter()
            .flat_map_iter(|z| {
                let f = &field;
                (0..ny).flat_map(move |y| (0..nx).map(move |x| f.evaluate(f.point(x, y, z))))
            })
            .collect();
        field.values = values;
        field
    }

    fn point(&self, x: usize, y: usize, z: usize) -> Vec3 {
        self.origin + Vec3::new(x as f32, y as f32, z as f32) * self.voxel
    }

    /// Signed distance: per vessel the nearest of its segments, then a smooth union across vessels.
    fn evaluate(&self, p: Vec3) -> f32 {
        let mut best: [(u16, f32); 8] = [(u16::MAX, FAR); 8];
        let mut used = 0;
        for &i in self.bins.candidates(p) {
            let s = &self.segments[i as usize];
            let d = s.distance(p);
            let capacity = best.len();
            match best[..used].iter_mut().find(|(v, _)| *v == s.vessel) {
                Some(slot) => slot.1 = slot.1.min(d),
                None if used < capacity => {
                    best[used] = (s.vessel, d);
                    used += 1;
                }
                None => {
                    let worst = best.iter_mut().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or_else(|| unreachable!());
                    if d < worst.1 {
                        *worst = (s.vessel, d);
                    }
                }
            }
        }
        let mut ds: Vec<f32> = best[..used].iter().map(|(_, d)| *d).collect();
        ds.sort_by(f32::total_cmp); // order-independent result
        let v = ds.iter().fold(FAR, |acc, &d| if acc >= FAR { d } else { smooth_min(acc, d, BLEND) });
        // Never exactly zero, so every crossing lies strictly inside its edge.
        if v == 0.0 { 1e-6 } else { v }
    }

    fn nearest_vessel(&self, p: Vec3) -> u16 {
        self.bins
            .candidates(p)
            .iter()
            .map(|&i| &self.segments[i as usize])
            .min_by(|a, b| a.distance(p).total_cmp(&b.distance(p)))
            .map_or(0, |s| s.vessel)
    }
}

/// A unit sphere made by splitting an icosahedron's faces `level` times (20 × 4^level triangles),
/// for tests and demonstrations of shading on known geometry.
pub fn icosphere(level: u32) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from(*p).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level.min(8) {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for [a, b, c] in triangles {
            let (ab, bc, ca) = (mid(a, b, &mut positions), mid(b, c, &mut positions), mid(c, a, &mut positions));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    let positions: Vec<[f32; 3]> = positions.into_iter().map(|p| p.to_array()).collect();
    let normals = compute_normals(&positions, &triangles);
    let n = triangles.len() as u32;
    Mesh { positions, triangles, normals: Some(normals), groups: vec![Group::new("sphere", 0..n)], ..Mesh::default() }
}

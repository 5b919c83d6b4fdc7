//! Vessels of known shape for the tests: tubes and a Y-bifurcation, open at their ends.
#![allow(dead_code)]

use glam::Vec3;
use vena_mesh::{Group, Mesh};

/// A mesh from positions and triangles, with computed normals and one group.
pub fn mesh(positions: Vec<[f32; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    let normals = vena_mesh::compute_normals(&positions, &triangles);
    let n = triangles.len() as u32;
    let m = Mesh {
        positions,
        triangles,
        normals: Some(normals),
        groups: vec![Group::new("vessel", 0..n)],
        ..Mesh::default()
    };
    m.validate().unwrap();
    m
}

/// A tube around the curve `axis(s)`, s in 0..=1, with radius `radius(s)`: `around` × `along` quads,
/// open at both ends, facing outward.
pub fn tube(axis: impl Fn(f32) -> Vec3, radius: impl Fn(f32) -> f32, around: u32, along: u32) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=along {
        let s = j as f32 / along as f32;
        let c = axis(s);
        let ds = 1e-3;
        let t = (axis((s + ds).min(1.0)) - axis((s - ds).max(0.0))).normalize();
        let u = t.any_orthonormal_vector();
        let w = t.cross(u);
        for i in 0..around {
            let a = i as f32 / around as f32 * std::f32::consts::TAU;
            positions.push((c + (u * a.cos() + w * a.sin()) * radius(s)).to_array());
        }
    }
    let mut triangles = Vec::new();
    for j in 0..along {
        for i in 0..around {
            let (a, b) = (j * around + i, j * around + (i + 1) % around);
            let (c, d) = (a + around, b + around);
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
    }
    mesh(positions, triangles)
}

/// A straight tube of radius `r` and length `length` along +z from the origin.
pub fn straight_tube(r: f32, length: f32) -> Mesh {
    tube(|s| Vec3::new(0.0, 0.0, s * length), |_| r, 64, (length / r * 8.0) as u32)
}

/// A 120° arc of a torus: the tube of radius `r` around the circle of radius `big` in the xy plane.
pub fn torus_arc(big: f32, r: f32) -> Mesh {
    let sweep = 120f32.to_radians();
    tube(|s| Vec3::new((s * sweep).cos() * big, (s * sweep).sin() * big, 0.0), |_| r, 64, 160)
}

/// A cylinder with flat ends from `a` to `b`: its signed distance.
fn cylinder(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let axis = b - a;
    let length = axis.length();
    let u = axis / length;
    let along = (p - a).dot(u);
    let radial = (p - a - u * along).length();
    let (dx, dy) = (radial - r, (-along).max(along - length));
    dx.max(dy).min(0.0) + Vec3::new(dx.max(0.0), dy.max(0.0), 0.0).length()
}

/// A capsule from `a` to `b` (a cylinder with round ends): its signed distance.
fn capsule(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).length() - r
}

/// The zero surface of `field` over the box `lo`–`hi`, contoured at `voxel`.
fn contour(field: impl Fn(Vec3) -> f32, lo: Vec3, hi: Vec3, voxel: f32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let dims = ((hi - lo) / voxel).ceil().as_uvec3().to_array().map(|d| d as usize + 1);
    let mut values = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let v = field(lo + Vec3::new(x as f32, y as f32, z as f32) * voxel);
                values.push(if v == 0.0 { 1e-6 } else { v });
            }
        }
    }
    vena_mesh::contour::marching_tetrahedra(&values, dims, lo, voxel)
}

/// A closed tube of radius `r` with round ends (domes: tips of the skeleton), its axis from the
/// origin along +z for `length` between the domes' centres.
pub fn capsule_tube(r: f32, length: f32, voxel: f32) -> Mesh {
    let (a, b) = (Vec3::ZERO, Vec3::new(0.0, 0.0, length));
    let pad = Vec3::splat(r + 3.0 * voxel);
    let (positions, triangles) = contour(|p| capsule(p, a, b, r), a - pad, b + pad, voxel);
    mesh(positions, triangles)
}

/// Where a Y's three ends are and which way each points out: the trunk along -y, the daughters
/// `angle` degrees either side of +y.
fn y_layout(angle: f32, length: f32) -> ([Vec3; 3], [Vec3; 3]) {
    let a = angle.to_radians();
    let d1 = Vec3::new(a.sin(), a.cos(), 0.0);
    let d2 = Vec3::new(-a.sin(), a.cos(), 0.0);
    ([Vec3::new(0.0, -length, 0.0), d1 * length, d2 * length], [Vec3::NEG_Y, d1, d2])
}

/// The box a Y of trunk radius `r0` and branches `length` long is contoured in.
fn y_box(r0: f32, length: f32, voxel: f32) -> (Vec3, Vec3) {
    let pad = Vec3::splat(r0 + 3.0 * voxel);
    (Vec3::new(-length, -length, -r0) - pad, Vec3::new(length, length, r0) + pad)
}

/// The Y of [`y_bifurcation`] closed with domes: every end a tip of the skeleton.
pub fn closed_y(r0: f32, r1: f32, r2: f32, angle: f32, length: f32, voxel: f32) -> Y {
    let ([trunk_end, e1, e2], [_, d1, d2]) = y_layout(angle, length);
    let field = |p: Vec3| {
        capsule(p, trunk_end, Vec3::ZERO, r0).min(capsule(p, Vec3::ZERO, e1, r1)).min(capsule(p, Vec3::ZERO, e2, r2))
    };
    let (lo, hi) = y_box(r0, length, voxel);
    let (positions, triangles) = contour(field, lo, hi, voxel);
    Y {
        mesh: mesh(positions, triangles),
        ends: [trunk_end, e1, e2],
        directions: [Vec3::NEG_Y, d1, d2],
        radii: [r0, r1, r2],
    }
}

/// A Y: a trunk of radius `r0` along -y ending at the origin, and two daughters of radii `r1`, `r2`
/// leaving it at `angle` degrees either side of +y, each `length` long, joined by a sphere of
/// radius `r0` at the origin. Contoured at `voxel`, then opened at the three flat ends.
pub struct Y {
    pub mesh: Mesh,
    pub ends: [Vec3; 3],
    pub directions: [Vec3; 3],
    pub radii: [f32; 3],
}

pub fn y_bifurcation(r0: f32, r1: f32, r2: f32, angle: f32, length: f32, voxel: f32) -> Y {
    let ([trunk_end, e1, e2], [_, d1, d2]) = y_layout(angle, length);
    let field =
        |p: Vec3| {
            cylinder(p, trunk_end, Vec3::ZERO, r0)
                .min(p.length() - r0)
                .min(cylinder(p, Vec3::ZERO, e1, r1))
                .min(cylinder(p, Vec3::ZERO, e2, r2))
        };
    let (lo, hi) = y_box(r0, length, voxel);
    let (positions, triangles) = contour(field, lo, hi, voxel);
    // Open the three flat ends: drop the triangles lying in their planes.
    let planes = [(trunk_end, Vec3::NEG_Y), (e1, d1), (e2, d2)];
    let triangles: Vec<[u32; 3]> = triangles
        .into_iter()
        .filter(|t| {
            let p = t.map(|i| Vec3::from(positions[i as usize]));
            !planes.iter().any(|&(c, n)| p.iter().all(|&q| (q - c).dot(n).abs() < 0.1 * voxel))
        })
        .collect();
    // Drop vertices no triangle uses.
    let mut remap = vec![u32::MAX; positions.len()];
    let mut kept = Vec::new();
    let triangles: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| {
            t.map(|i| {
                if remap[i as usize] == u32::MAX {
                    remap[i as usize] = kept.len() as u32;
                    kept.push(positions[i as usize]);
                }
                remap[i as usize]
            })
        })
        .collect();
    Y { mesh: mesh(kept, triangles), ends: [trunk_end, e1, e2], directions: [Vec3::NEG_Y, d1, d2], radii: [r0, r1, r2] }
}

/// `mesh` with every coordinate times `factor`.
pub fn scaled(mesh: &Mesh, factor: f32) -> Mesh {
    let mut m = mesh.clone();
    for p in &mut m.positions {
        *p = p.map(|c| c * factor);
    }
    m
}

/// `mesh` turned by `turn` and moved by `offset`, in float64 before rounding to float32.
pub fn moved(mesh: &Mesh, turn: glam::DQuat, offset: glam::DVec3) -> Mesh {
    let mut m = mesh.clone();
    for p in &mut m.positions {
        *p = (turn * Vec3::from(*p).as_dvec3() + offset).as_vec3().to_array();
    }
    m.normals = Some(vena_mesh::compute_normals(&m.positions, &m.triangles));
    m
}

/// A hairpin of tube radius `r`: two legs of `length` along +z, `gap` apart wall to wall, joined
/// at the top by a half circle. Its centreline is `2 length + π (r + gap / 2)` long.
pub fn hairpin(r: f32, length: f32, gap: f32) -> Mesh {
    let bend = r + gap / 2.0;
    let arc = std::f32::consts::PI * bend;
    let total = 2.0 * length + arc;
    let axis = move |s: f32| {
        let d = s * total;
        if d <= length {
            Vec3::new(0.0, 0.0, d)
        } else if d <= length + arc {
            let a = (d - length) / bend;
            Vec3::new(bend - bend * a.cos(), 0.0, length + bend * a.sin())
        } else {
            Vec3::new(2.0 * bend, 0.0, length - (d - length - arc))
        }
    };
    tube(axis, |_| r, 32, (total / (0.25 * r)) as u32)
}

/// A closed torus: a tube of radius `r` round the circle of radius `big` in the xy plane.
pub fn torus(big: f32, r: f32) -> Mesh {
    let (around, along) = (32u32, 128u32);
    let mut positions = Vec::new();
    for j in 0..along {
        let b = j as f32 / along as f32 * std::f32::consts::TAU;
        let (c, radial) = (Vec3::new(b.cos(), b.sin(), 0.0) * big, Vec3::new(b.cos(), b.sin(), 0.0));
        for i in 0..around {
            let a = i as f32 / around as f32 * std::f32::consts::TAU;
            positions.push((c + (radial * a.cos() + Vec3::Z * a.sin()) * r).to_array());
        }
    }
    let mut triangles = Vec::new();
    for j in 0..along {
        for i in 0..around {
            let (a, b) = (j * around + i, j * around + (i + 1) % around);
            let (c, d) = (((j + 1) % along) * around + i, ((j + 1) % along) * around + (i + 1) % around);
            triangles.push([a, d, b]);
            triangles.push([a, c, d]);
        }
    }
    mesh(positions, triangles)
}

/// `a` and `b` as one mesh (two separate parts).
pub fn both(a: &Mesh, b: &Mesh) -> Mesh {
    let mut positions = a.positions.clone();
    positions.extend_from_slice(&b.positions);
    let n = a.positions.len() as u32;
    let mut triangles = a.triangles.clone();
    triangles.extend(b.triangles.iter().map(|t| t.map(|v| v + n)));
    mesh(positions, triangles)
}

/// A straight tube (as [`straight_tube`]) closed by a flat fan at z = 0 only.
pub fn tube_capped_at_one_end(r: f32, length: f32) -> Mesh {
    let open = straight_tube(r, length);
    let mut positions = open.positions.clone();
    let mut triangles = open.triangles.clone();
    let centre = positions.len() as u32;
    positions.push([0.0, 0.0, 0.0]);
    for i in 0..64u32 {
        triangles.push([(i + 1) % 64, i, centre]);
    }
    mesh(positions, triangles)
}

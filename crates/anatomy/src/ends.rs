//! Vessel ends: the open boundary loops of the surface (each an inlet or outlet), the flat caps of
//! a closed model (its flat groups, or flat regions with a sharp rim), or points the user gives.

use std::collections::HashMap;

use glam::Vec3;
use serde::Serialize;
use vena_mesh::Mesh;
use vena_mesh::topology::{BOUNDARY, NON_MANIFOLD, Topology};

/// How an end was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndKind {
    /// An open boundary loop of the surface.
    Open,
    /// A flat group of a closed surface (a cap).
    Cap,
    /// A tip of the vessel tree of a closed surface without caps.
    Tip,
    /// A point the user gave, on no open end.
    Given,
}

/// A vessel end: where a centreline starts or stops.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct End {
    /// The barycentre of the opening (or the tip, or the given point).
    pub position: [f32; 3],
    /// Out of the vessel.
    pub normal: [f32; 3],
    /// The radius of the circle of the opening's area.
    pub radius: f32,
    pub kind: EndKind,
}

/// A boundary loop: its vertices in order, and the triangle along each of its edges.
pub(crate) struct Loop {
    pub vertices: Vec<u32>,
    pub triangles: Vec<u32>,
}

/// The closed boundary loops of `triangles`, whose adjacency `topology` is.
pub(crate) fn boundary_loops(topology: &Topology, triangles: &[[u32; 3]]) -> Vec<Loop> {
    let mut starting: HashMap<u32, Vec<u32>> = HashMap::new();
    for (h, &o) in topology.opposite.iter().enumerate() {
        if o == BOUNDARY {
            starting.entry(triangles[h / 3][h % 3]).or_default().push(h as u32);
        }
    }
    let end_of = |h: u32| triangles[h as usize / 3][(h as usize % 3 + 1) % 3];
    let mut used: HashMap<u32, bool> = HashMap::new();
    let mut firsts: Vec<u32> = starting.values().flatten().copied().collect();
    firsts.sort_unstable();
    let mut loops = Vec::new();
    for first in firsts {
        if used.contains_key(&first) {
            continue;
        }
        let start = triangles[first as usize / 3][first as usize % 3];
        let mut vertices = vec![start];
        let mut along = Vec::new();
        let mut h = first;
        let closed = loop {
            used.insert(h, true);
            along.push(h / 3);
            let next_vertex = end_of(h);
            if next_vertex == start {
                break true;
            }
            vertices.push(next_vertex);
            if vertices.len() > triangles.len() * 3 {
                break false;
            }
            match starting.get(&next_vertex).and_then(|hs| hs.iter().find(|h| !used.contains_key(h))) {
                Some(&next) => h = next,
                None => break false,
            }
        };
        if closed && vertices.len() >= 3 {
            loops.push(Loop { vertices, triangles: along });
        }
    }
    loops
}

/// The end a boundary loop makes: its barycentre, its normal pointing away from the wall beside it,
/// and the radius of its area.
pub(crate) fn end_of_loop(positions: &[Vec3], triangles: &[[u32; 3]], lp: &Loop) -> End {
    let wall_side = wall_beside(positions, triangles, lp);
    let lp = &lp.vertices;
    let n = lp.len();
    let mut newell = Vec3::ZERO;
    let mut centre = Vec3::ZERO;
    let mut length = 0.0;
    for k in 0..n {
        let (a, b) = (positions[lp[k] as usize], positions[lp[(k + 1) % n] as usize]);
        newell += a.cross(b);
        let l = (b - a).length();
        centre += (a + b) * 0.5 * l;
        length += l;
    }
    let centre = if length > 0.0 { centre / length } else { positions[lp[0] as usize] };
    let area = newell.length() * 0.5;
    let mut normal = newell.normalize_or_zero();
    if normal.dot(centre - wall_side) < 0.0 {
        normal = -normal;
    }
    End {
        position: centre.to_array(),
        normal: normal.to_array(),
        radius: (area / std::f32::consts::PI).sqrt(),
        kind: EndKind::Open,
    }
}

/// The mean of the centroids of the triangles along a loop: a point on the wall just inside it.
fn wall_beside(positions: &[Vec3], triangles: &[[u32; 3]], lp: &Loop) -> Vec3 {
    let sum: Vec3 = lp
        .triangles
        .iter()
        .map(|&t| triangles[t as usize].iter().map(|&v| positions[v as usize]).sum::<Vec3>() / 3.0)
        .sum();
    if lp.triangles.is_empty() { positions[lp.vertices[0] as usize] } else { sum / lp.triangles.len() as f32 }
}

/// Flat groups of a closed, outward-facing model: each a cap where a vessel was cut.
pub(crate) fn planar_groups(mesh: &Mesh) -> Vec<End> {
    if mesh.groups.len() < 2 {
        return Vec::new();
    }
    let total = mesh.area() as f32;
    let mut ends = Vec::new();
    for g in &mesh.groups {
        let tris = &mesh.triangles[g.triangles.start as usize..g.triangles.end as usize];
        let mut normal_sum = Vec3::ZERO;
        let mut centre = Vec3::ZERO;
        let mut area = 0.0;
        for t in tris {
            let cross = mesh.triangle_cross(t);
            let a = cross.length() * 0.5;
            normal_sum += cross * 0.5;
            centre += a * t.iter().map(|&i| Vec3::from(mesh.positions[i as usize])).sum::<Vec3>() / 3.0;
            area += a;
        }
        if area <= 0.0 || area > 0.5 * total || normal_sum.length() < 0.999 * area {
            continue;
        }
        let centre = centre / area;
        let normal = normal_sum.normalize();
        let flat = tris
            .iter()
            .flatten()
            .all(|&i| (Vec3::from(mesh.positions[i as usize]) - centre).dot(normal).abs() <= 0.01 * area.sqrt());
        if flat {
            ends.push(End {
                position: centre.to_array(),
                normal: normal.to_array(),
                radius: (area / std::f32::consts::PI).sqrt(),
                kind: EndKind::Cap,
            });
        }
    }
    ends
}

/// How far from parallel (degrees) the triangles of a flat cap may be.
const FLAT_DEGREES: f32 = 5.0;
/// How sharp (degrees between the normals) the rim around a cap must be, for most of its edges.
const RIM_DEGREES: f32 = 15.0;
/// How far out of the seed's plane a cap's corners may lie, in edge lengths of the seed triangle.
const FLAT_OFFSET: f32 = 0.1;
/// The fewest triangles a cap has.
const MIN_CAP_TRIANGLES: usize = 16;

/// Flat regions of a closed surface bounded by a sharp rim, each a cap where a vessel was cut:
/// grown across edges between triangles in one plane, kept when at least three in four of their rim
/// edges meet the wall at more than 15°, when they are round and span at least four typical edges,
/// and when they are not most of the surface.
pub(crate) fn flat_caps(positions: &[Vec3], triangles: &[[u32; 3]], topology: &Topology) -> Vec<End> {
    let cross: Vec<Vec3> = triangles
        .iter()
        .map(|t| {
            (positions[t[1] as usize] - positions[t[0] as usize])
                .cross(positions[t[2] as usize] - positions[t[0] as usize])
        })
        .collect();
    let normal: Vec<Vec3> = cross.iter().map(|c| c.normalize_or_zero()).collect();
    let total: f32 = cross.iter().map(|c| c.length() * 0.5).sum();
    let (flat, rim) = (FLAT_DEGREES.to_radians().cos(), RIM_DEGREES.to_radians().cos());
    let typical_edge = (total / triangles.len().max(1) as f32 * 2.0).sqrt();
    let mut region_of = vec![u32::MAX; triangles.len()];
    let mut ends = Vec::new();
    for seed in 0..triangles.len() {
        if region_of[seed] != u32::MAX || normal[seed] == Vec3::ZERO {
            continue;
        }
        let id = seed as u32;
        let n = normal[seed];
        let origin = positions[triangles[seed][0] as usize];
        let scale = cross[seed].length().sqrt();
        let mut stack = vec![seed];
        region_of[seed] = id;
        let mut members = Vec::new();
        while let Some(t) = stack.pop() {
            members.push(t);
            for k in 0..3 {
                let o = topology.opposite[3 * t + k];
                if o == BOUNDARY || o == NON_MANIFOLD {
                    continue;
                }
                let u = o as usize / 3;
                if region_of[u] != u32::MAX || normal[u].dot(n) < flat {
                    continue;
                }
                let far =
                    triangles[u].iter().map(|&v| (positions[v as usize] - origin).dot(n).abs()).fold(0.0, f32::max);
                if far > FLAT_OFFSET * scale {
                    continue;
                }
                region_of[u] = id;
                stack.push(u);
            }
        }
        if members.len() < MIN_CAP_TRIANGLES {
            continue;
        }
        let area: f32 = members.iter().map(|&t| cross[t].length() * 0.5).sum();
        // A cap spans many triangles' widths; a contoured wall has small flat patches of its own.
        if area > 0.25 * total || area.sqrt() < 4.0 * typical_edge {
            continue;
        }
        let (mut sharp, mut edges) = (0, 0);
        for &t in &members {
            for k in 0..3 {
                let o = topology.opposite[3 * t + k];
                if o == BOUNDARY || o == NON_MANIFOLD {
                    edges += 1;
                    continue;
                }
                // A neighbour as flat as the cap but a little out of its plane (a contoured cap
                // comes in terraces) says nothing about the rim.
                let across = normal[o as usize / 3].dot(n);
                if region_of[o as usize / 3] != id && across < flat {
                    edges += 1;
                    if across < rim {
                        sharp += 1;
                    }
                }
            }
        }
        if edges == 0 || sharp * 4 < edges * 3 {
            continue;
        }
        let centre = members
            .iter()
            .map(|&t| {
                let c = triangles[t].iter().map(|&v| positions[v as usize]).sum::<Vec3>() / 3.0;
                c * cross[t].length() * 0.5
            })
            .sum::<Vec3>()
            / area;
        // Round, as a vessel's section is: a flat strip along a faceted wall is not a cap.
        let reach = members
            .iter()
            .flat_map(|&t| triangles[t])
            .map(|v| (positions[v as usize] - centre).length())
            .fold(0.0, f32::max);
        if reach > 1.5 * (area / std::f32::consts::PI).sqrt() {
            continue;
        }
        ends.push(End {
            position: centre.to_array(),
            normal: n.to_array(),
            radius: (area / std::f32::consts::PI).sqrt(),
            kind: EndKind::Cap,
        });
    }
    ends
}

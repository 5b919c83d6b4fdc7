//! Sections of the surface by a plane through one of its points: the closed loop the plane cuts
//! through that point, walked from triangle to triangle across the edges the plane crosses (so it
//! costs the loop's length, not the mesh's size), with its area, perimeter and diameters. The
//! vessel's diameter at a point is the section across the centreline there, or, with no
//! centreline, the section of least area through the point.

use glam::Vec3;
use serde::Serialize;
use vena_mesh::section::{NoLoop, plane_loop};

use crate::MeasureError;
use crate::geodesic::SurfacePoint;
use crate::surface::Surface;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Section {
    /// The plane's unit normal.
    pub normal: Vec3,
    /// The loop's centroid.
    pub centre: Vec3,
    /// Where the plane cuts the edges, in order around the loop.
    pub points: Vec<Vec3>,
    pub area: f32,
    pub perimeter: f32,
    /// The diameter of the circle of the same area, 2√(A/π).
    pub diameter: f32,
    /// The narrowest and widest calliper widths across the loop.
    pub min_diameter: f32,
    pub max_diameter: f32,
}

/// The section through `at` across `normal`.
pub fn section_at(surface: &Surface, at: SurfacePoint, normal: Vec3) -> Result<Section, MeasureError> {
    surface.check(at.triangle)?;
    let normal = normal
        .try_normalize()
        .ok_or_else(|| MeasureError::NoSection(": the plane's normal has no length".to_owned()))?;
    let ring = walk(surface, at, normal)?;
    Ok(measure(ring, normal))
}

/// The section that gives the vessel's diameter at `at`: across `axis` (the centreline's
/// direction there) when it is known, else the least-area section ([`thinnest_section`]).
pub fn diameter_section(surface: &Surface, at: SurfacePoint, axis: Option<Vec3>) -> Result<Section, MeasureError> {
    match axis {
        Some(axis) => section_at(surface, at, axis),
        None => thinnest_section(surface, at),
    }
}

/// The section of least area through `at`: planes whose normals lie within 25° of the surface's
/// tangent plane there, so each plane nearly holds the wall's normal and cuts across the vessel
/// (a plane nearer the tangent plane would cut off a small cap of the wall), searched on a coarse
/// grid of directions and then refined around the best.
pub fn thinnest_section(surface: &Surface, at: SurfacePoint) -> Result<Section, MeasureError> {
    surface.check(at.triangle)?;
    let [a, b, c] = surface.corners(at.triangle);
    let n = (b - a)
        .cross(c - a)
        .try_normalize()
        .ok_or_else(|| MeasureError::NoSection(": its triangle has no area".to_owned()))?;
    let u = n.any_orthonormal_vector();
    let w = n.cross(u);
    let direction = |turn: f32, tilt: f32| (u * turn.cos() + w * turn.sin()) * tilt.cos() + n * tilt.sin();
    let try_plane = |turn: f32, tilt: f32| {
        walk(surface, at, direction(turn, tilt)).ok().map(|r| (area(&r, direction(turn, tilt)), turn, tilt))
    };
    let mut best: Option<(f32, f32, f32)> = None;
    let keep = |best: &mut Option<(f32, f32, f32)>, found: Option<(f32, f32, f32)>| {
        if let Some(f) = found
            && best.is_none_or(|b| f.0 < b.0)
        {
            *best = Some(f);
        }
    };
    const MAX_TILT: f32 = 25.0 * std::f32::consts::PI / 180.0;
    let (turns, tilts) = (36, 5);
    for i in 0..turns {
        for j in 0..tilts {
            let tilt = (j as f32 / (tilts - 1) as f32 * 2.0 - 1.0) * MAX_TILT;
            keep(&mut best, try_plane(i as f32 / turns as f32 * std::f32::consts::PI, tilt));
        }
    }
    let Some((_, mut turn, mut tilt)) = best else {
        return Err(MeasureError::NoSection(
            ": every plane through it runs into an open edge of the surface".to_owned(),
        ));
    };
    let mut step = 5f32.to_radians();
    while step > 0.05f32.to_radians() {
        let before = best;
        for (dt, dl) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
            keep(&mut best, try_plane(turn + dt, (tilt + dl).clamp(-MAX_TILT, MAX_TILT)));
        }
        if best == before {
            step *= 0.5;
        } else if let Some((_, t, l)) = best {
            (turn, tilt) = (t, l);
        }
    }
    let normal = direction(turn, tilt);
    Ok(measure(walk(surface, at, normal)?, normal))
}

fn plane_frame(normal: Vec3) -> (Vec3, Vec3) {
    let u = normal.any_orthonormal_vector();
    (u, normal.cross(u))
}

fn area(ring: &[Vec3], normal: Vec3) -> f32 {
    let (u, w) = plane_frame(normal);
    let o = ring[0];
    let flat: Vec<[f64; 2]> = ring.iter().map(|&q| [f64::from((q - o).dot(u)), f64::from((q - o).dot(w))]).collect();
    let mut twice = 0.0;
    for k in 0..flat.len() {
        let (a, b) = (flat[k], flat[(k + 1) % flat.len()]);
        twice += a[0] * b[1] - b[0] * a[1];
    }
    (twice.abs() * 0.5) as f32
}

fn measure(points: Vec<Vec3>, normal: Vec3) -> Section {
    let area = area(&points, normal);
    let perimeter: f32 = (0..points.len()).map(|k| (points[(k + 1) % points.len()] - points[k]).length()).sum();
    let centre = points.iter().copied().sum::<Vec3>() / points.len() as f32;
    let (u, w) = plane_frame(normal);
    let (mut min_diameter, mut max_diameter) = (f32::INFINITY, 0f32);
    for k in 0..180 {
        let a = (k as f32).to_radians();
        let d = u * a.cos() + w * a.sin();
        let (lo, hi) = points.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
            let x = p.dot(d);
            (lo.min(x), hi.max(x))
        });
        min_diameter = min_diameter.min(hi - lo);
        max_diameter = max_diameter.max(hi - lo);
    }
    Section {
        normal,
        centre,
        diameter: 2.0 * (area / std::f32::consts::PI).sqrt(),
        points,
        area,
        perimeter,
        min_diameter,
        max_diameter,
    }
}

/// The points where the plane through `at` across `normal` cuts the edges of the loop of
/// triangles through `at.triangle`.
fn walk(s: &Surface, at: SurfacePoint, normal: Vec3) -> Result<Vec<Vec3>, MeasureError> {
    let through = |p: Vec3| plane_loop(&s.positions, &s.triangles, &s.topology.opposite, p, normal, at.triangle);
    // A point on a vertex or an edge (as ParaView's point picking hands out) puts the plane
    // through a corner of its triangle, which it then only touches: start again from a point a
    // ten-thousandth of the way into the triangle, which moves the section by nothing that shows.
    let centroid = s.corners(at.triangle).iter().copied().sum::<Vec3>() / 3.0;
    let found = match through(at.point) {
        Err(NoLoop::Touches) => through(at.point.lerp(centroid, 1e-4)),
        other => other,
    };
    found.map_err(|e| {
        MeasureError::NoSection(
            match e {
                NoLoop::Touches => ": the plane only touches the surface there",
                NoLoop::Open => ": the plane's loop runs into an open edge of the surface",
            }
            .to_owned(),
        )
    })
}

//! Sections of a vessel across its centreline at steps along it, as VMTK's
//! vmtkcenterlinesections and SlicerVMTK's Cross-Section Analysis give them: at each step the plane
//! through the line's point across its direction, and the closed loop of the surface around that
//! point (found where a ray from the point in the plane meets the wall, then walked edge to edge),
//! with its area, perimeter and diameters. A plane whose loop runs into an open end, or whose loop
//! does not go around the point, gives no section there.

use glam::Vec3;
use serde::Serialize;

use crate::MeasureError;
use crate::geodesic::SurfacePoint;
use crate::pick::{Picker, Ray};
use crate::section::{Section, section_at};
use crate::surface::Surface;

/// One section along a line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Along {
    /// The distance along the line from its first point.
    pub at: f32,
    /// The line's point there, and its unit direction (the section's plane's normal).
    pub centre: Vec3,
    pub direction: Vec3,
    pub section: Section,
}

/// The sections across the line `points` every `step(radius)` along it, `radii` being the
/// vessel's radius at each point (the default step is a fifth of it). Sections that could not be
/// taken are left out; `cancel` is asked between sections.
pub fn sections_along(
    surface: &Surface,
    picker: &Picker,
    points: &[Vec3],
    radii: &[f32],
    step: impl Fn(f32) -> f32,
    cancelled: impl Fn() -> bool,
) -> Result<Vec<Along>, MeasureError> {
    let n = points.len();
    if n < 2 {
        return Ok(Vec::new());
    }
    let mut along = vec![0.0f32; n];
    for k in 1..n {
        along[k] = along[k - 1] + (points[k] - points[k - 1]).length();
    }
    let length = along[n - 1];
    let tangent = |k: usize| (points[(k + 1).min(n - 1)] - points[k.saturating_sub(1)]).normalize_or_zero();
    // The step never falls below a tenth of the branch's median radius, nor a ten-thousandth of
    // its length: near a tip the radius shrinks to nothing (the sample's reach 5e-7), and a step
    // of that size would not move past the tip in float32 at all.
    let mut finite: Vec<f32> = radii.iter().copied().filter(|r| r.is_finite() && *r > 0.0).collect();
    finite.sort_unstable_by(f32::total_cmp);
    let floor = finite.get(finite.len() / 2).map_or(0.0, |m| 0.1 * m);
    let least = (length * 1e-4).max(f32::MIN_POSITIVE);
    let mut out = Vec::new();
    let (mut s, mut k) = (0.0f32, 0usize);
    while s <= length {
        if cancelled() {
            return Err(MeasureError::Cancelled);
        }
        while k + 2 < n && along[k + 1] < s {
            k += 1;
        }
        let span = (along[k + 1] - along[k]).max(f32::MIN_POSITIVE);
        let f = ((s - along[k]) / span).clamp(0.0, 1.0);
        let centre = points[k].lerp(points[k + 1], f);
        let direction = tangent(k).lerp(tangent(k + 1), f).normalize_or_zero();
        let radius = radii[k] * (1.0 - f) + radii[k + 1] * f;
        if direction != Vec3::ZERO
            && let Some(section) = around(surface, picker, centre, direction)
        {
            out.push(Along { at: s, centre, direction, section });
        }
        let next = step(if radius.is_finite() { radius.max(floor) } else { span.max(floor) });
        s += if next.is_finite() { next.max(least) } else { span.max(least) };
    }
    Ok(out)
}

/// The degree of a stenosis: the narrowest section against healthy ones.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stenosis {
    /// The narrowest section (by its equivalent diameter), as an index into the sections.
    pub narrowest: usize,
    pub at: f32,
    pub diameter: f32,
    pub area: f32,
    /// NASCET-style: against the healthy sections distal to it (further from the source).
    pub distal: Option<Reference>,
    /// Against the healthy sections on both sides: `None` unless there are some on each side (a
    /// vessel tapering to its end is narrowest there, and is not narrowed).
    pub both_sides: Option<Reference>,
}

/// Healthy sections and what the narrowest lacks against them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reference {
    /// Their mean equivalent diameter and mean area.
    pub diameter: f32,
    pub area: f32,
    /// The sections used (indices into the sections).
    pub sections: Vec<usize>,
    /// 1 − narrowest / reference, in per cent.
    pub diameter_reduction_percent: f32,
    pub area_reduction_percent: f32,
}

/// A section is healthy when its equivalent diameter is at least this fraction of the median.
pub const HEALTHY: f32 = 0.9;

/// The stenosis of one branch's sections, taken over those between `from` and `to` along it (the
/// branch less its ends' and bifurcations' zones): the narrowest, and the mean of the healthy ones
/// (at least [`HEALTHY`] of the median diameter there) distal to it and on both sides. `None`
/// when no section lies in the range.
pub fn stenosis(sections: &[Along], from: f32, to: f32) -> Option<Stenosis> {
    let inside: Vec<usize> = (0..sections.len()).filter(|&k| (from..=to).contains(&sections[k].at)).collect();
    let diameter = |k: usize| sections[k].section.diameter;
    let narrowest = *inside.iter().min_by(|&&a, &&b| diameter(a).total_cmp(&diameter(b)))?;
    let mut sorted: Vec<f32> = inside.iter().map(|&k| diameter(k)).collect();
    sorted.sort_unstable_by(f32::total_cmp);
    let median = sorted[sorted.len() / 2];
    let healthy: Vec<usize> = inside.iter().copied().filter(|&k| diameter(k) >= HEALTHY * median).collect();
    let (d, a) = (diameter(narrowest), sections[narrowest].section.area);
    let reference = |used: Vec<usize>| -> Option<Reference> {
        if used.is_empty() {
            return None;
        }
        let n = used.len() as f32;
        let rd = used.iter().map(|&k| diameter(k)).sum::<f32>() / n;
        let ra = used.iter().map(|&k| sections[k].section.area).sum::<f32>() / n;
        Some(Reference {
            diameter: rd,
            area: ra,
            sections: used,
            diameter_reduction_percent: 100.0 * (1.0 - d / rd),
            area_reduction_percent: 100.0 * (1.0 - a / ra),
        })
    };
    let at = sections[narrowest].at;
    let proximal = healthy.iter().any(|&k| sections[k].at < at);
    let distal: Vec<usize> = healthy.iter().copied().filter(|&k| sections[k].at > at).collect();
    let both = proximal && !distal.is_empty();
    Some(Stenosis {
        narrowest,
        at,
        diameter: d,
        area: a,
        distal: reference(distal),
        both_sides: if both { reference(healthy) } else { None },
    })
}

/// The section across `direction` whose loop goes around `centre`: from where a ray in the plane
/// first meets the wall (four directions are tried).
fn around(surface: &Surface, picker: &Picker, centre: Vec3, direction: Vec3) -> Option<Section> {
    let u = direction.any_orthonormal_vector();
    let w = direction.cross(u);
    for ray in [u, -u, w, -w] {
        let Some(hit) = picker.cast(&Ray { origin: centre, direction: ray }) else { continue };
        let Ok(section) = section_at(surface, SurfacePoint { point: hit.point, triangle: hit.triangle }, direction)
        else {
            continue;
        };
        if goes_around(&section.points, centre, u, w) {
            return Some(section);
        }
    }
    None
}

/// Whether the loop (in the plane of `u` and `w`) goes around `centre`.
fn goes_around(points: &[Vec3], centre: Vec3, u: Vec3, w: Vec3) -> bool {
    let flat: Vec<[f64; 2]> =
        points.iter().map(|&p| [f64::from((p - centre).dot(u)), f64::from((p - centre).dot(w))]).collect();
    vena_mesh::section::goes_around_origin(&flat)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An open tube along z, radius `r(z)`, from z = 0 to `length`.
    fn tube(length: f32, r: impl Fn(f32) -> f32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let (rings, around) = (200u32, 48u32);
        let mut p = Vec::new();
        for i in 0..=rings {
            let z = length * i as f32 / rings as f32;
            for j in 0..around {
                let a = std::f32::consts::TAU * j as f32 / around as f32;
                p.push([r(z) * a.cos(), r(z) * a.sin(), z]);
            }
        }
        let mut t = Vec::new();
        for i in 0..rings {
            for j in 0..around {
                let (a, b) = (i * around + j, i * around + (j + 1) % around);
                t.push([a, b, b + around]);
                t.push([a, b + around, a + around]);
            }
        }
        (p, t)
    }

    /// A tube of radius 2 along z narrowed to 1 at z = 20 over about `width`: its surface, its
    /// axis with the radius at each point, and its sections every fifth of the radius.
    fn narrowed(width: f32) -> (Surface, Picker, Vec<Vec3>, Vec<f32>, Vec<Along>) {
        let narrow = |z: f32| 2.0 - (-((z - 20.0) / width).powi(2)).exp();
        let (p, t) = tube(40.0, narrow);
        let (surface, picker) = (Surface::new(&p, &t).unwrap(), Picker::new(&p, &t).unwrap());
        let line: Vec<Vec3> = (0..=40).map(|z| Vec3::new(0.0, 0.0, z as f32)).collect();
        let radii: Vec<f32> = line.iter().map(|q| narrow(q.z)).collect();
        let all = sections_along(&surface, &picker, &line, &radii, |r| r / 5.0, || false).unwrap();
        (surface, picker, line, radii, all)
    }

    #[test]
    fn a_narrowing_tube_gives_its_areas_at_steps_that_follow_the_radius() {
        let narrow = |z: f32| 2.0 - (-((z - 20.0) / 3.0).powi(2)).exp();
        let (surface, picker, line, radii, all) = narrowed(3.0);
        assert!(all.len() > 80, "{}", all.len());
        for a in &all {
            let r = narrow(a.at);
            // A 48-gon's area is 0.9971 of its circle's.
            let want = std::f32::consts::PI * r * r * 0.9971;
            assert!((a.section.area - want).abs() < 0.01 * want, "at {}: {} against {want}", a.at, a.section.area);
            assert!((a.centre.z - a.at).abs() < 1e-4 && (a.direction - Vec3::Z).length() < 1e-4);
        }
        let thinnest = all.iter().min_by(|a, b| a.section.area.total_cmp(&b.section.area)).unwrap();
        assert!((thinnest.at - 20.0).abs() < 0.3 && (thinnest.section.diameter - 2.0).abs() < 0.02, "{thinnest:?}");
        // The step follows the radius: closer in the narrowing.
        let gap = |z: f32| {
            let k = all.iter().position(|a| a.at >= z).unwrap();
            all[k + 1].at - all[k].at
        };
        assert!((gap(5.0) - 0.4).abs() < 0.02 && (gap(20.0) - 0.2).abs() < 0.02);
        assert!(sections_along(&surface, &picker, &line, &radii, |r| r / 5.0, || true).is_err());
        // A radius of nothing (a tip) or a step of nothing still moves along, by a tenth of the
        // median radius and a ten-thousandth of the length at least.
        let mut tip = radii.clone();
        tip[40] = 5e-7;
        let ends = sections_along(&surface, &picker, &line, &tip, |r| r / 5.0, || false).unwrap();
        assert!(ends.len() < all.len() + 20, "{}", ends.len());
        let tiny = sections_along(&surface, &picker, &line, &radii, |_| 0.0, || false).unwrap();
        assert!(tiny.len() <= 10_001, "{}", tiny.len());
    }

    /// A tube of diameter 4 narrowed to 2 (a 50 % diameter stenosis) over a few millimetres.
    #[test]
    fn a_half_diameter_stenosis_is_fifty_and_seventy_five_percent() {
        let (.., all) = narrowed(2.0);
        let s = stenosis(&all, 2.0, 38.0).unwrap();
        assert!((s.at - 20.0).abs() < 0.3, "{s:?}");
        for r in [s.distal.as_ref().unwrap(), s.both_sides.as_ref().unwrap()] {
            assert!((r.diameter_reduction_percent - 50.0).abs() < 3.0, "{r:?}");
            assert!((r.area_reduction_percent - 75.0).abs() < 3.0, "{r:?}");
            assert!(r.sections.iter().all(|&k| all[k].section.diameter >= 3.6));
        }
        assert!(s.distal.unwrap().sections.iter().all(|&k| all[k].at > 20.0));
        assert!(stenosis(&all, 50.0, 60.0).is_none());
    }

    /// Narrowest at one end of the part looked at (a taper, or the narrowing cut off): nothing is
    /// healthy on both sides of it, and at the distal end nothing distal either.
    #[test]
    fn a_narrowing_at_the_end_of_the_part_is_not_measured_against_both_sides() {
        let (.., all) = narrowed(2.0);
        let proximal = stenosis(&all, 2.0, 20.0).unwrap();
        assert!((proximal.at - 20.0).abs() < 0.3, "{proximal:?}");
        assert!(proximal.distal.is_none() && proximal.both_sides.is_none(), "{proximal:?}");
        let distal = stenosis(&all, 20.0, 38.0).unwrap();
        assert!(distal.distal.is_some() && distal.both_sides.is_none(), "{distal:?}");
    }
}

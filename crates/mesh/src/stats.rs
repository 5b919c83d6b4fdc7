//! Whole-mesh measurements for `vena info` and the viewer's status: components, boundary and
//! non-manifold edges, closedness, area and volume.

use glam::DVec3;
use rayon::prelude::*;

use crate::mesh::{Bounds, Mesh};
use crate::topology::{BOUNDARY, Components, EdgeCounts, NON_MANIFOLD, Topology};

/// What `vena info` reports about a mesh's shape.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshStats {
    pub vertices: usize,
    pub triangles: usize,
    pub components: u32,
    /// Components with no boundary or non-manifold edge.
    pub closed_components: u32,
    pub edges: EdgeCounts,
    pub bounds: Bounds,
    pub area: f64,
    /// Sum of the closed components' enclosed volumes (positive when they face outward).
    pub closed_volume: f64,
}

impl MeshStats {
    pub fn compute(mesh: &Mesh, topology: &Topology) -> MeshStats {
        let components = Components::compute(mesh.positions.len(), &mesh.triangles);
        let count = components.count as usize;
        let bounds = mesh.bounds();
        let origin = bounds.center().as_dvec3();
        // Per component: whether any triangle has an open edge, and the signed volume (meaningful
        // only when closed), summed in parallel when there are few components.
        let contribution = |t: usize| {
            let tri = mesh.triangles[t];
            let o = &topology.opposite[3 * t..3 * t + 3];
            let is_open = o.iter().any(|&h| h == BOUNDARY || h == NON_MANIFOLD);
            let p = |i: u32| DVec3::from(mesh.positions[i as usize].map(f64::from)) - origin;
            (is_open, p(tri[0]).dot(p(tri[1]).cross(p(tri[2]))) / 6.0)
        };
        let labels = &components.triangle_labels;
        let per_component: Vec<(bool, f64)> = if count <= 4096 {
            (0..mesh.triangles.len())
                .into_par_iter()
                .with_min_len(1 << 14)
                .fold(
                    || vec![(false, 0.0f64); count],
                    |mut acc, t| {
                        let (open, v) = contribution(t);
                        let e = &mut acc[labels[t] as usize];
                        e.0 |= open;
                        e.1 += v;
                        acc
                    },
                )
                .reduce(
                    || vec![(false, 0.0f64); count],
                    |mut x, y| {
                        x.iter_mut().zip(y).for_each(|(a, b)| {
                            a.0 |= b.0;
                            a.1 += b.1;
                        });
                        x
                    },
                )
        } else {
            let mut acc = vec![(false, 0.0f64); count];
            for t in 0..mesh.triangles.len() {
                let (open, v) = contribution(t);
                let e = &mut acc[labels[t] as usize];
                e.0 |= open;
                e.1 += v;
            }
            acc
        };
        let closed_components = per_component.iter().filter(|c| !c.0).count() as u32;
        let closed_volume = per_component.iter().filter(|c| !c.0).map(|c| c.1).sum();
        MeshStats {
            vertices: mesh.positions.len(),
            triangles: mesh.triangles.len(),
            components: components.count,
            closed_components,
            edges: topology.edge_counts(&mesh.triangles),
            bounds,
            area: mesh.area(),
            closed_volume,
        }
    }

    pub fn is_closed(&self) -> bool {
        self.edges.boundary == 0 && self.edges.non_manifold == 0
    }
}

/// The decimals that print a number of about `scale` with `significant` significant digits, at
/// least `least` and at most `most`: one rule for every number Vena prints whatever the model's
/// units (a model in metres, or scaled by 1e-6, printed its numbers as 0.0000).
pub fn decimals(scale: f64, significant: u32, least: usize, most: usize) -> usize {
    if !(scale.is_finite() && scale != 0.0) {
        return least;
    }
    (i64::from(significant) - 1 - scale.abs().log10().floor() as i64).clamp(least as i64, most as i64) as usize
}

/// A size in bytes as people read it: `416 B`, `12.3 kB`, `19.9 MB`, `2.13 GB` (a small volume's
/// values printed as "0.0 MB").
pub fn byte_size(n: u64) -> String {
    let x = n as f64;
    match n {
        0..1_000 => format!("{n} B"),
        1_000..1_000_000 => format!("{:.1} kB", x / 1e3),
        1_000_000..1_000_000_000 => format!("{:.1} MB", x / 1e6),
        _ => format!("{:.2} GB", x / 1e9),
    }
}

/// A count as people read it: `3,762,176` (the command line and the viewer print counts so).
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::with_capacity(s.len() + s.len() / 3);
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod decimal_tests {
    use super::decimals;

    #[test]
    fn small_models_keep_their_digits() {
        assert_eq!(decimals(60.0, 5, 4, 20), 4);
        assert_eq!(decimals(6e-5, 5, 4, 20), 9);
        assert_eq!(decimals(1.1e-8, 5, 6, 20), 12);
        assert_eq!(decimals(0.0, 5, 4, 20), 4);
        assert_eq!(decimals(f64::NAN, 5, 6, 20), 6);
        // Four significant digits, at most six decimals (the legend's numbers).
        assert_eq!(decimals(0.001234, 4, 0, 6), 6);
        assert_eq!(decimals(-12.35, 4, 0, 6), 2);
        assert_eq!(decimals(1234.0, 4, 0, 6), 0);
    }

    #[test]
    fn sizes_are_said_in_their_unit() {
        use super::byte_size;
        assert_eq!([byte_size(416), byte_size(12_345), byte_size(19_900_000)], ["416 B", "12.3 kB", "19.9 MB"]);
        assert_eq!(byte_size(2_130_000_000), "2.13 GB");
    }
}

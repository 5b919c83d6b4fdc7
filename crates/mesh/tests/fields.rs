//! Curvature on shapes of known curvature, at two scales.

use vena_mesh::Mesh;
use vena_mesh::fields::curvatures;

fn sphere(r: f32) -> Mesh {
    let mut m = vena_mesh::samples::icosphere(5);
    for p in &mut m.positions {
        *p = p.map(|c| c * r);
    }
    m
}

/// A closed-off cylinder would have rims; an open one is enough: its boundary rings get NaN.
fn cylinder(r: f32, length: f32) -> Mesh {
    let (around, along) = (96u32, 60u32);
    let mut positions = Vec::new();
    for j in 0..=along {
        for i in 0..around {
            let a = i as f32 / around as f32 * std::f32::consts::TAU;
            // Every other ring turned half a step, so the triangles are nearly equilateral.
            let a = a + if j % 2 == 1 { std::f32::consts::PI / around as f32 } else { 0.0 };
            positions.push([r * a.cos(), r * a.sin(), length * j as f32 / along as f32]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..along {
        for i in 0..around {
            let (a, b) = (j * around + i, j * around + (i + 1) % around);
            let (c, d) = (a + around, b + around);
            if j % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([b, d, c]);
            } else {
                triangles.push([a, d, c]);
                triangles.push([a, b, d]);
            }
        }
    }
    let normals = vena_mesh::compute_normals(&positions, &triangles);
    let n = triangles.len() as u32;
    Mesh {
        positions,
        triangles,
        normals: Some(normals),
        groups: vec![vena_mesh::Group::new("cylinder", 0..n)],
        ..Mesh::default()
    }
}

#[test]
fn sphere_curvature_at_two_scales() {
    for r in [1.0f32, 250.0] {
        let (mean, gaussian) = curvatures(&sphere(r));
        assert!(mean.iter().all(|h| h.is_finite()), "a closed sphere has no boundary");
        for (h, k) in mean.iter().zip(&gaussian) {
            assert!((h * r - 1.0).abs() < 0.03, "mean curvature {h} on a sphere of radius {r}");
            assert!((k * r * r - 1.0).abs() < 0.03, "Gaussian curvature {k} on a sphere of radius {r}");
        }
    }
}

#[test]
fn cylinder_curvature_and_its_open_rims() {
    for r in [2.0f32, 0.01] {
        let m = cylinder(r, 3.0 * r);
        let (mean, gaussian) = curvatures(&m);
        let mut inside = 0;
        for (v, p) in m.positions.iter().enumerate() {
            let on_rim = p[2] == 0.0 || (p[2] - 3.0 * r).abs() < 1e-6 * r;
            if on_rim {
                assert!(mean[v].is_nan() && gaussian[v].is_nan(), "rim vertex {v} must have no value");
                continue;
            }
            inside += 1;
            assert!((mean[v] * 2.0 * r - 1.0).abs() < 0.03, "mean curvature {} on a cylinder of radius {r}", mean[v]);
            assert!(gaussian[v].abs() * r * r < 0.03, "Gaussian curvature {} on a cylinder", gaussian[v]);
        }
        assert!(inside > 1000);
    }
}

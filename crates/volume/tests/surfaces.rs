//! Surfaces of volumes in every format and placement convention, against their known geometry.

mod common;

use common::{Grid, write_mha, write_nifti, write_nrrd};
use glam::DVec3;
use vena_mesh::Mesh;
use vena_volume::{SurfaceOptions, read, surface};

const RADIUS: f64 = 9.0;

fn ball_grid() -> Grid {
    Grid::oblique([40, 36, 30], [0.7, 0.9, 1.3])
}

fn ball(grid: &Grid) -> Vec<u8> {
    let c = grid.centre();
    grid.labels(|p| u8::from(p.distance(c) <= RADIUS))
}

/// The enclosed volume of triangles `range` of `mesh` (positive when they face outward).
fn volume_of(mesh: &Mesh, range: std::ops::Range<u32>) -> f64 {
    mesh.triangles[range.start as usize..range.end as usize]
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| DVec3::from(mesh.positions[i as usize].map(f64::from)));
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Checks a ball's surface: centred, of the right radius (within half a voxel) and volume (2 %).
fn check_ball(mesh: &Mesh, grid: &Grid) {
    let centre = grid.centre();
    let n = mesh.positions.len() as f64;
    let mean = mesh.positions.iter().map(|p| DVec3::from(p.map(f64::from))).sum::<DVec3>() / n;
    let half_voxel = 0.5 * 0.7;
    assert!(mean.distance(centre) < half_voxel, "centre {mean} vs {centre}");
    let radii: Vec<f64> = mesh.positions.iter().map(|p| DVec3::from(p.map(f64::from)).distance(centre)).collect();
    let r = radii.iter().sum::<f64>() / n;
    assert!((r - RADIUS).abs() < half_voxel, "mean radius {r}");
    let v = volume_of(mesh, 0..mesh.triangles.len() as u32);
    let truth = 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    assert!((v / truth - 1.0).abs() < 0.02, "volume {v} vs {truth}");
    let topology = vena_mesh::Topology::build(mesh.positions.len(), &mesh.triangles);
    assert!(topology.is_closed_and_consistent(), "closed and consistently wound");
}

#[test]
fn a_ball_in_an_oblique_anisotropic_grid_is_in_place_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let grid = ball_grid();
    let data = ball(&grid);
    let files = [("sform.nii", 0), ("qform.nii.gz", 1), ("lps.nrrd", 2), ("ras.nrrd", 3), ("ball.mha", 4)];
    let mut surfaces = Vec::new();
    for (name, how) in files {
        let path = dir.path().join(name);
        match how {
            0 => write_nifti(&path, &grid, &data, false),
            1 => write_nifti(&path, &grid, &data, true),
            2 => write_nrrd(&path, &grid, &data, "left-posterior-superior", ""),
            3 => write_nrrd(&path, &grid, &data, "right-anterior-superior", ""),
            _ => write_mha(&path, &grid, &data),
        }
        let volume = read(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(volume.dims, grid.dims, "{name}");
        let err = (volume.ijk_to_lps - grid.ijk_to_lps).to_cols_array().iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-4, "{name}: placement off by {err}");
        let made = surface(&volume, &SurfaceOptions::default()).unwrap();
        assert_eq!(made.mesh.groups.len(), 1);
        assert_eq!(made.mesh.groups[0].name, "label 1");
        check_ball(&made.mesh, &grid);
        surfaces.push(made.mesh);
    }
    for (s, (name, _)) in surfaces.iter().zip(files).skip(1) {
        let worst = s
            .positions
            .iter()
            .zip(&surfaces[0].positions)
            .map(|(a, b)| DVec3::from(a.map(f64::from)).distance(DVec3::from(b.map(f64::from))))
            .fold(0.0, f64::max);
        assert!(s.triangles == surfaces[0].triangles && worst < 1e-3, "{name} gives the same surface (off by {worst})");
    }
}

#[test]
fn two_touching_labels_give_two_closed_surfaces_sharing_their_interface() {
    let grid = Grid::oblique([30, 30, 30], [1.0, 1.0, 1.0]);
    let c = grid.centre();
    let axis = grid.ijk_to_lps.x_axis.truncate().normalize();
    // A ball cut in two halves: label 1 on one side, label 2 on the other.
    let data = grid.labels(|p| {
        if p.distance(c) > 10.0 {
            0
        } else if (p - c).dot(axis) < 0.0 {
            1
        } else {
            2
        }
    });
    let volume = vena_volume::Volume {
        dims: grid.dims,
        values: data.iter().map(|&v| f32::from(v)).collect(),
        ijk_to_lps: grid.ijk_to_lps,
        scalar: vena_volume::ScalarType::U8,
        segments: Vec::new(),
        placement: String::new(),
        format: vena_volume::Format::Nifti,
    };
    let made = surface(&volume, &SurfaceOptions::default()).unwrap();
    let names: Vec<&str> = made.mesh.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["label 1", "label 2"]);
    let key = |m: &Mesh, t: &[u32; 3]| {
        let mut k = t.map(|i| m.positions[i as usize].map(f32::to_bits));
        k.sort();
        k
    };
    let mut sets = Vec::new();
    for g in &made.mesh.groups {
        let part = Mesh {
            positions: made.mesh.positions.clone(),
            triangles: made.mesh.triangles[g.triangles.start as usize..g.triangles.end as usize].to_vec(),
            ..Mesh::default()
        };
        let topology = vena_mesh::Topology::build(part.positions.len(), &part.triangles);
        assert!(topology.is_closed_and_consistent(), "{} is closed", g.name);
        assert!(volume_of(&made.mesh, g.triangles.clone()) > 0.0, "{} faces outward", g.name);
        sets.push(part.triangles.iter().map(|t| key(&made.mesh, t)).collect::<std::collections::HashSet<_>>());
    }
    let shared = sets[0].intersection(&sets[1]).count();
    // The interface: a disc of radius 10 mm of 1 mm voxels, two triangles per face.
    assert!(shared > 2 * 250, "{shared} triangles shared exactly by both surfaces");
    let (v1, v2) = (
        volume_of(&made.mesh, made.mesh.groups[0].triangles.clone()),
        volume_of(&made.mesh, made.mesh.groups[1].triangles.clone()),
    );
    let truth = 4.0 / 3.0 * std::f64::consts::PI * 1000.0;
    assert!(((v1 + v2) / truth - 1.0).abs() < 0.03, "halves {v1} + {v2} vs {truth}");
}

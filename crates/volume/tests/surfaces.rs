//! Surfaces of volumes in every format and placement convention, against their known geometry.

mod common;

use common::{Grid, write_mha, write_nifti, write_nrrd, write_vti};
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
    let files =
        [("sform.nii", 0), ("qform.nii.gz", 1), ("lps.nrrd", 2), ("ras.nrrd", 3), ("ball.mha", 4), ("ball.vti", 5)];
    let mut surfaces = Vec::new();
    for (name, how) in files {
        let path = dir.path().join(name);
        match how {
            0 => write_nifti(&path, &grid, &data, false),
            1 => write_nifti(&path, &grid, &data, true),
            2 => write_nrrd(&path, &grid, &data, "left-posterior-superior", ""),
            3 => write_nrrd(&path, &grid, &data, "right-anterior-superior", ""),
            4 => write_mha(&path, &grid, &data),
            _ => write_vti(&path, &grid, &data),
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
    let data = half_balls(&grid);
    let volume = vena_volume::Volume {
        dims: grid.dims,
        values: data.clone().into(),
        ijk_to_lps: grid.ijk_to_lps,
        scalar: vena_volume::ScalarType::U8,
        segments: Vec::new(),
        says_labels: None,
        warnings: Vec::new(),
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

/// A ball of radius 10 mm in `grid` cut in two: label 1 on one side, label 2 on the other.
fn half_balls(grid: &Grid) -> Vec<u8> {
    let c = grid.centre();
    let axis = grid.ijk_to_lps.x_axis.truncate().normalize();
    grid.labels(|p| {
        if p.distance(c) > 10.0 {
            0
        } else if (p - c).dot(axis) < 0.0 {
            1
        } else {
            2
        }
    })
}

fn volume_of_values(grid: &Grid, values: Vec<f32>, scalar: vena_volume::ScalarType) -> vena_volume::Volume {
    vena_volume::Volume {
        dims: grid.dims,
        values: values.into(),
        ijk_to_lps: grid.ijk_to_lps,
        scalar,
        segments: Vec::new(),
        says_labels: None,
        warnings: Vec::new(),
        placement: String::new(),
        format: vena_volume::Format::Nifti,
    }
}

#[test]
fn voxels_touching_along_an_edge_only_are_joined_into_one_closed_surface() {
    // Two voxels of label 1 meet along one edge; the surface would meet itself there.
    let grid = Grid::oblique([4, 4, 3], [1.0, 1.0, 1.0]);
    let mut values = vec![0.0f32; 4 * 4 * 3];
    values[1 + 4 * (1 + 4)] = 1.0;
    values[2 + 4 * (2 + 4)] = 1.0;
    let made = surface(
        &volume_of_values(&grid, values, vena_volume::ScalarType::U8),
        &SurfaceOptions { smooth: 0, ..Default::default() },
    )
    .unwrap();
    assert_eq!(made.mended, 1, "one voxel joins the label");
    let topology = vena_mesh::Topology::build(made.mesh.positions.len(), &made.mesh.triangles);
    assert!(topology.is_closed_and_consistent(), "a closed manifold surface");
    // Three voxels of 1 mm: 14 faces, 28 triangles.
    assert_eq!(made.mesh.triangles.len(), 28);
}

#[test]
fn a_grey_level_image_gives_the_surface_at_its_level() {
    // Intensity falls off from the centre: the level 100 lies on a sphere of RADIUS.
    let grid = ball_grid();
    let c = grid.centre();
    let mut values = Vec::new();
    let [nx, ny, nz] = grid.dims;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = grid.ijk_to_lps.transform_point3(DVec3::new(i as f64, j as f64, k as f64));
                values.push((100.0 + 20.0 * (RADIUS - p.distance(c))) as f32);
            }
        }
    }
    let volume = volume_of_values(&grid, values, vena_volume::ScalarType::F32);
    let made = surface(&volume, &SurfaceOptions { level: Some(100.0), ..Default::default() }).unwrap();
    assert_eq!(made.level, Some(100.0));
    assert_eq!(made.mesh.groups[0].name, "level 100");
    check_ball(&made.mesh, &grid);
    // Unsmoothed, the corners lie where the values cross the level: every vertex within a tenth
    // of the smallest voxel side of the sphere (the voxels' own faces stray up to half a voxel).
    let raw = surface(&volume, &SurfaceOptions { level: Some(100.0), smooth: 0, ..Default::default() }).unwrap();
    let worst = raw
        .mesh
        .positions
        .iter()
        .map(|p| (DVec3::from(p.map(f64::from)).distance(c) - RADIUS).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.07, "a vertex {worst} mm off the level's sphere");
    let e = surface(&volume, &SurfaceOptions { level: Some(1e6), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("no voxel is at or above the level"), "{e}");
}

/// Issue 27 (4): a level set (negative inside, as VMTK and ITK write them) at level 0 gives the
/// one closed vessel surface; `--inside above` gives what it gave before: the box with a hole.
#[test]
fn a_level_set_gives_its_inside_below_the_level() {
    let grid = ball_grid();
    let c = grid.centre();
    let [nx, ny, nz] = grid.dims;
    let mut values = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = grid.ijk_to_lps.transform_point3(DVec3::new(i as f64, j as f64, k as f64));
                values.push((p.distance(c) - RADIUS) as f32);
            }
        }
    }
    let volume = volume_of_values(&grid, values, vena_volume::ScalarType::F32);
    let made = surface(&volume, &SurfaceOptions { level: Some(0.0), ..Default::default() }).unwrap();
    assert_eq!(made.below, Some((true, "the side that does not touch the image's border")));
    let parts =
        |m: &Mesh| vena_mesh::MeshStats::compute(m, &vena_mesh::Topology::build(m.positions.len(), &m.triangles));
    assert_eq!(parts(&made.mesh).components, 1, "one surface");
    check_ball(&made.mesh, &grid);
    let said = vena_volume::describe(&volume, &made);
    assert!(said.contains("below 0 (the side that does not touch the image's border; --inside above"), "{said}");
    let above = surface(
        &volume,
        &SurfaceOptions { level: Some(0.0), inside: vena_volume::Inside::Above, ..Default::default() },
    )
    .unwrap();
    assert_eq!(parts(&above.mesh).components, 2, "the box, and the ball as a hole in it");
    // The ball of high values keeps its side: above.
    let bright: Vec<f32> = (0..volume.values.len()).map(|i| -volume.values.get(i)).collect();
    let bright = volume_of_values(&grid, bright, vena_volume::ScalarType::F32);
    let made = surface(&bright, &SurfaceOptions { level: Some(0.0), ..Default::default() }).unwrap();
    assert_eq!(made.below.map(|b| b.0), Some(false));
    check_ball(&made.mesh, &grid);
}

#[test]
fn decimation_keeps_each_label_closed_and_their_interface_shared() {
    let grid = Grid::oblique([30, 30, 30], [1.0, 1.0, 1.0]);
    let data: Vec<f32> = half_balls(&grid).into_iter().map(f32::from).collect();
    let volume = volume_of_values(&grid, data, vena_volume::ScalarType::U8);
    let full = surface(&volume, &SurfaceOptions::default()).unwrap();
    let half = surface(&volume, &SurfaceOptions { decimate: Some(0.5), ..Default::default() }).unwrap();
    let (n, m) = (full.mesh.triangles.len(), half.mesh.triangles.len());
    assert!(m < n * 7 / 10, "{m} of {n} triangles kept");
    for g in &half.mesh.groups {
        let tris = half.mesh.triangles[g.triangles.start as usize..g.triangles.end as usize].to_vec();
        let topology = vena_mesh::Topology::build(half.mesh.positions.len(), &tris);
        assert!(topology.is_closed_and_consistent(), "{} stays closed", g.name);
        let v = volume_of(&half.mesh, g.triangles.clone());
        let before =
            volume_of(&full.mesh, full.mesh.groups.iter().find(|f| f.name == g.name).unwrap().triangles.clone());
        assert!((v / before - 1.0).abs() < 0.03, "{}: {v} vs {before}", g.name);
    }
}

#[test]
fn a_slicer_segmentation_names_and_colours_its_labels() {
    let dir = tempfile::tempdir().unwrap();
    let grid = ball_grid();
    let path = dir.path().join("ball.seg.nrrd");
    let segments = "Segment0_Color:=0.9 0.1 0.2\nSegment0_ID:=Segment_1\nSegment0_LabelValue:=1\nSegment0_Layer:=0\nSegment0_Name:=internal carotid";
    write_nrrd(&path, &grid, &ball(&grid), "left-posterior-superior", segments);
    let volume = read(&path).unwrap();
    let made = surface(&volume, &SurfaceOptions::default()).unwrap();
    assert_eq!(made.mesh.groups[0].name, "internal carotid");
    assert_eq!(made.mesh.groups[0].colour, Some([0.9, 0.1, 0.2]));
    let said = vena_volume::describe(&volume, &made);
    assert!(said.contains("internal carotid (label 1)"), "{said}");
    assert!(said.contains("(unsigned 8-bit, 1 byte a voxel, "), "{said}");
}

#[test]
fn a_tube_keeps_its_radius_and_does_not_shrink() {
    // A vessel of radius 2.5 mm (a few voxels across) along an oblique line, in a NIfTI file.
    let dir = tempfile::tempdir().unwrap();
    let grid = Grid::oblique([48, 40, 36], [0.6, 0.7, 0.9]);
    let (c, axis) = (grid.centre(), DVec3::new(0.6, 0.5, 0.62).normalize());
    let radius = 2.5;
    let along = |p: DVec3| (p - c).dot(axis);
    let off = |p: DVec3| (p - c - axis * along(p)).length();
    let data = grid.labels(|p| u8::from(off(p) <= radius && along(p).abs() <= 10.0));
    let path = dir.path().join("tube.nii.gz");
    write_nifti(&path, &grid, &data, false);
    let made = surface(&read(&path).unwrap(), &SurfaceOptions::default()).unwrap();
    let side: Vec<f64> = made
        .mesh
        .positions
        .iter()
        .map(|p| DVec3::from(p.map(f64::from)))
        .filter(|&p| along(p).abs() < 6.0)
        .map(off)
        .collect();
    assert!(side.len() > 200, "{} vertices along the side", side.len());
    let mean = side.iter().sum::<f64>() / side.len() as f64;
    assert!((mean - radius).abs() < 0.5 * 0.6, "mean radius {mean} of {radius}");
    let truth = std::f64::consts::PI * radius * radius * 20.0;
    let v = volume_of(&made.mesh, 0..made.mesh.triangles.len() as u32);
    let voxels = made.labels[0].1 as f64 * read(&path).unwrap().voxel_volume();
    assert!((v / voxels - 1.0).abs() < 0.02, "smoothing keeps the voxels' volume: {v} vs {voxels} (a tube of {truth})");
}

#[test]
fn labels_past_65535_are_told_apart_too() {
    // Two half-balls labelled 3 and 70000 (a 32-bit label map), and only the second asked for.
    let grid = Grid::oblique([30, 30, 30], [1.0, 1.0, 1.0]);
    let values: Vec<f32> = half_balls(&grid).into_iter().map(|v| [0.0, 3.0, 70000.0][v as usize]).collect();
    let volume = volume_of_values(&grid, values, vena_volume::ScalarType::U32);
    let all = surface(&volume, &SurfaceOptions::default()).unwrap();
    let names: Vec<&str> = all.mesh.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["label 3", "label 70000"]);
    let one = surface(&volume, &SurfaceOptions { label: Some(70000), ..Default::default() }).unwrap();
    assert_eq!(one.mesh.groups.len(), 1);
    assert_eq!(one.mesh.groups[0].triangles.len(), all.mesh.groups[1].triangles.len());
    assert_eq!(one.mesh.cell_data[0].values[0], 70000.0);
}

/// A pseudo-random number in 0..1 from an index (a fixed hash, so the tests repeat).
fn noise(i: usize) -> f32 {
    let mut x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= x >> 29;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    ((x >> 40) as f32) / (1u64 << 24) as f32
}

/// 36.8: a float32 label map with labels 1, 2 and 3 (what MONAI writes) gives three surfaces; it
/// used to be thresholded at 1.5, losing label 1 and merging 2 and 3. `--label` picks one of it.
#[test]
fn a_float_label_map_keeps_every_label() {
    let grid = Grid::oblique([30, 30, 30], [1.0, 1.0, 1.0]);
    let c = grid.centre();
    let values: Vec<f32> = grid
        .labels(|p| {
            let d = p.distance(c);
            if d <= 4.0 {
                1
            } else if d <= 8.0 {
                2
            } else if d <= 11.0 {
                3
            } else {
                0
            }
        })
        .into_iter()
        .map(f32::from)
        .collect();
    let volume = volume_of_values(&grid, values, vena_volume::ScalarType::F32);
    let kind = volume.kind(vena_volume::Reading::Auto).unwrap();
    assert!(kind.labels, "{}", kind.why);
    let made = surface(&volume, &SurfaceOptions { smooth: 0, ..Default::default() }).unwrap();
    let names: Vec<&str> = made.mesh.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["label 1", "label 2", "label 3"]);
    assert!(made.why.contains("3 distinct whole values"), "{}", made.why);
    let one = surface(&volume, &SurfaceOptions { label: Some(1), smooth: 0, ..Default::default() }).unwrap();
    assert_eq!(one.mesh.groups.len(), 1);
    // --label with --level, or on an image, is an error, not ignored.
    let e = surface(&volume, &SurfaceOptions { label: Some(2), level: Some(1.5), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("--label 2 picks one label"), "{e}");
}

/// 36.4: an ordinary int16 CT (many values, noisy) is an image, not hundreds of label surfaces;
/// a uint8 image with few values but noise is one too; `--labels` insists.
#[test]
fn an_image_with_whole_values_is_not_taken_as_labels() {
    let grid = Grid::oblique([40, 40, 20], [0.8, 0.8, 1.5]);
    let c = grid.centre();
    let [nx, ny, nz] = grid.dims;
    let mut ct = Vec::new();
    let mut mr = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let at = i + nx * (j + ny * k);
                let p = grid.ijk_to_lps.transform_point3(DVec3::new(i as f64, j as f64, k as f64));
                let inside = p.distance(c) <= RADIUS;
                ct.push((if inside { 300.0 } else { 40.0 } + 40.0 * noise(at)).round());
                mr.push((if inside { 120.0 } else { 20.0 } + 8.0 * noise(at + 7)).round());
            }
        }
    }
    for (name, values, scalar) in [("ct", ct, vena_volume::ScalarType::I16), ("mr", mr, vena_volume::ScalarType::U8)] {
        let volume = volume_of_values(&grid, values, scalar);
        let kind = volume.kind(vena_volume::Reading::Auto).unwrap();
        assert!(!kind.labels, "{name}: {}", kind.why);
        assert!(kind.why.contains("--labels"), "{name}: {}", kind.why);
        let made = surface(&volume, &SurfaceOptions::default()).unwrap();
        assert_eq!(made.mesh.groups.len(), 1, "{name}: one surface at the level");
        assert!(made.level.is_some());
        let asked = volume.kind(vena_volume::Reading::Labels).unwrap();
        assert!(asked.labels, "{name}");
        let e = surface(&volume, &SurfaceOptions { label: Some(300), ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("picks one label of a label map"), "{name}: {e}");
    }
}

/// 36.9: one infinite voxel no longer makes the default level infinite; labels above 2²⁴, which
/// float32 cannot tell apart, are refused by name rather than rounded.
#[test]
fn values_that_would_poison_the_defaults_are_kept_out() {
    let grid = ball_grid();
    let c = grid.centre();
    let mut values: Vec<f32> =
        grid.labels(|p| u8::from(p.distance(c) <= RADIUS)).into_iter().map(|v| 50.0 * v as f32 + 0.5).collect();
    values[0] = f32::INFINITY;
    values[1] = f32::NAN;
    let volume = volume_of_values(&grid, values, vena_volume::ScalarType::F32);
    assert_eq!(volume.range(), [0.5, 50.5]);
    let made = surface(&volume, &SurfaceOptions::default()).unwrap();
    assert_eq!(made.level, Some(25.5));
    check_ball(&made.mesh, &grid);

    // 16777217 as a float32 sample is 16777216.
    let big =
        volume_of_values(&grid, vec![16_777_217u32 as f32; grid.dims.iter().product()], vena_volume::ScalarType::U32);
    let e = big.kind(vena_volume::Reading::Labels).unwrap_err();
    assert!(e.to_string().contains("16777216"), "{e}");
    assert!(!big.kind(vena_volume::Reading::Auto).unwrap().labels);
}

/// 36.2: a speckle of isolated voxels (six faces each) is refused before its surfaces are built,
/// with the numbers; the count is exact.
#[test]
fn surfaces_too_large_to_build_are_refused_first() {
    let grid = Grid::oblique([20, 20, 20], [1.0, 1.0, 1.0]);
    // A voxel on every other grid point: 1000 isolated voxels, 6000 faces.
    let mut values = vec![0f32; 8000];
    for k in (0..20).step_by(2) {
        for j in (0..20).step_by(2) {
            for i in (0..20).step_by(2) {
                values[i + 20 * (j + 20 * k)] = 1.0;
            }
        }
    }
    let volume = volume_of_values(&grid, values, vena_volume::ScalarType::U8);
    let e = surface(&volume, &SurfaceOptions { max_faces: Some(5999), ..Default::default() }).unwrap_err();
    assert!(matches!(e, vena_volume::ErrorKind::TooLarge(_)), "{e}");
    assert!(e.to_string().contains("6,000 voxel faces") && e.to_string().contains("--label"), "{e}");
    let made = surface(&volume, &SurfaceOptions { max_faces: Some(6000), smooth: 0, ..Default::default() }).unwrap();
    assert_eq!(made.mesh.triangles.len(), 12_000);
}

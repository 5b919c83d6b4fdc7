//! Every format variant VTK writes reads back as the same mesh; writers round-trip.

mod common;

use vena_mesh::{Format, LoadOptions, NormalsSource, WriteFormat};

const SPHERE_VARIANTS: &[&str] = &[
    "sphere_binary.vtk",
    "sphere_51_ascii.vtk",
    "sphere_51_binary.vtk",
    "sphere_ascii.vtp",
    "sphere_binary.vtp",
    "sphere_binary_zlib.vtp",
    "sphere_appended_raw.vtp",
    "sphere_appended_raw_zlib64.vtp",
    "sphere_appended_base64.vtp",
    "sphere_ascii.ply",
    "sphere_binary_le.ply",
    "sphere_binary_be.ply",
];

/// Same vertices (within what a 6-digit ASCII writer keeps) and the same triangles, in order:
/// VTK's writers keep point and cell order.
fn assert_same(name: &str, a: &vena_mesh::Mesh, b: &vena_mesh::Mesh) {
    assert_eq!((a.vertex_count(), a.triangle_count()), (b.vertex_count(), b.triangle_count()), "{name}: counts");
    for (i, (p, q)) in a.positions.iter().zip(&b.positions).enumerate() {
        let d = (glam::Vec3::from(*p) - glam::Vec3::from(*q)).abs().max_element();
        assert!(d < 1e-4, "{name}: vertex {i} is {q:?}, expected {p:?}");
    }
    assert!(a.triangles == b.triangles, "{name}: triangles differ");
}

#[test]
fn every_vtk_writer_variant_reads_as_the_same_sphere() {
    let reference = common::load_keep(&common::fixture("sphere_ascii.vtk"));
    assert_eq!((reference.vertex_count(), reference.triangle_count()), (162, 320));
    for name in SPHERE_VARIANTS {
        assert_same(name, &reference, &common::load_keep(&common::fixture(name)));
    }
}

#[test]
fn binary_variants_are_bit_exact() {
    let a = common::load_keep(&common::fixture("sphere_binary.vtk"));
    for name in [
        "sphere_51_binary.vtk",
        "sphere_binary.vtp",
        "sphere_binary_zlib.vtp",
        "sphere_appended_raw.vtp",
        "sphere_appended_raw_zlib64.vtp",
        "sphere_appended_base64.vtp",
        "sphere_binary_le.ply",
        "sphere_binary_be.ply",
    ] {
        let b = common::load_keep(&common::fixture(name));
        assert!(a.positions == b.positions, "{name}: positions are not bit-identical");
        assert!(a.triangles == b.triangles, "{name}: triangles differ");
    }
}

#[test]
fn binary_stl_is_welded_back_to_the_sphere() {
    let stl = common::load_keep(&common::fixture("sphere_binary.stl"));
    let vtk = common::load_keep(&common::fixture("sphere_binary.vtk"));
    // VTK's sphere repeats no coordinates, so welding restores every shared vertex.
    assert_eq!(stl.vertex_count(), vtk.vertex_count());
    assert_eq!(common::mesh_corners(&stl), common::mesh_corners(&vtk));
}

#[test]
fn the_sphere_is_closed_and_outward() {
    for name in SPHERE_VARIANTS {
        let m = common::load(&common::fixture(name));
        let v = common::signed_volume(&m);
        // A 16 × 12 sphere of radius 10 holds a little less than 4/3 π 10³ ≈ 4189.
        assert!(v > 3600.0 && v < 4189.0, "{name}: volume {v}");
    }
}

#[test]
fn file_normals_are_used_when_asked_for() {
    let opts = LoadOptions { normals: NormalsSource::File, ..LoadOptions::default() };
    for name in ["sphere_ascii.vtk", "sphere_51_binary.vtk", "sphere_binary_zlib.vtp", "sphere_ascii.ply"] {
        let path = common::fixture(name);
        let file = vena_mesh::load_with(&path, &opts).unwrap().mesh;
        let computed = common::load(&path);
        let (nf, nc) = (file.normals.unwrap(), computed.normals.unwrap());
        assert_ne!(nf, nc, "{name}: the file's normals are VTK's, not ours");
        // Both point outward from the sphere's centre (1, 2, 3).
        for (i, p) in file.positions.iter().enumerate() {
            let radial = glam::Vec3::from(*p) - glam::Vec3::new(1.0, 2.0, 3.0);
            assert!(glam::Vec3::from(nf[i]).dot(radial) > 0.0, "{name}: file normal {i} points inward");
            assert!(glam::Vec3::from(nc[i]).dot(radial) > 0.0, "{name}: computed normal {i} points inward");
        }
    }
}

#[test]
fn every_cell_type_is_handled() {
    for name in ["mixed_cells.vtk", "mixed_cells_51.vtk", "mixed_cells.vtp"] {
        let m = common::load_keep(&common::fixture(name));
        // quad → 2, pentagon → 3, strip of 6 points → 4; the line and the vertex are skipped.
        assert_eq!(m.triangle_count(), 9, "{name}");
        assert!(m.warnings.iter().any(|w| w.kind == "skipped-cells"), "{name}: {:?}", m.warnings);
        // Strips alternate their winding so that neighbours run their shared edge in opposite
        // directions (consistently oriented).
        let strip = &m.triangles[5..9];
        for pair in strip.windows(2) {
            let edges = |t: &[u32; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
            let shared = edges(&pair[0]).iter().filter(|(a, b)| edges(&pair[1]).contains(&(*b, *a))).count();
            assert_eq!(shared, 1, "{name}: strip triangles {pair:?} are not consistently wound");
        }
    }
}

#[test]
fn writers_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let original = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp"));
    let expected = common::mesh_corners(&original);
    for (name, format) in [
        ("a.obj", WriteFormat::Obj),
        ("a.stl", WriteFormat::StlBinary),
        ("b.stl", WriteFormat::StlAscii),
        ("a.ply", WriteFormat::PlyBinary),
        ("b.ply", WriteFormat::PlyAscii),
    ] {
        let path = dir.path().join(name);
        vena_mesh::save(&original, &path, format).unwrap();
        let back = common::load_keep(&path);
        assert_eq!(back.vertex_count(), original.vertex_count(), "{name}");
        assert_eq!(common::mesh_corners(&back), expected, "{name}: written with Rust's shortest round-trip floats");
    }
}

#[test]
fn format_detection_by_content() {
    let dir = tempfile::tempdir().unwrap();
    for (fixture, format) in [
        ("sphere_ascii.vtk", Format::Vtk),
        ("sphere_binary.vtp", Format::Vtp),
        ("sphere_binary_le.ply", Format::Ply),
        ("sphere_binary.stl", Format::Stl),
    ] {
        let path = dir.path().join(format!("{fixture}.model"));
        std::fs::copy(common::fixture(fixture), &path).unwrap();
        let loaded = vena_mesh::load_with(&path, &LoadOptions::default()).unwrap();
        assert_eq!(loaded.origin, vena_mesh::Origin::File(format), "{fixture}");
    }
    let obj = dir.path().join("vessel.mesh");
    std::fs::copy(common::corpus_file("vascular/aneurisk_C0015_ica_vampy.obj"), &obj).unwrap();
    assert_eq!(
        vena_mesh::load_with(&obj, &LoadOptions::default()).unwrap().origin,
        vena_mesh::Origin::File(Format::Obj)
    );
}

#[test]
fn vtk_legacy_point_data_arrays_are_kept_as_scalars_vectors_and_fields() {
    // Written by VTK 9's vtkPolyDataWriter (make_fixtures.py): SCALARS, VECTORS and a FIELD in
    // ASCII; a FIELD of all three in binary. The NORMALS are the normals, not data.
    for name in ["sphere_arrays_ascii.vtk", "sphere_arrays_binary.vtk"] {
        let m = common::load_keep(&common::fixture(name));
        let get = |n: &str| m.point_data.iter().find(|a| a.name == n).unwrap_or_else(|| panic!("{name}: no {n}"));
        assert_eq!(m.point_data.len(), 3, "{name}: {:?}", m.point_data.iter().map(|a| &a.name).collect::<Vec<_>>());
        let (pressure, velocity, label) = (get("Pressure"), get("Velocity"), get("Label"));
        assert_eq!((pressure.components, velocity.components, label.components), (1, 3, 1), "{name}");
        for (v, p) in m.positions.iter().enumerate() {
            assert!((pressure.values[v] - 10.0 * p[2]).abs() < 1e-4, "{name}: Pressure at vertex {v}");
            let vel = &velocity.values[3 * v..3 * v + 3];
            assert!((vel[0] - p[0]).abs() < 1e-5 && (vel[1] + p[1]).abs() < 1e-5 && vel[2] == 0.5, "{name}");
            assert_eq!(label.values[v], if p[2] < 0.0 { 0.0 } else { 1.0 }, "{name}");
        }
        assert_eq!(m.validate(), Ok(()));
    }
}

#[test]
fn vtp_point_data_arrays_are_kept_in_every_layout() {
    for layout in ["ascii", "binary", "appended", "zlib"] {
        let name = format!("sphere_arrays_{layout}.vtp");
        let m = common::load_keep(&common::fixture(&name));
        let names: Vec<(&str, usize)> = m.point_data.iter().map(|a| (a.name.as_str(), a.components)).collect();
        // The Normals array is the normals, not data.
        assert_eq!(names, [("Pressure", 1), ("Velocity", 3), ("Label", 1)], "{name}");
        for (v, p) in m.positions.iter().enumerate() {
            let pressure = m.point_data[0].values[v];
            assert!((pressure - 10.0 * p[2]).abs() < 1e-4, "{name}: Pressure at vertex {v} is {pressure}");
            let velocity = &m.point_data[1].values[3 * v..3 * v + 3];
            assert!((velocity[0] - p[0]).abs() < 1e-5 && (velocity[1] + p[1]).abs() < 1e-5 && velocity[2] == 0.5);
            assert_eq!(m.point_data[2].values[v], if p[2] < 0.0 { 0.0 } else { 1.0 });
        }
        assert_eq!(m.point_data[0].range(), Some([-20.0, 20.0]), "{name}");
        let speed = m.point_data[1].magnitude();
        assert!((speed[0] - (m.positions[0][0].hypot(m.positions[0][1]).hypot(0.5))).abs() < 1e-5);
        assert_eq!(m.validate(), Ok(()));
    }
}

#[test]
fn ply_extra_vertex_properties_are_kept_as_point_data() {
    // A tetrahedron with colours (alpha too), a float `quality` and a uchar `label` per vertex, in
    // ASCII and in little-endian binary.
    let header = |format: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
             property float quality\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
             property uchar alpha\nproperty uchar label\nelement face 4\nproperty list uchar int vertex_indices\n\
             end_header\n"
        )
    };
    let vertices = [
        ([0.0f32, 0.0, 0.0], 0.5f32, 3u8),
        ([1.0, 0.0, 0.0], 1.5, 7),
        ([0.0, 1.0, 0.0], -2.0, 3),
        ([0.0, 0.0, 1.0], 4.25, 9),
    ];
    let faces = [[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    let mut ascii = header("ascii");
    for (p, q, l) in &vertices {
        ascii += &format!("{} {} {} {q} 200 10 10 255 {l}\n", p[0], p[1], p[2]);
    }
    for f in &faces {
        ascii += &format!("3 {} {} {}\n", f[0], f[1], f[2]);
    }
    let mut binary = header("binary_little_endian").into_bytes();
    for (p, q, l) in &vertices {
        for x in p.iter().chain([q]) {
            binary.extend_from_slice(&x.to_le_bytes());
        }
        binary.extend_from_slice(&[200, 10, 10, 255, *l]);
    }
    for f in &faces {
        binary.push(3);
        for v in f {
            binary.extend_from_slice(&(*v as i32).to_le_bytes());
        }
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in [("ascii.ply", ascii.into_bytes()), ("binary.ply", binary)] {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let m = common::load_keep(&path);
        let names: Vec<&str> = m.point_data.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["quality", "label"], "{name}: colours and alpha are not data");
        assert!(m.colours.is_some(), "{name}");
        for (v, p) in m.positions.iter().enumerate() {
            let k = vertices.iter().position(|(q, _, _)| q == p).unwrap();
            assert_eq!(m.point_data[0].values[v], vertices[k].1, "{name}: quality of vertex {v}");
            assert_eq!(m.point_data[1].values[v], f32::from(vertices[k].2), "{name}: label of vertex {v}");
        }
    }
}

#[test]
fn vtp_writer_keeps_the_point_data_arrays() {
    let m = common::load_keep(&common::fixture("sphere_arrays_binary.vtp"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("again.vtp");
    vena_mesh::save(&m, &out, WriteFormat::Vtp).unwrap();
    let again = common::load_keep(&out);
    let names = |m: &vena_mesh::Mesh| m.point_data.iter().map(|a| (a.name.clone(), a.components)).collect::<Vec<_>>();
    assert_eq!(names(&again), names(&m), "the normals are the normals again, the arrays arrays");
    assert!(again.point_data == m.point_data, "the values come back");
}

#[test]
fn ply_writer_keeps_the_point_data_arrays() {
    let m = common::load_keep(&common::fixture("sphere_arrays_binary.vtp"));
    let dir = tempfile::tempdir().unwrap();
    for (name, format) in [("a.ply", WriteFormat::PlyAscii), ("b.ply", WriteFormat::PlyBinary)] {
        let out = dir.path().join(name);
        vena_mesh::save(&m, &out, format).unwrap();
        let again = common::load_keep(&out);
        let names: Vec<&str> = again.point_data.iter().map(|a| a.name.as_str()).collect();
        // PLY has no vectors: Velocity comes back as its three components.
        assert_eq!(names, ["Pressure", "Velocity_0", "Velocity_1", "Velocity_2", "Label"], "{name}");
        assert_eq!(again.point_data[0].values, m.point_data[0].values, "{name}");
        assert_eq!(again.point_data[2].values, m.point_data[1].component(1), "{name}");
        assert_eq!(again.point_data[4].values, m.point_data[2].values, "{name}");
    }
}

#[test]
fn cell_data_goes_to_each_triangle_of_its_cell_in_vtp_and_vtk() {
    // Written by VTK (make_fixtures.py): 6 quads after 2 vertex cells; QuadId and CentreX per cell.
    // The same as VTK legacy files: QuadId as cell SCALARS (ascii), both in a FIELD (binary).
    for name in [
        "quads_cell_data_binary.vtp",
        "quads_cell_data_zlib.vtp",
        "quads_cell_data_ascii.vtk",
        "quads_cell_data_binary.vtk",
    ] {
        let m = common::load_keep(&common::fixture(name));
        assert_eq!(m.triangle_count(), 12, "{name}: two triangles a quad");
        let mut names: Vec<&str> = m.cell_data.iter().map(|a| a.name.as_str()).collect();
        names.sort();
        assert_eq!(names, ["CentreX", "QuadId"], "{name}");
        let get = |n: &str| &m.cell_data.iter().find(|a| a.name == n).unwrap().values;
        let (id, x) = (get("QuadId"), get("CentreX"));
        // Each triangle has its quad's values: its own centre is within the quad (a third of a
        // cell width from the quad's centre at most), and the two triangles of a quad agree.
        for (t, tri) in m.triangles.iter().enumerate() {
            let cx = tri.iter().map(|&v| m.positions[v as usize][0]).sum::<f32>() / 3.0;
            assert!((cx - x[t]).abs() < 0.2, "{name}: triangle {t} at x {cx} has its quad's centre {}", x[t]);
            assert!((0.0..6.0).contains(&id[t]), "{name}: the vertex cells' values went nowhere, not {}", id[t]);
        }
        for q in 0..6 {
            assert_eq!(id.iter().filter(|&&v| v == q as f32).count(), 2, "{name}: quad {q} has two triangles");
        }
        // Through subdivision (children inherit) and the VTP writer.
        let s = vena_mesh::subdivide::subdivide(
            &m,
            &vena_mesh::subdivide::SubdivideOptions { levels: 1, ..Default::default() },
        )
        .unwrap();
        assert_eq!(s.validate(), Ok(()));
        assert!(s.cell_data.iter().all(|a| a.values.len() == 6 * m.triangle_count()));
        let sub_id = &s.cell_data.iter().find(|a| a.name == "QuadId").unwrap().values;
        assert_eq!(&sub_id[..6], &[id[0]; 6]);
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("again.vtp");
        vena_mesh::save(&m, &out, WriteFormat::Vtp).unwrap();
        let again = common::load_keep(&out);
        assert!(again.cell_data == m.cell_data, "{name}: cell data comes back from our own VTP");
    }
}

#[test]
fn ply_face_properties_are_kept_as_cell_data() {
    // A square pyramid: a quad base (two triangles) and four triangles, each face with a region.
    let ply = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n\
               element face 5\nproperty list uchar int vertex_indices\nproperty uchar region\nproperty float wall\n\
               end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n\
               4 0 3 2 1 7 0.5\n3 0 1 4 1 1.5\n3 1 2 4 2 2.5\n3 2 3 4 3 3.5\n3 3 0 4 4 4.5\n";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pyramid.ply");
    std::fs::write(&path, ply).unwrap();
    let m = common::load_keep(&path);
    assert_eq!(m.triangle_count(), 6);
    let names: Vec<&str> = m.cell_data.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["region", "wall"]);
    assert_eq!(m.cell_data[0].values, [7.0, 7.0, 1.0, 2.0, 3.0, 4.0], "the quad's two triangles share its region");
    assert_eq!(m.cell_data[1].values, [0.5, 0.5, 1.5, 2.5, 3.5, 4.5]);
}

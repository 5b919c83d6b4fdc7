//! SPEC §1.1 quirks, each against the same model written the plain way.

mod common;

use std::path::Path;

use vena_mesh::{Mesh, MeshStats, Topology};

const ANEURISM_OBJ: &str = "vascular/aneurisk_C0015_ica_vampy.obj";

fn text(rel: &str) -> String {
    std::fs::read_to_string(common::corpus_file(rel)).unwrap()
}

fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// The aneurism OBJ with each face line rewritten by `f`.
fn rewrite_faces(f: impl Fn(&[i64], i64) -> String) -> String {
    let mut out = String::new();
    let mut vertices = 0i64;
    for line in text(ANEURISM_OBJ).lines() {
        if line.starts_with("v ") {
            vertices += 1;
        }
        if let Some(rest) = line.strip_prefix("f ") {
            let idx: Vec<i64> = rest.split_whitespace().map(|t| t.parse().unwrap()).collect();
            out.push_str(&f(&idx, vertices));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

#[test]
fn negative_indices_match_absolute_ones() {
    let dir = tempfile::tempdir().unwrap();
    // Every face written relative to the vertices so far: -1 is the last vertex.
    let relative = rewrite_faces(|idx, n| {
        let rel: Vec<String> = idx.iter().map(|i| (i - n - 1).to_string()).collect();
        format!("f {}", rel.join(" "))
    });
    let original = common::load_keep(&common::corpus_file(ANEURISM_OBJ));
    // Repeated 8 times so the file is large enough to be mapped and parsed in many chunks, whose
    // relative indices reach back into earlier chunks.
    let big = write(dir.path(), "relative.obj", relative.repeat(8));
    let m = common::load_keep(&big);
    assert_eq!(m.vertex_count(), original.vertex_count() * 8);
    assert_eq!(m.triangle_count(), original.triangle_count() * 8);
    let copy = 5 * original.vertex_count() as u32;
    let t = original.triangle_count();
    for (k, tri) in original.triangles.iter().enumerate() {
        assert_eq!(m.triangles[5 * t + k], tri.map(|i| i + copy), "triangle {k} of copy 5");
    }
    // The trimesh file with relative indices is a closed cube.
    let cube = common::load(&common::corpus_file("quirks/trimesh/negative_indices.obj"));
    let stats = MeshStats::compute(&cube, &Topology::build(cube.vertex_count(), &cube.triangles));
    assert!(stats.is_closed() && (stats.closed_volume - 8.0).abs() < 1e-6, "a 2 × 2 × 2 cube: {stats:?}");
}

#[test]
fn line_continuation_joins_lines() {
    let dir = tempfile::tempdir().unwrap();
    let original = text("quirks/trimesh/wallhole.obj");
    let joined = original.replace("\\\r\n", " ").replace("\\\n", " ");
    assert_ne!(joined, original, "the file has continued lines");
    let a = common::load_keep(&common::corpus_file("quirks/trimesh/wallhole.obj"));
    let b = common::load_keep(&write(dir.path(), "joined.obj", joined));
    assert_eq!(common::mesh_corners(&a), common::mesh_corners(&b));
    assert_eq!(a.triangle_count(), 66);
}

#[test]
fn line_ends_and_encodings_do_not_matter() {
    let dir = tempfile::tempdir().unwrap();
    let lf = text(ANEURISM_OBJ);
    let reference = common::load_keep(&common::corpus_file(ANEURISM_OBJ));
    let crlf = lf.replace('\n', "\r\n");
    let cr = lf.replace('\n', "\r");
    let mut utf16le = vec![0xFF, 0xFE];
    utf16le.extend(lf.encode_utf16().flat_map(u16::to_le_bytes));
    let mut utf8_bom = vec![0xEF, 0xBB, 0xBF];
    utf8_bom.extend_from_slice(lf.as_bytes());
    let trailing = lf.replace('\n', " \t \n");
    for (name, bytes) in [
        ("crlf.obj", crlf.into_bytes()),
        ("cr.obj", cr.into_bytes()),
        ("utf16le.obj", utf16le),
        ("utf8bom.obj", utf8_bom),
        ("trailing.obj", trailing.into_bytes()),
    ] {
        let m = common::load_keep(&write(dir.path(), name, bytes));
        assert!(m.positions == reference.positions, "{name}: positions differ");
        assert!(m.triangles == reference.triangles, "{name}: triangles differ");
    }
}

#[test]
fn concave_polygon_keeps_its_area() {
    let path = common::corpus_file("quirks/assimp/concave_polygon.obj");
    let m = common::load_keep(&path);
    // The polygon's own area by Newell's formula over its corners, as listed in the file.
    let face: Vec<usize> = text("quirks/assimp/concave_polygon.obj")
        .lines()
        .find_map(|l| l.strip_prefix("f "))
        .unwrap()
        .split_whitespace()
        .map(|t| t.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
        .collect();
    let p = |i: usize| glam::DVec3::from(m.positions[i].map(f64::from));
    let newell: glam::DVec3 = (0..face.len()).map(|k| p(face[k]).cross(p(face[(k + 1) % face.len()]))).sum();
    let polygon_area = newell.length() / 2.0;
    let triangles_area = m.area();
    assert!(
        (triangles_area - polygon_area).abs() < 1e-6 * polygon_area,
        "triangulation covers {triangles_area}, the polygon is {polygon_area}"
    );
    // A fan would have covered area outside the polygon (overlapping triangles).
    let fan_area: f64 =
        (1..face.len() - 1).map(|k| (p(face[k]) - p(face[0])).cross(p(face[k + 1]) - p(face[0])).length() / 2.0).sum();
    assert!(fan_area > polygon_area * 1.01, "the test polygon must be one a fan gets wrong");
}

#[test]
fn polygons_are_triangulated_in_their_plane() {
    for (rel, polygons) in
        [("quirks/draco/octagon.obj", 1), ("quirks/trimesh/rabbit.obj", 502), ("quirks/assimp/box_longline.obj", 6)]
    {
        let m = common::load_keep(&common::corpus_file(rel));
        // The file's polygons (more than three corners), as vertex indices, read independently.
        let faces: Vec<Vec<u32>> = text(rel)
            .lines()
            .filter_map(|l| l.strip_prefix("f "))
            .map(|f| f.split_whitespace().map(|t| t.split('/').next().unwrap().parse::<u32>().unwrap() - 1).collect())
            .filter(|f: &Vec<u32>| f.len() > 3)
            .collect();
        assert_eq!(faces.len(), polygons, "{rel}: polygons in the file");
        let p = |i: u32| glam::DVec3::from(m.positions[i as usize].map(f64::from));
        let mut checked = 0;
        for t in &m.triangles {
            assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2], "{rel}: a triangle repeats a vertex");
            let Some(face) = faces.iter().find(|f| t.iter().all(|v| f.contains(v))) else { continue };
            // Newell's normal of the polygon: its plane's orientation and twice its area.
            let newell: glam::DVec3 = (0..face.len()).map(|k| p(face[k]).cross(p(face[(k + 1) % face.len()]))).sum();
            let normal = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            let size = newell.length().sqrt();
            // Each corner lies in the polygon's plane, and the triangle faces the polygon's way
            // (a triangulation that left the plane or folded over would fail one of these).
            for v in t {
                let off = (p(*v) - p(face[0])).dot(newell.normalize());
                assert!(off.abs() < 1e-5 * size, "{rel}: corner {v} is {off} off its polygon's plane");
            }
            assert!(normal.dot(newell) > 0.0, "{rel}: triangle {t:?} faces against its polygon");
            checked += 1;
        }
        assert!(checked >= polygons, "{rel}: only {checked} triangles came from polygons");
    }
}

/// Every face listed backwards, starting from the same corner (so polygons split the same way).
fn reversed(source: &str) -> String {
    let mut out = String::new();
    for line in source.lines() {
        match line.strip_prefix("f ") {
            Some(rest) => {
                let mut c: Vec<&str> = rest.split_whitespace().collect();
                c[1..].reverse();
                out.push_str(&format!("f {}", c.join(" ")));
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

#[test]
fn inward_files_come_out_outward() {
    let dir = tempfile::tempdir().unwrap();
    // The real, open aneurism tube, every face listed backwards (SPEC §1.1a).
    let original = common::load(&common::corpus_file(ANEURISM_OBJ));
    let inward = write(dir.path(), "inward.obj", reversed(&text(ANEURISM_OBJ)));
    let kept = common::load_keep(&inward);
    let fixed = common::load(&inward);
    assert!(
        common::mesh_corners(&fixed) == common::mesh_corners(&original),
        "reversed file fixed to the original's winding"
    );
    assert!(common::mesh_corners(&kept) != common::mesh_corners(&original));
    // The original is outward: VTK's normals in the VTP point the same way as ours.
    let vtp = common::corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp");
    let file = vena_mesh::load_with(
        &vtp,
        &vena_mesh::LoadOptions { normals: vena_mesh::NormalsSource::File, ..Default::default() },
    );
    let file_normals = file.unwrap().mesh.normals.unwrap();
    let ours = original.normals.as_ref().unwrap();
    // A few vertices at the cut ends belong to a single sliver triangle (area ~1e-7), whose normal
    // is all SPEC §2.1 has for them; everywhere else the two agree closely.
    let fans = vena_mesh::VertexFans::build(original.vertex_count(), &original.triangles);
    let mut compared = 0;
    for (v, (f, o)) in file_normals.iter().zip(ours).enumerate() {
        if fans.around(v as u32).len() >= 3 {
            let d = glam::Vec3::from(*f).dot(glam::Vec3::from(*o));
            assert!(d > 0.9, "vertex {v}: ours {o:?}, VTK's {f:?}");
            compared += 1;
        }
    }
    assert!(compared > 3700, "{compared} vertices compared");
    // The fixed file's normals agree with the original's.
    let (a, b) = (original.normals.unwrap(), fixed.normals.unwrap());
    for (n, m) in a.iter().zip(&b) {
        assert!(glam::Vec3::from(*n).dot(glam::Vec3::from(*m)) > 0.999, "{n:?} vs {m:?}");
    }

    // The closed sample, reversed: its volume is positive again.
    let sample = vena_mesh::samples::neck_veins_with_voxel(4.0);
    let path = dir.path().join("sample.obj");
    vena_mesh::save(&sample, &path, vena_mesh::WriteFormat::Obj).unwrap();
    let inward = write(dir.path(), "sample_inward.obj", reversed(&std::fs::read_to_string(&path).unwrap()));
    let v_kept = common::signed_volume(&common::load_keep(&inward));
    let v_fixed = common::signed_volume(&common::load(&inward));
    assert!(v_kept < 0.0 && (v_fixed + v_kept).abs() < 1e-6 * v_fixed, "kept {v_kept}, fixed {v_fixed}");
}

#[test]
fn mixed_up_windings_are_made_consistent() {
    let dir = tempfile::tempdir().unwrap();
    // Every third face backwards: neighbours disagree until the orientation pass fixes them.
    let mixed = rewrite_faces(|idx, _| {
        let mut c: Vec<String> = idx.iter().map(i64::to_string).collect();
        if idx[0] % 3 == 0 {
            c[1..].reverse();
        }
        format!("f {}", c.join(" "))
    });
    let path = write(dir.path(), "mixed.obj", mixed);
    // The default load only turns the surface; confirming it makes the patches consistent.
    let mut loaded = vena_mesh::load_with(&path, &Default::default()).unwrap();
    assert!(loaded.unchecked.is_some() && loaded.topology.is_none());
    loaded.confirm();
    let original = common::load(&common::corpus_file(ANEURISM_OBJ));
    assert!(common::mesh_corners(&loaded.mesh) == common::mesh_corners(&original));
    assert!(loaded.orientation.made_consistent > 100, "{:?}", loaded.orientation);
    assert!(loaded.mesh.warnings.iter().any(|w| w.kind == "made-consistent"));
}

#[test]
fn welded_stl_equals_the_obj() {
    let dir = tempfile::tempdir().unwrap();
    let obj = common::load_keep(&common::corpus_file(ANEURISM_OBJ));
    let stl_path = dir.path().join("aneurism.stl");
    common::write_binary_stl(&obj, &stl_path);
    let stl = common::load_keep(&stl_path);
    assert_eq!(stl.vertex_count(), 3862, "7485 × 3 corners weld back into the 3862 vertices");
    assert_eq!(common::mesh_corners(&stl), common::mesh_corners(&obj));
    // A binary STL whose header starts with "solid" is still binary.
    let mut bytes = std::fs::read(&stl_path).unwrap();
    bytes[..11].copy_from_slice(b"solid vena ");
    let tricky = write(dir.path(), "solid_header.stl", bytes);
    assert_eq!(common::load_keep(&tricky).triangle_count(), 7485);
}

#[test]
fn groups_that_come_back_are_gathered() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng left\nf 1 2 3\ng right\nf 1 2 4\ng\ng left\nf 1 3 4\ng empty\n";
    let m = common::load_keep(&write(dir.path(), "g.obj", obj));
    let groups: Vec<(&str, usize)> = m.groups.iter().map(|g| (g.name.as_str(), g.len())).collect();
    assert_eq!(groups, [("left", 2), ("right", 1)], "empty groups dropped, 'left' gathered");
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 3]]);
}

#[test]
fn large_files_parse_the_same_in_chunks() {
    // The sample written as OBJ is several MB: mapped, parsed in parallel chunks, groups merged.
    let dir = tempfile::tempdir().unwrap();
    let sample: Mesh = vena_mesh::samples::neck_veins();
    let path = dir.path().join("sample.obj");
    vena_mesh::save(&sample, &path, vena_mesh::WriteFormat::Obj).unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() > 4 << 20);
    let back = common::load_keep(&path);
    assert!(back.positions == sample.positions);
    assert!(back.triangles == sample.triangles);
    let names = |m: &Mesh| m.groups.iter().map(|g| (g.name.clone(), g.triangles.clone())).collect::<Vec<_>>();
    assert_eq!(names(&back), names(&sample));
}

/// A file's own normals are kept only while its faces stay as listed: once a load turns or flips
/// them, the normals are computed again (with a warning), however the load orients.
#[test]
fn file_normals_of_faces_that_turn_are_computed_again() {
    use vena_mesh::{LoadOptions, NormalsSource, Orientation};
    let dir = tempfile::tempdir().unwrap();
    let outward = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp"));
    // The faces backwards, the (outward) normals as they were: they no longer match the faces.
    let mut inside_out = outward.clone();
    inside_out.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    let path = dir.path().join("inside_out_with_normals.ply");
    vena_mesh::save(&inside_out, &path, vena_mesh::WriteFormat::PlyBinary).unwrap();
    let load = |orientation| {
        let options = LoadOptions { orientation, normals: NormalsSource::File, ..LoadOptions::default() };
        vena_mesh::load_with(&path, &options).unwrap().mesh
    };
    for orientation in [Orientation::Outward, Orientation::Checked] {
        let mesh = load(orientation);
        assert_eq!(mesh.triangles, outward.triangles, "{orientation:?}");
        assert_eq!(mesh.normals, outward.normals, "{orientation:?}: computed for the turned faces");
        assert!(mesh.warnings.iter().any(|w| w.kind == "normals-recomputed"), "{orientation:?}");
    }
    let kept = load(Orientation::KeepFile);
    assert_eq!(kept.triangles, inside_out.triangles);
    assert!(kept.warnings.iter().all(|w| w.kind != "normals-recomputed"));
    let file_normals = kept.normals.unwrap();
    let computed = outward.normals.unwrap();
    let same =
        file_normals.iter().zip(&computed).filter(|(f, c)| glam::Vec3::from(**f).dot(glam::Vec3::from(**c)) > 0.999);
    assert!(same.count() > 3800, "the file's own normals are kept when the faces are");
}

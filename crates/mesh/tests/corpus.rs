//! Every mesh file under tests/data (the test corpus) opens with the counts it should have, or fails with the
//! error it deserves. The table names each file, so a new file there fails the test until it has
//! an expectation.

mod common;

use std::path::Path;

use vena_mesh::{ErrorKind, MeshStats, Topology};

/// What a file should give.
enum Expect {
    /// vertices, triangles, boundary edges, groups
    Opens { vertices: usize, triangles: usize, boundary: u64, groups: usize },
    /// The error, checked by a predicate on its kind, and the location (line) it names.
    Fails { line: Option<u64>, what: fn(&ErrorKind) -> bool },
}

use Expect::*;

fn table() -> Vec<(&'static str, Expect)> {
    // Boundary-edge counts are derived without Vena's code by tests/fixtures/boundary_edges.py
    // (OBJ: the file's face loops by vertex index, which no triangulation changes; STL: trimesh
    // 4.x after welding by position); its output for every file below matches these numbers.
    vec![
        // Real vascular meshes: counts from SOURCES.md.
        ("vascular/aneurisk_C0015_ica_vampy.vtp", Opens { vertices: 3862, triangles: 7485, boundary: 241, groups: 1 }),
        ("vascular/aneurisk_C0015_ica_vampy.obj", Opens { vertices: 3862, triangles: 7485, boundary: 241, groups: 1 }),
        (
            "vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl",
            Opens { vertices: 753, triangles: 1402, boundary: 106, groups: 1 },
        ),
        // trimesh
        ("quirks/trimesh/negative_indices.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/trimesh/wallhole.obj", Opens { vertices: 92, triangles: 66, boundary: 92, groups: 1 }),
        ("quirks/trimesh/groups.obj", Opens { vertices: 1156, triangles: 2308, boundary: 0, groups: 15 }),
        ("quirks/trimesh/quadknot.obj", Opens { vertices: 1440, triangles: 2880, boundary: 0, groups: 1 }),
        ("quirks/trimesh/rabbit.obj", Opens { vertices: 644, triangles: 1252, boundary: 0, groups: 9 }),
        ("quirks/trimesh/polygonfaces.obj", Opens { vertices: 5, triangles: 3, boundary: 5, groups: 1 }),
        ("quirks/trimesh/face_in_group_name_mid_file.obj", Opens { vertices: 5, triangles: 2, boundary: 6, groups: 2 }),
        (
            "quirks/trimesh/notenoughindices.obj",
            Fails { line: Some(9), what: |k| matches!(k, ErrorKind::FaceTooSmall { corners: 2 }) },
        ),
        ("quirks/trimesh/jacked.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/trimesh/singlevn.obj", Opens { vertices: 4, triangles: 2, boundary: 4, groups: 1 }),
        ("quirks/trimesh/two_objects.obj", Opens { vertices: 12, triangles: 16, boundary: 0, groups: 2 }),
        ("quirks/trimesh/nancolor.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        // assimp
        // 234 repeats of "1 2 3 4": the fan's triangles that repeat a vertex are dropped.
        ("quirks/assimp/box_longline.obj", Opens { vertices: 8, triangles: 478, boundary: 0, groups: 1 }),
        ("quirks/assimp/concave_polygon.obj", Opens { vertices: 64, triangles: 64, boundary: 64, groups: 1 }),
        ("quirks/assimp/box_UTF16BE.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/assimp/box_without_lineending.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/assimp/box_mat_with_spaces.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/assimp/multiple_spaces.obj", Opens { vertices: 4, triangles: 1, boundary: 3, groups: 1 }),
        (
            "quirks/assimp/number_formats.obj",
            Fails { line: Some(11), what: |k| matches!(k, ErrorKind::BadNumber { token } if token == "3.1+e2") },
        ),
        ("quirks/assimp/cube_usemtl.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 3 }),
        ("quirks/assimp/cube_mtllib_after_g.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/assimp/cube_with_vertexcolors.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/assimp/testmixed.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/assimp/point_cloud.obj", Fails { line: None, what: |k| matches!(k, ErrorKind::NoTriangles(_)) }),
        ("quirks/assimp/regr01.obj", Opens { vertices: 2108, triangles: 2710, boundary: 1176, groups: 55 }),
        // draco
        ("quirks/draco/one_face_123.obj", Opens { vertices: 3, triangles: 1, boundary: 3, groups: 1 }),
        ("quirks/draco/one_face_312.obj", Opens { vertices: 3, triangles: 1, boundary: 3, groups: 1 }),
        ("quirks/draco/one_face_321.obj", Opens { vertices: 3, triangles: 1, boundary: 3, groups: 1 }),
        ("quirks/draco/cube_att_partial.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/draco/cube_quads.obj", Opens { vertices: 8, triangles: 12, boundary: 0, groups: 1 }),
        ("quirks/draco/octagon.obj", Opens { vertices: 8, triangles: 6, boundary: 8, groups: 1 }),
        ("quirks/draco/deg_faces.obj", Opens { vertices: 6, triangles: 3, boundary: 5, groups: 1 }),
        ("quirks/draco/non_manifold_wrap.obj", Opens { vertices: 10, triangles: 12, boundary: 8, groups: 1 }),
        ("quirks/draco/inf_nan.obj", Fails { line: None, what: |k| matches!(k, ErrorKind::NoTriangles(_)) }),
        ("quirks/draco/eof_test.obj", Opens { vertices: 3, triangles: 1, boundary: 3, groups: 1 }),
    ]
}

fn mesh_files(dir: &Path, out: &mut Vec<String>, root: &Path) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            mesh_files(&p, out, root);
        } else if vena_mesh::Format::from_extension(&p).is_some() {
            out.push(p.strip_prefix(root).unwrap().to_string_lossy().into_owned());
        }
    }
}

#[test]
fn every_corpus_file_has_an_expectation() {
    let root = common::corpus();
    let mut files = Vec::new();
    mesh_files(&root, &mut files, &root);
    let table = table();
    let named: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
    let missing: Vec<&String> = files.iter().filter(|f| !named.contains(&f.as_str())).collect();
    assert!(missing.is_empty(), "corpus files with no expectation: {missing:?}");
    assert!(files.len() >= 38, "found only {} mesh files under {}", files.len(), root.display());
}

#[test]
fn every_corpus_file_opens_or_fails_as_it_deserves() {
    let mut failures = Vec::new();
    for (name, expect) in table() {
        let path = common::corpus_file(name);
        let result = vena_mesh::load(&path);
        match (expect, result) {
            (Opens { vertices, triangles, boundary, groups }, Ok(mesh)) => {
                if let Err(e) = mesh.validate() {
                    failures.push(format!("{name}: invalid mesh: {e}"));
                    continue;
                }
                let topo = Topology::build(mesh.positions.len(), &mesh.triangles);
                let stats = MeshStats::compute(&mesh, &topo);
                let got = (mesh.vertex_count(), mesh.triangle_count(), stats.edges.boundary, mesh.groups.len());
                if got != (vertices, triangles, boundary, groups) {
                    failures.push(format!(
                        "{name}: got (vertices, triangles, boundary edges, groups) = {got:?}, expected {:?}",
                        (vertices, triangles, boundary, groups)
                    ));
                }
                let normals = mesh.normals.as_ref().expect("normals computed on load");
                if normals.iter().any(|n| n.iter().any(|c| !c.is_finite())) {
                    failures.push(format!("{name}: a normal is not finite"));
                }
            }
            (Opens { .. }, Err(e)) => failures.push(format!("{name}: expected to open, failed: {e}")),
            (Fails { line, what }, Err(e)) => {
                if !what(&e.kind) {
                    failures.push(format!("{name}: failed with the wrong error: {e}"));
                }
                let expected = line.map_or(vena_mesh::Location::None, vena_mesh::Location::Line);
                if e.location != expected {
                    failures.push(format!("{name}: error at {:?}, expected {expected:?}: {e}", e.location));
                }
                let text = e.to_string();
                if !text.contains(Path::new(name).file_name().unwrap().to_str().unwrap()) || text.contains('\n') {
                    failures.push(format!("{name}: the error must be one line naming the file: {text:?}"));
                }
            }
            (Fails { .. }, Ok(m)) => {
                failures.push(format!("{name}: expected an error, opened {} triangles", m.triangle_count()))
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn real_vessel_files_agree_with_each_other() {
    let obj = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.obj"));
    let vtp = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp"));
    assert_eq!(common::mesh_corners(&obj), common::mesh_corners(&vtp), "the OBJ is a conversion of the VTP");
}

#[test]
fn warnings_name_what_was_skipped() {
    let mixed = common::load(&common::corpus_file("quirks/assimp/testmixed.obj"));
    let kinds: Vec<&str> = mixed.warnings.iter().map(|w| w.kind).collect();
    assert!(kinds.contains(&"line-element") && kinds.contains(&"point-element"), "{kinds:?}");
    let lines = mixed.warnings.iter().find(|w| w.kind == "line-element").unwrap();
    assert_eq!((lines.location, lines.count), (vena_mesh::Location::Line(15), 6));

    let group_name = common::load(&common::corpus_file("quirks/trimesh/face_in_group_name_mid_file.obj"));
    assert_eq!(group_name.groups[1].name, "An f Three Other Things");
    assert!(group_name.warnings.iter().any(|w| w.kind == "normal-index"));

    let nan = common::load(&common::corpus_file("quirks/trimesh/nancolor.obj"));
    let colours = nan.colours.as_ref().expect("vertex colours kept");
    assert!(colours.iter().flatten().all(|c| c.is_finite() && (0.0..=1.0).contains(c)));
    assert_eq!(colours[6], [1.0, 1.0, 1.0], "the nan colour becomes white");
    assert!((colours[0][0] - 0.5365).abs() < 1e-6);

    let missing = common::load(&common::corpus_file("quirks/trimesh/jacked.obj"));
    assert!(missing.warnings.iter().any(|w| w.kind == "missing-mtl" && w.message.contains("nonexistent.mtl")));
}

#[test]
fn materials_colour_their_groups() {
    let m = common::load(&common::corpus_file("quirks/assimp/regr01.obj"));
    let base = m.groups.iter().find(|g| g.name == "Base").expect("group Base");
    assert_eq!(base.material.as_deref(), Some("Base"));
    assert_eq!(base.colour, Some([0.2, 0.2, 0.2]));
    let cube = common::load(&common::corpus_file("quirks/assimp/cube_usemtl.obj"));
    let names: Vec<&str> = cube.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["cube (mtl3)", "cube (mtl)", "cube (mtl2)"]);
    let sizes: Vec<usize> = cube.groups.iter().map(|g| g.len()).collect();
    assert_eq!(sizes, [2, 6, 4], "usemtl mtl comes back later in the file: its faces are gathered");
}

/// The viewer shows a file as loading turned it and checks it afterwards; `vena render` too, and
/// a file kept as wound can be oriented later: each must end exactly where checking while loading
/// does, on every file and on a vessel turned inside out (which the turn alone must get right).
#[test]
fn orienting_after_loading_ends_where_loading_oriented() {
    use vena_mesh::orient::{Orientation, closed_outward, orient_loaded_with};
    use vena_mesh::{LoadOptions, load_with};
    let dir = std::env::temp_dir().join(format!("vena-orient-later-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut inside_out = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp"));
    inside_out.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    let turned = dir.join("aneurysm_inside_out.stl");
    common::write_binary_stl(&inside_out, &turned);

    let mut paths: Vec<_> = table()
        .into_iter()
        .filter(|(_, e)| matches!(e, Opens { .. }))
        .map(|(name, _)| common::corpus_file(name))
        .collect();
    paths.push(turned.clone());
    let (mut failures, mut changed) = (Vec::new(), 0);
    for path in &paths {
        let name = path.display();
        let checked =
            load_with(path, &LoadOptions { orientation: Orientation::Checked, ..LoadOptions::default() }).unwrap();
        let expected = checked.topology.as_ref().unwrap();
        // Kept for good, or turned by the default load: oriented afterwards from a copy.
        for orientation in [Orientation::KeepFile, Orientation::Outward] {
            let kept = load_with(path, &LoadOptions { orientation, ..LoadOptions::default() }).unwrap();
            assert!(kept.topology.is_none(), "{name}: {orientation:?} builds no topology");
            assert_eq!(kept.unchecked.is_some(), orientation == Orientation::Outward, "{name}: {orientation:?}");
            if path == &turned && orientation == Orientation::Outward {
                assert!(kept.unchecked.unwrap().turned, "the inside-out vessel is turned by loading");
                assert_eq!(kept.mesh.triangles, checked.mesh.triangles, "the turn alone orients the inside-out vessel");
                assert_eq!(kept.mesh.normals, checked.mesh.normals, "the turned normals are the computed ones");
            }
            let mut topology = Topology::build(kept.mesh.positions.len(), &kept.mesh.triangles);
            let (report, oriented) = orient_loaded_with(&kept.mesh, &mut topology, kept.unchecked.as_ref());
            if orientation == Orientation::KeepFile {
                changed += usize::from(oriented.is_some());
            }
            let mesh = oriented.as_ref().unwrap_or(&kept.mesh);
            let same = report == checked.orientation
                && mesh.triangles == checked.mesh.triangles
                && mesh.normals == checked.mesh.normals
                && mesh.warnings == checked.mesh.warnings
                && topology.opposite == expected.opposite
                && closed_outward(&report, &topology) == checked.closed_outward();
            if !same {
                let o = checked.orientation;
                failures.push(format!("{name}, {orientation:?}: oriented afterwards {report:?}, while loading {o:?}"));
            }
        }
        // The default load, confirmed in place.
        let mut confirmed = load_with(path, &LoadOptions::default()).unwrap();
        confirmed.confirm();
        let same = confirmed.orientation == checked.orientation
            && confirmed.mesh.triangles == checked.mesh.triangles
            && confirmed.mesh.normals == checked.mesh.normals
            && confirmed.mesh.warnings == checked.mesh.warnings
            && confirmed.topology.as_ref().map(|t| &t.opposite) == Some(&expected.opposite)
            && confirmed.closed_outward() == checked.closed_outward()
            && confirmed.unchecked.is_none();
        if !same {
            let (c, o) = (confirmed.orientation, checked.orientation);
            failures.push(format!("{name}, confirmed: {c:?}, while loading {o:?}"));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(changed >= 2, "only {changed} files needed flips: the inside-out vessel and the corpus's own must");
}

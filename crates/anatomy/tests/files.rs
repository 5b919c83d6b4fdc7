//! The files the tree is written as: VTK XML PolyData that parses as XML, with the arrays VMTK
//! names, decodable base64 of the declared sizes, and a split surface our own reader reads back.

mod shapes;

use base64::Engine;
use quick_xml::Reader;
use quick_xml::events::Event;
use vena_anatomy::{Options, centrelines};

/// A DataArray's Name, type, components and decoded byte count.
type Array = (String, String, usize, usize);

/// Every DataArray and the Piece's counts of points, lines and polygons.
fn arrays(xml: &str) -> (Vec<Array>, [usize; 3]) {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
    let mut counts = [0; 3];
    let mut current: Option<(String, String, usize)> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let attr =
                    |name: &str| e.attributes().flatten().find(|a| a.key.as_ref() == name).map(|a| a.value.to_string());
                match e.name().as_ref() {
                    "Piece" => {
                        counts = ["NumberOfPoints", "NumberOfLines", "NumberOfPolys"]
                            .map(|k| attr(k).unwrap().parse().unwrap());
                    }
                    "DataArray" => {
                        assert_eq!(attr("format").as_deref(), Some("binary"));
                        current = Some((
                            attr("Name").unwrap(),
                            attr("type").unwrap(),
                            attr("NumberOfComponents").unwrap().parse().unwrap(),
                        ));
                    }
                    _ => {}
                }
            }
            Event::Text(t) => {
                if let Some((name, ty, comps)) = current.take() {
                    let bytes = base64::engine::general_purpose::STANDARD.decode(t.as_ref()).unwrap();
                    let declared = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
                    assert_eq!(declared, bytes.len() - 8, "{name}: header says {declared} bytes");
                    out.push((name, ty, comps, declared));
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (out, counts)
}

#[test]
fn centreline_vtp_has_vmtk_arrays() {
    let y = shapes::y_bifurcation(2.0, 1.5, 1.2, 30.0, 12.0, 0.2);
    let c = centrelines(&y.mesh, &Options::default()).unwrap();
    let data = vena_anatomy::centreline_polydata(&c);
    let mut buf = Vec::new();
    vena_mesh::io::vtp_write::write_polydata(&data, &mut buf).unwrap();
    let xml = String::from_utf8(buf).unwrap();
    assert!(xml.starts_with("<?xml"));
    assert!(xml.contains(r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#));
    let (arrays, [points, lines, polys]) = arrays(&xml);
    let n: usize = c.branches.iter().map(|b| b.points.len()).sum();
    assert_eq!((points, lines, polys), (n, 3, 0));
    let find = |name: &str, nth: usize| arrays.iter().filter(|a| a.0 == name).nth(nth).cloned().unwrap();
    for name in ["MaximumInscribedSphereRadius", "EquivalentRadius", "Abscissas"] {
        assert_eq!(find(name, 0), (name.to_owned(), "Float32".to_owned(), 1, 4 * n));
    }
    assert_eq!(find("BranchId", 0), ("BranchId".to_owned(), "Int32".to_owned(), 1, 4 * n));
    assert_eq!(find("BranchId", 1), ("BranchId".to_owned(), "Int32".to_owned(), 1, 4 * 3), "cell data");
    assert_eq!(find("Points", 0).3, 12 * n);
    assert_eq!(find("connectivity", 0).3, 8 * n);
    assert_eq!(find("offsets", 0).3, 8 * 3);
}

#[test]
fn split_surface_reads_back() {
    let y = shapes::y_bifurcation(2.0, 1.5, 1.2, 30.0, 12.0, 0.2);
    let c = centrelines(&y.mesh, &Options::default()).unwrap();
    let labels = c.triangle_branches(&y.mesh);
    assert_eq!(labels.len(), y.mesh.triangle_count());
    // Every branch owns a good share of the wall.
    for b in 0..3 {
        let share = labels.iter().filter(|&&l| l == b).count() as f32 / labels.len() as f32;
        assert!(share > 0.15, "branch {b} has {share} of the triangles");
    }
    let dir = tempfile::tempdir().unwrap();
    let vtp = dir.path().join("split.vtp");
    let mut w = std::fs::File::create(&vtp).unwrap();
    vena_mesh::io::vtp_write::write_polydata(&vena_anatomy::surface_polydata(&y.mesh, &labels), &mut w).unwrap();
    drop(w);
    let back = vena_mesh::load(&vtp).unwrap();
    assert_eq!(back.triangle_count(), y.mesh.triangle_count());
    assert_eq!(back.vertex_count(), y.mesh.vertex_count());
    let obj = dir.path().join("split.obj");
    let grouped = vena_anatomy::branch_groups(&y.mesh, &labels);
    vena_mesh::save(&grouped, &obj, vena_mesh::WriteFormat::Obj).unwrap();
    let back = vena_mesh::load(&obj).unwrap();
    let names: Vec<&str> = back.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["branch 0", "branch 1", "branch 2"]);
}

#[test]
fn cancelled_and_empty() {
    let y = shapes::y_bifurcation(2.0, 1.5, 1.2, 30.0, 12.0, 0.3);
    let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let options = Options { cancel: cancel.into(), ..Options::default() };
    assert_eq!(centrelines(&y.mesh, &options).unwrap_err(), vena_anatomy::AnatomyError::Cancelled);
    let empty = vena_mesh::Mesh::default();
    assert_eq!(centrelines(&empty, &Options::default()).unwrap_err(), vena_anatomy::AnatomyError::Empty);
    // A closed sphere has one tip at most: too few ends, said plainly.
    let sphere = vena_mesh::samples::icosphere(4);
    let e = centrelines(&sphere, &Options::default()).unwrap_err();
    assert!(matches!(e, vena_anatomy::AnatomyError::TooFewEnds { .. }), "{e}");
}

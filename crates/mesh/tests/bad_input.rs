//! Bad input never panics, hangs or allocates without bound: it is an error naming the place, or a
//! warning. Deterministic mutations of real files stand in for the fuzzers in every test run.

mod common;

use std::path::{Path, PathBuf};

use vena_mesh::{ErrorKind, Location};

fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn error(path: &Path) -> vena_mesh::LoadError {
    match vena_mesh::load(path) {
        Ok(m) => panic!("{}: expected an error, got {} triangles", path.display(), m.triangle_count()),
        Err(e) => {
            assert!(!e.to_string().contains('\n'), "one line: {e}");
            e
        }
    }
}

#[test]
fn empty_files_and_directories() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["obj", "stl", "ply", "vtk", "vtp"] {
        let e = error(&write(dir.path(), &format!("empty.{ext}"), b""));
        assert!(matches!(e.kind, ErrorKind::Empty), "{ext}: {e}");
        assert!(e.to_string().contains(&format!("empty.{ext}")));
    }
    let folder = dir.path().join("folder.obj");
    std::fs::create_dir(&folder).unwrap();
    assert!(matches!(error(&folder).kind, ErrorKind::IsDirectory));
    let missing = error(&dir.path().join("missing.obj"));
    assert!(matches!(missing.kind, ErrorKind::Io(_)), "{missing}");
    let unknown = error(&write(dir.path(), "notes.txt", b"\x00\x01\x02 not a mesh"));
    assert!(matches!(unknown.kind, ErrorKind::UnknownFormat { .. }), "{unknown}");
    // The message names every format Vena opens, the volumes too, and what to do with Analyze.
    assert!(unknown.to_string().contains(".obj") && unknown.to_string().contains(".nii.gz"), "{unknown}");
    let analyze = error(&write(dir.path(), "head.hdr", b"\x00\x01\x02 not a mesh"));
    assert!(analyze.to_string().contains("an Analyze .hdr/.img pair: save it as NIfTI"), "{analyze}");
}

#[test]
fn obj_index_errors_name_their_line() {
    let dir = tempfile::tempdir().unwrap();
    type Case = (&'static str, u64, fn(&ErrorKind) -> bool);
    let cases: &[Case] = &[
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", 4, |k| {
            matches!(k, ErrorKind::IndexOutOfRange { index: 9, count: 3, .. })
        }),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n", 5, |k| matches!(k, ErrorKind::ZeroIndex { what: "vertex" })),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", 4, |k| matches!(k, ErrorKind::IndexOutOfRange { index: -4, .. })),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n",
            4,
            |k| matches!(k, ErrorKind::Syntax(m) if m.contains("too large")),
        ),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x3\n", 4, |k| matches!(k, ErrorKind::BadNumber { token } if token == "x3")),
        ("v 0 0\n", 1, |k| matches!(k, ErrorKind::Syntax(m) if m.contains("3 coordinates"))),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", 4, |k| matches!(k, ErrorKind::BadNumber { .. })),
    ];
    for (i, (text, line, ok)) in cases.iter().enumerate() {
        let path = write(dir.path(), &format!("case{i}.obj"), text);
        let e = error(&path);
        assert!(ok(&e.kind), "case {i}: {e}");
        assert_eq!(e.location, Location::Line(*line), "case {i}: {e}");
    }
    // A coordinate past f32's range is infinite: the vertex is dropped with a warning, and a file
    // with nothing else has nothing to show (an error for the whole file, not for a line).
    let e = error(&write(dir.path(), "huge.obj", "v 1e999999 0 0\n"));
    assert!(matches!(&e.kind, ErrorKind::NoTriangles(why) if why.contains("0 vertices")), "{e}");
    assert_eq!(e.location, Location::None, "{e}");
}

#[test]
fn non_finite_coordinates_drop_their_faces() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 5\n";
    let m = common::load(&write(dir.path(), "nan.obj", obj));
    assert_eq!((m.vertex_count(), m.triangle_count()), (4, 2), "the NaN vertex and its face are gone");
    let w = m.warnings.iter().find(|w| w.kind == "non-finite-vertex").expect("warned");
    assert_eq!(w.location, Location::Line(4));
    assert!(m.bounds().max.is_finite());
}

#[test]
fn absurd_header_counts_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    // Binary STL claiming 2^32 - 1 triangles in a 184-byte file.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&u32::MAX.to_le_bytes());
    stl.extend_from_slice(&[0u8; 100]);
    let e = error(&write(dir.path(), "huge.stl", &stl));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { claimed: 4294967295, room: 2, .. }), "{e}");
    // One triangle short: truncated, at the byte where the missing record starts.
    let mut short = vec![0u8; 80];
    short.extend_from_slice(&3u32.to_le_bytes());
    short.extend_from_slice(&[0u8; 100]);
    let e = error(&write(dir.path(), "short.stl", &short));
    assert!(matches!(e.kind, ErrorKind::Truncated(_)), "{e}");
    assert_eq!(e.location, Location::Byte(184));
    // PLY claiming 10^12 vertices.
    let ply = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    let e = error(&write(dir.path(), "huge.ply", ply));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { claimed: 1_000_000_000_000, what: "vertices", .. }), "{e}");
    let ply_ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n200000000 0 1 2\n";
    let e = error(&write(dir.path(), "list.ply", ply_ascii));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { .. } | ErrorKind::Truncated(_)), "{e}");
    // VTK claiming 10^15 points.
    let vtk = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 1000000000000000 float\n0 0 0\n";
    let e = error(&write(dir.path(), "huge.vtk", vtk));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { .. }), "{e}");
    // VTP with a compressed array claiming 10^9 blocks.
    let mut header = Vec::new();
    for w in [1_000_000_000u32, 65536, 0, 10] {
        header.extend_from_slice(&w.to_le_bytes());
    }
    let vtp = "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" compressor=\"vtkZLibDataCompressor\"><PolyData><Piece NumberOfPoints=\"1\"><Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/></Points></Piece></PolyData><AppendedData encoding=\"raw\">_".to_string();
    let mut bytes = vtp.into_bytes();
    bytes.extend_from_slice(&header);
    let e = error(&write(dir.path(), "huge.vtp", bytes));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { .. }), "{e}");
}

#[test]
fn index_errors_in_other_formats() {
    let dir = tempfile::tempdir().unwrap();
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
    let e = error(&write(dir.path(), "index.ply", ply));
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: 7, count: 3, .. }), "{e}");
    assert_eq!(e.location, Location::Line(13));
    let vtk = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 5\n";
    let e = error(&write(dir.path(), "index.vtk", vtk));
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: 5, count: 3, .. }), "{e}");
    let grid = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n";
    assert!(matches!(error(&write(dir.path(), "grid.vtk", grid)).kind, ErrorKind::Unsupported(_)));
    let stl = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n";
    let e = error(&write(dir.path(), "two.stl", stl));
    assert!(matches!(e.kind, ErrorKind::FaceTooSmall { corners: 2 }), "{e}");
    assert_eq!(e.location, Location::Line(2));
}

/// A tiny deterministic generator (xorshift) for the mutation tests.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

fn seeds() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = [
        "sphere_ascii.vtk",
        "sphere_51_binary.vtk",
        "sphere_binary.vtp",
        "sphere_binary_zlib.vtp",
        "sphere_appended_raw.vtp",
        "sphere_appended_base64.vtp",
        "sphere_ascii.ply",
        "sphere_binary_be.ply",
        "sphere_binary.stl",
        "mixed_cells.vtk",
    ]
    .iter()
    .map(|n| common::fixture(n))
    .collect();
    for rel in [
        "quirks/trimesh/wallhole.obj",
        "quirks/trimesh/negative_indices.obj",
        "quirks/assimp/concave_polygon.obj",
        "quirks/assimp/box_UTF16BE.obj",
        "vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl",
    ] {
        v.push(common::corpus_file(rel));
    }
    v
}

#[test]
fn truncated_files_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    for seed in seeds() {
        let bytes = std::fs::read(&seed).unwrap();
        let ext = seed.extension().unwrap().to_str().unwrap().to_owned();
        for k in 1..24 {
            let cut = bytes.len() * k / 24;
            let path = write(dir.path(), &format!("cut.{ext}"), &bytes[..cut]);
            if let Ok(m) = vena_mesh::load(&path) {
                m.validate().unwrap_or_else(|e| panic!("{} cut at {cut}: {e}", seed.display()));
            }
        }
    }
}

#[test]
fn mutated_files_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let interesting: &[&[u8]] =
        &[b"-", b"0", b"9999999999", b"/", b"\n", b"\\\n", b"nan", b" ", b"\xff\xff\xff\xff", b"\0"];
    for seed in seeds() {
        let original = std::fs::read(&seed).unwrap();
        let ext = seed.extension().unwrap().to_str().unwrap().to_owned();
        for _ in 0..60 {
            let mut bytes = original.clone();
            for _ in 0..1 + rng.next() % 4 {
                let at = (rng.next() % bytes.len() as u64) as usize;
                match rng.next() % 3 {
                    0 => bytes[at] = rng.next() as u8,
                    1 => {
                        let s = interesting[(rng.next() % interesting.len() as u64) as usize];
                        bytes.splice(at..at, s.iter().copied());
                    }
                    _ => {
                        let end = (at + (rng.next() % 64) as usize).min(bytes.len());
                        bytes.drain(at..end);
                    }
                }
                if bytes.is_empty() {
                    bytes.push(b'x');
                }
            }
            let path = write(dir.path(), &format!("mutant.{ext}"), &bytes);
            if let Ok(m) = vena_mesh::load(&path) {
                m.validate().unwrap_or_else(|e| panic!("{} mutant: {e}", seed.display()));
            }
        }
    }
}

#[test]
fn garbage_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(42);
    for ext in ["obj", "stl", "ply", "vtk", "vtp"] {
        for n in [1usize, 7, 83, 84, 134, 4096, 100_000] {
            let bytes: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            let path = write(dir.path(), &format!("garbage.{ext}"), &bytes);
            if let Ok(m) = vena_mesh::load(&path) {
                // Random bytes can form a valid binary STL (any 84 + 50n bytes are one).
                assert_eq!(ext, "stl", "{n} random bytes opened as .{ext}");
                m.validate().unwrap();
            }
        }
    }
}

#[test]
fn fuzzer_findings_stay_fixed() {
    let dir = tempfile::tempdir().unwrap();
    // An index of 30 digits once overflowed the fast face parser (found by cargo fuzz, obj target).
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 123456789012345678901234567890\n";
    let e = error(&write(dir.path(), "digits.obj", obj));
    assert!(matches!(e.kind, ErrorKind::Syntax(ref m) if m.contains("too large")), "{e}");
}

#[test]
fn compressed_vtp_cannot_claim_more_than_it_holds() {
    // Block sizes that add up to far more than the file (cargo fuzz, vtp target, found a header
    // that made the reader reserve 4 TiB).
    let dir = tempfile::tempdir().unwrap();
    let mut header = Vec::new();
    for w in [1u64, 1 << 40, 1 << 40, 1 << 36] {
        header.extend_from_slice(&w.to_le_bytes());
    }
    let xml = "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"><PolyData><Piece NumberOfPoints=\"1\"><Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/></Points></Piece></PolyData><AppendedData encoding=\"raw\">_";
    let mut bytes = xml.as_bytes().to_vec();
    bytes.extend_from_slice(&header);
    bytes.extend_from_slice(&[0x78, 0x9c, 0x03, 0x00]);
    let e = error(&write(dir.path(), "claims.vtp", bytes));
    assert!(matches!(e.kind, ErrorKind::Truncated(_) | ErrorKind::ImpossibleCount { .. }), "{e}");
    // No blocks at all but a huge block size: nothing to decompress, so nothing to reserve.
    let mut header = Vec::new();
    for w in [0u64, 1 << 42, 0] {
        header.extend_from_slice(&w.to_le_bytes());
    }
    let mut bytes = xml.as_bytes().to_vec();
    bytes.extend_from_slice(&header);
    let e = error(&write(dir.path(), "zero_blocks.vtp", bytes));
    assert!(matches!(e.kind, ErrorKind::Syntax(_)), "{e}");
}

#[test]
fn vtk_cell_counts_are_checked_against_the_section_size() {
    // cargo fuzz (vtk target) found a POLYGONS line whose cell count made the reader reserve 98 PB.
    let dir = tempfile::tempdir().unwrap();
    let vtk = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 97656250000000000 4\n3 0 1 2\n";
    let e = error(&write(dir.path(), "cells.vtk", vtk));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { what: "cells", .. }), "{e}");
}

#[test]
fn polygons_that_revisit_their_corners_are_fanned() {
    // cargo fuzz (obj target) found that a 1,600-corner face cycling over 8 vertices kept the ear
    // clipper busy for seconds; such faces are not simple polygons and are split as a fan.
    let dir = tempfile::tempdir().unwrap();
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf");
    for k in 0..1600 {
        obj.push_str(&format!(" {}", [1, 3, 2, 4, 6, 5, 8, 7][k % 8]));
    }
    obj.push('\n');
    let m = common::load(&write(dir.path(), "revisits.obj", obj));
    assert!(m.warnings.iter().any(|w| w.kind == "degenerate-polygon"), "{:?}", m.warnings);
    assert!(m.triangle_count() > 0);
}

#[test]
fn non_finite_vertex_colours_become_white_with_a_warning_in_every_reader() {
    let dir = tempfile::tempdir().unwrap();
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
               property float red\nproperty float green\nproperty float blue\nelement face 1\n\
               property list uchar int vertex_indices\nend_header\n\
               0 0 0 nan 0.5 0.5\n1 0 0 0.25 inf 0.5\n0 1 0 0.1 0.2 0.3\n3 0 1 2\n";
    let vtk = "# vtk DataFile Version 3.0\ncolours\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n\
               POLYGONS 1 4\n3 0 1 2\nPOINT_DATA 3\nCOLOR_SCALARS rgb 3\nnan 0.5 0.5\n0.25 inf 0.5\n0.1 0.2 0.3\n";
    for (name, text) in [("nan.ply", ply), ("nan.vtk", vtk)] {
        let m = common::load(&write(dir.path(), name, text));
        assert_eq!(m.validate(), Ok(()), "{name}");
        let colours = m.colours.as_ref().unwrap_or_else(|| panic!("{name}: colours kept"));
        assert_eq!(colours[0], [1.0, 0.5, 0.5], "{name}: the NaN component becomes white");
        assert_eq!(colours[1], [0.25, 1.0, 0.5], "{name}: so does the infinite one");
        assert!((colours[2][2] - 0.3).abs() < 1e-6, "{name}: the others are kept");
        let w = m.warnings.iter().find(|w| w.kind == "non-finite-color").unwrap_or_else(|| panic!("{name}: warned"));
        assert_eq!(w.count, 2, "{name}");
    }
    // And the check that every reader's output passes says so when it does not.
    let mut bad = common::load(&write(dir.path(), "ok.ply", ply));
    bad.colours.as_mut().unwrap()[2][0] = f32::NAN;
    assert!(bad.validate().unwrap_err().contains("colour"), "validate() checks colours");
}

/// A binary PLY of a unit square's 4 corners and the given faces (`uchar` counts, `int` indices).
fn binary_ply(faces: &[&[i32]]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        faces.len()
    )
    .into_bytes();
    for p in [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]] {
        p.iter().for_each(|c| b.extend_from_slice(&c.to_le_bytes()));
    }
    for f in faces {
        b.push(f.len() as u8);
        f.iter().for_each(|i| b.extend_from_slice(&i.to_le_bytes()));
    }
    b
}

#[test]
fn binary_ply_faces_read_in_parallel_or_one_by_one_agree() {
    let dir = tempfile::tempdir().unwrap();
    // All triangles: the parallel reader.
    let m = vena_mesh::load(write(dir.path(), "tris.ply", binary_ply(&[&[0, 1, 2], &[0, 2, 3]]))).unwrap();
    let keep = |p: &Path| common::load_keep(p).triangles;
    assert_eq!(keep(&dir.path().join("tris.ply")), vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.triangle_count(), 2);
    // A quad among them: the face-by-face reader, the same square.
    let mixed = write(dir.path(), "mixed.ply", binary_ply(&[&[0, 1, 2, 3]]));
    assert_eq!(keep(&mixed).len(), 2);
    // Errors name the face's byte whichever reader saw them first. The faces start after the
    // header and the 48 bytes of vertices; each triangle takes 13 bytes.
    let header = binary_ply(&[]).len() - 48 + "element face 0".len() - "element face 2".len();
    let start = (header + 48) as u64;
    let e = error(&write(dir.path(), "far.ply", binary_ply(&[&[0, 1, 2], &[0, 2, 7]])));
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: 7, count: 4, .. }), "{e}");
    assert_eq!(e.location, Location::Byte(start + 13));
    let e = error(&write(dir.path(), "negative.ply", binary_ply(&[&[0, 1, 2], &[0, -2, 3]])));
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: -2, .. }), "{e}");
    let mut cut = binary_ply(&[&[0, 1, 2], &[0, 2, 3]]);
    cut.truncate(cut.len() - 5);
    let e = error(&write(dir.path(), "cut.ply", cut));
    assert!(matches!(e.kind, ErrorKind::ImpossibleCount { claimed: 3, room: 1, .. }), "{e:?}");
    assert_eq!(e.location, Location::Byte(start + 13));
}

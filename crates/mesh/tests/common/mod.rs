//! Helpers shared by the vena-mesh integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use vena_mesh::topology::{BOUNDARY, NON_MANIFOLD};
use vena_mesh::{LoadOptions, Mesh, Orientation, Topology};

/// The adjacency as its definition says, through a map from each edge to its half-edges: the
/// oracle for the library's bucketed build.
pub fn naive_topology(triangles: &[[u32; 3]]) -> Topology {
    let mut by_edge: std::collections::HashMap<(u32, u32), Vec<usize>> = std::collections::HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(3 * t + i);
        }
    }
    let start = |h: usize| triangles[h / 3][h % 3];
    let mut opposite = vec![BOUNDARY; 3 * triangles.len()];
    let mut inconsistent_edges = 0;
    for halves in by_edge.values() {
        match halves[..] {
            [_] => {}
            [h, k] => {
                opposite[h] = k as u32;
                opposite[k] = h as u32;
                inconsistent_edges += u64::from(start(h) == start(k));
            }
            _ => halves.iter().for_each(|&h| opposite[h] = NON_MANIFOLD),
        }
    }
    Topology { opposite, inconsistent_edges }
}

/// The test corpus, `tests/data` at the repository root.
pub fn corpus() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    assert!(p.is_dir(), "the test corpus must be at {} (tests/data in the repository)", p.display());
    p
}

pub fn corpus_file(rel: &str) -> PathBuf {
    let p = corpus().join(rel);
    assert!(p.is_file(), "missing test corpus file {}", p.display());
    p
}

pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

pub fn load(path: &Path) -> Mesh {
    match vena_mesh::load(path) {
        Ok(m) => {
            m.validate().unwrap_or_else(|e| panic!("{}: invalid mesh: {e}", path.display()));
            m
        }
        Err(e) => panic!("{e}"),
    }
}

pub fn load_keep(path: &Path) -> Mesh {
    let opts = LoadOptions { orientation: Orientation::KeepFile, ..LoadOptions::default() };
    let m = vena_mesh::load_with(path, &opts).unwrap_or_else(|e| panic!("{e}")).mesh;
    m.validate().unwrap();
    m
}

/// Each triangle as its three corner positions (bit patterns), rotated so the smallest corner is
/// first (same winding), and the list sorted: equal for meshes with the same faces in any order.
pub fn corner_triangles(positions: &[[f32; 3]], triangles: impl Iterator<Item = [u32; 3]>) -> Vec<[[u32; 3]; 3]> {
    let mut out: Vec<[[u32; 3]; 3]> = triangles
        .map(|t| {
            let c = t.map(|i| positions[i as usize].map(|x| if x == 0.0 { 0 } else { x.to_bits() }));
            let k = (0..3).min_by_key(|&k| c[k]).unwrap();
            [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
        })
        .collect();
    out.sort();
    out
}

pub fn mesh_corners(m: &Mesh) -> Vec<[[u32; 3]; 3]> {
    corner_triangles(&m.positions, m.triangles.iter().copied())
}

/// Signed volume of a mesh's triangles, relative to the centre of its box (the capped volume for
/// closed meshes; the cone volume from the centre for open ones).
pub fn signed_volume(m: &Mesh) -> f64 {
    let c = m.bounds().center().as_dvec3();
    m.triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| glam::DVec3::from(m.positions[i as usize].map(f64::from)) - c);
            p[0].dot(p[1].cross(p[2])) / 6.0
        })
        .sum()
}

/// A binary STL of the mesh's triangles, every corner written anew (as STL does), by hand so
/// that the reader is not tested against its own writer.
pub fn write_binary_stl(m: &Mesh, path: &Path) {
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(m.triangles.len() as u32).to_le_bytes());
    for t in &m.triangles {
        bytes.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for x in m.positions[i as usize] {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0, 0]);
    }
    std::fs::write(path, bytes).unwrap();
}

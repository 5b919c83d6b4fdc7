//! Differential test: every OBJ under tests/data that `tobj` also loads gives the same triangles,
//! corner by corner, as Vena (file winding kept). Where Vena deliberately differs it is said below.

mod common;

use std::path::{Path, PathBuf};

fn objs(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            objs(&p, out);
        } else if p.extension().is_some_and(|e| e == "obj") {
            out.push(p);
        }
    }
}

/// tobj's triangles as corner positions; its models are concatenated (Vena keeps groups instead).
fn tobj_triangles(path: &Path) -> Option<Vec<[[f32; 3]; 3]>> {
    let opts = tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    let (models, _) = tobj::load_obj(path, &opts).ok()?;
    let mut out = Vec::new();
    for m in models {
        let p = &m.mesh.positions;
        for t in m.mesh.indices.chunks_exact(3) {
            out.push([0, 1, 2].map(|k| {
                let i = t[k] as usize * 3;
                [p[i], p[i + 1], p[i + 2]]
            }));
        }
    }
    Some(out)
}

/// Triangles whose corners are all distinct points: Vena drops the others (a repeated vertex).
fn proper(t: &[[f32; 3]; 3]) -> bool {
    t[0] != t[1] && t[1] != t[2] && t[0] != t[2]
}

fn key(tris: &[[[f32; 3]; 3]]) -> Vec<[[u32; 3]; 3]> {
    let positions: Vec<[f32; 3]> = tris.iter().flatten().copied().collect();
    common::corner_triangles(&positions, (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]))
}

#[test]
fn same_triangles_as_tobj() {
    let mut files = Vec::new();
    objs(&common::corpus(), &mut files);
    files.sort();
    let mut compared = 0;
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Some(theirs) = tobj_triangles(path) else {
            continue;
        };
        let Ok(loaded) = vena_mesh::load_with(
            path,
            &vena_mesh::LoadOptions { orientation: vena_mesh::Orientation::KeepFile, ..Default::default() },
        ) else {
            // Files Vena refuses (non-finite coordinates, 2-corner faces) are tested by name elsewhere.
            continue;
        };
        let ours = loaded.mesh;
        let mine: Vec<[[f32; 3]; 3]> = ours.triangles.iter().map(|t| t.map(|i| ours.positions[i as usize])).collect();
        let theirs: Vec<[[f32; 3]; 3]> = theirs.into_iter().filter(proper).collect();
        if name == "testmixed.obj" {
            // tobj reads `p 4 3 2 1` (four points) as a quad; Vena skips point elements, so it has
            // exactly tobj's triangles less the 6 × 2 from the p lines.
            assert_eq!(mine.len() + 12, theirs.len(), "{name}");
            compared += 1;
            continue;
        }
        if name == "concave_polygon.obj" {
            // tobj fans the concave polygon (wrong: triangles outside it); Vena ear-clips. Same count.
            assert_eq!(mine.len(), theirs.len(), "{name}");
            compared += 1;
            continue;
        }
        if key(&mine) != key(&theirs) {
            failures.push(format!(
                "{name}: {} triangles here, {} from tobj, not the same corners",
                mine.len(),
                theirs.len()
            ));
        }
        compared += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!("compared {compared} OBJ files with tobj");
    assert!(compared >= 28, "only {compared} OBJ files were compared with tobj");
}

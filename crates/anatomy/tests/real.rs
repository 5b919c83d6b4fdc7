//! Centrelines of the real vessel meshes, checked against independent brute-force geometry:
//! every point inside the surface, no radius larger than the distance to the wall. And every
//! file of the quirk corpus ends in an answer or a clean error.

use std::path::{Path, PathBuf};

use glam::Vec3;
use vena_anatomy::{Centrelines, EndKind, Options, centrelines};
use vena_mesh::Mesh;

fn corpus() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    assert!(p.is_dir(), "the test corpus must be at {} (tests/data in the repository)", p.display());
    p
}

fn load(rel: &str) -> Mesh {
    vena_mesh::load(corpus().join(rel)).unwrap()
}

/// The exact distance from `p` to triangle `abc` (Ericson, Real-Time Collision Detection 5.1.5).
fn point_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (p - a).length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (p - b).length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (p - c).length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).length();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).length()
}

fn distance_to(mesh: &Mesh, p: Vec3) -> f32 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vec3::from(mesh.positions[i as usize]));
            point_triangle(p, a, b, c)
        })
        .fold(f32::INFINITY, f32::min)
}

/// The generalised winding number of the (open) surface at `p`: near 1 inside a vessel away from
/// its openings, near 0 outside.
fn winding(mesh: &Mesh, p: Vec3) -> f64 {
    let mut total = 0.0f64;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| (Vec3::from(mesh.positions[i as usize]) - p).as_dvec3());
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

fn check_against_surface(mesh: &Mesh, c: &Centrelines, margin: f32, at_least: usize) {
    let ends: Vec<(Vec3, f32)> = c.ends.iter().map(|e| (Vec3::from(e.position), e.radius)).collect();
    let mut checked = 0;
    for b in &c.branches {
        for (p, &r) in b.points.iter().zip(&b.inscribed) {
            let p = Vec3::from(*p);
            let d = distance_to(mesh, p);
            assert!(r <= d * (1.0 + 1e-4) + 1e-6, "radius {r} at {p} is more than the distance {d} to the surface");
            if ends.iter().all(|(e, er)| (p - *e).length() > margin * er) {
                let w = winding(mesh, p);
                assert!(w > 0.5, "centreline point {p} is outside the surface (winding number {w:.3})");
                checked += 1;
            }
        }
    }
    assert!(checked >= at_least, "only {checked} points away from the ends");
}

fn check_real(rel: &str, ends: usize, margin: f32, at_least: usize) -> Centrelines {
    let mesh = load(rel);
    let c = centrelines(&mesh, &Options::default()).unwrap();
    assert_eq!(c.ends.len(), ends, "{rel}: ends {:?}", c.ends);
    assert!(c.ends.iter().all(|e| e.kind == EndKind::Open));
    // Three open ends make a tree of three branches around one bifurcation.
    assert_eq!(c.branches.len(), 3, "{rel}");
    assert_eq!(c.bifurcations.len(), 1, "{rel}");
    check_against_surface(&mesh, &c, margin, at_least);
    c
}

#[test]
fn aneurysm_vtp_and_obj_agree() {
    let vtp = check_real("vascular/aneurisk_C0015_ica_vampy.vtp", 3, 1.5, 20);
    let obj = check_real("vascular/aneurisk_C0015_ica_vampy.obj", 3, 1.5, 20);
    assert_eq!(vtp.ends, obj.ends);
    for (a, b) in vtp.branches.iter().zip(&obj.branches) {
        assert!((a.length - b.length).abs() < 1e-3 * a.length);
    }
    // The inlet is the widest opening (radius about 1.56 mm).
    assert!((vtp.ends[vtp.source].radius - 1.559).abs() < 0.01);
}

#[test]
fn clipped_stl() {
    // A short piece: its branches are only one to three radii long.
    check_real("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl", 3, 0.75, 5);
}

#[test]
fn given_ends_snap_to_openings_and_surface() {
    let mesh = load("vascular/aneurisk_C0015_ica_vampy.vtp");
    let auto = centrelines(&mesh, &Options::default()).unwrap();
    // Two openings given a little off their centres, and the source named by the second.
    let near = |e: &vena_anatomy::End| (Vec3::from(e.position) + Vec3::splat(0.2)).to_array();
    let options = Options {
        ends: Some(vec![near(&auto.ends[0]), near(&auto.ends[1])]),
        source: Some(auto.ends[1].position),
        ..Options::default()
    };
    let c = centrelines(&mesh, &options).unwrap();
    assert_eq!(c.ends.len(), 2);
    assert_eq!(c.ends[0], auto.ends[0]);
    assert_eq!(c.source, 1);
    assert_eq!(c.branches.len(), 1);
    assert!(c.bifurcations.is_empty());
}

#[test]
fn closed_sample_ends_at_its_eleven_vessel_tips() {
    let mesh = vena_mesh::samples::neck_veins();
    let c = centrelines(&mesh, &Options::default()).unwrap();
    // Ten veins end at the top or the sides (five each side) and the superior vena cava at the bottom.
    assert_eq!(c.ends.len(), 11, "{:?}", c.ends.iter().map(|e| e.position).collect::<Vec<_>>());
    assert!(c.ends.iter().all(|e| e.kind == EndKind::Tip));
    let source = Vec3::from(c.ends[c.source].position);
    assert!(source.y < -90.0, "the source is the vena cava's end, not {source}");
    assert_eq!(c.branches.len(), 2 * c.ends.len() - 3, "a binary tree of 11 ends");
}

#[test]
fn quirk_corpus_fails_cleanly() {
    let mut files: Vec<PathBuf> = Vec::new();
    let mut dirs = vec![corpus().join("quirks")];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut answered = 0;
    for f in &files {
        let Ok(mesh) = vena_mesh::load(f) else { continue };
        match centrelines(&mesh, &Options::default()) {
            Ok(c) => {
                answered += 1;
                assert!(c.branches.iter().all(|b| b.points.iter().flatten().all(|x| x.is_finite())), "{}", f.display());
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    assert!(files.len() > 30 && answered > 0, "{} files, {answered} answered", files.len());
}

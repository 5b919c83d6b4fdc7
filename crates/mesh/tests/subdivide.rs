//! Subdivision (SPEC §2.2): exact counts, topology kept, hand-computed positions, the published
//! Loop weights, boundary rules, convergence, and real and broken inputs.

mod common;

use glam::Vec3;
use vena_mesh::subdivide::{Scheme, SubdivideError, SubdivideOptions, VertexRule, estimate, subdivide};
use vena_mesh::{Group, Mesh, MeshStats, Topology};

fn options(scheme: Scheme, levels: u32) -> SubdivideOptions {
    SubdivideOptions { scheme, levels, ..SubdivideOptions::default() }
}

fn once(mesh: &Mesh, scheme: Scheme) -> Mesh {
    let m = subdivide(mesh, &options(scheme, 1)).unwrap();
    m.validate().unwrap();
    m
}

fn mesh(positions: Vec<[f32; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    let n = triangles.len() as u32;
    Mesh { positions, triangles, groups: vec![Group::new("all", 0..n)], ..Mesh::default() }
}

fn tetrahedron() -> Mesh {
    mesh(
        vec![[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]],
        vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    )
}

fn octahedron() -> Mesh {
    let p =
        vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let t = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
    mesh(p, t)
}

fn edge_count(m: &Mesh) -> usize {
    Topology::build_with_edges(m.vertex_count(), &m.triangles).1.count()
}

fn stats(m: &Mesh) -> MeshStats {
    MeshStats::compute(m, &Topology::build(m.vertex_count(), &m.triangles))
}

fn close(a: [f32; 3], b: Vec3) -> bool {
    (Vec3::from(a) - b).length() < 1e-5
}

#[test]
fn counts_are_exact() {
    let inputs = [
        ("icosphere", vena_mesh::samples::icosphere(2)),
        ("sample", vena_mesh::samples::neck_veins_with_voxel(6.0)),
        ("aneurysm", common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.obj"))),
        ("clip", common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl"))),
    ];
    for (name, m) in &inputs {
        let (v, e, f) = (m.vertex_count(), edge_count(m), m.triangle_count());
        let cc = once(m, Scheme::Original);
        assert_eq!((cc.vertex_count(), cc.triangle_count()), (v + e + f, 6 * f), "{name}, original");
        let lp = once(m, Scheme::Loop);
        assert_eq!((lp.vertex_count(), lp.triangle_count()), (v + e, 4 * f), "{name}, Loop");
        assert_eq!(estimate(m, Scheme::Loop, 2).triangles, 16 * f as u64);
        for (s, child) in [("original", &cc), ("Loop", &lp)] {
            let factor = if s == "original" { 6 } else { 4 };
            for (g, h) in m.groups.iter().zip(&child.groups) {
                assert_eq!((h.name.as_str(), h.len()), (g.name.as_str(), g.len() * factor), "{name}, {s}: group share");
            }
        }
    }
}

#[test]
fn closed_meshes_stay_closed_with_the_same_euler_characteristic_and_orientation() {
    for (name, m) in
        [("icosphere", vena_mesh::samples::icosphere(1)), ("sample", vena_mesh::samples::neck_veins_with_voxel(8.0))]
    {
        let before = stats(&m);
        let chi = |m: &Mesh| m.vertex_count() as i64 - edge_count(m) as i64 + m.triangle_count() as i64;
        for scheme in [Scheme::Original, Scheme::Loop] {
            let mut current = m.clone();
            for level in 1..=2 {
                current = once(&current, scheme);
                let s = stats(&current);
                assert!(s.is_closed(), "{name}, {scheme:?} level {level}: {:?}", s.edges);
                assert_eq!(chi(&current), chi(&m), "{name}, {scheme:?} level {level}: Euler characteristic");
                assert_eq!(s.components, before.components);
                assert!(s.closed_volume > 0.0, "{name}, {scheme:?}: still outward");
            }
        }
    }
}

#[test]
fn tetrahedron_by_hand() {
    let t = tetrahedron();
    let v: Vec<Vec3> = t.positions.iter().map(|p| Vec3::from(*p)).collect();
    // Original scheme. Face opposite v_i: F = −v_i/3. Edge (i, j): (v_i + v_j)/3. Vertex: valence 3,
    // F_avg = v_i/9, E_avg = 2v_i/9, so P' = (v_i/9 + 4v_i/9)/3 = 5v_i/27.
    let cc = once(&t, Scheme::Original);
    for i in 0..4 {
        assert!(close(cc.positions[i], v[i] * 5.0 / 27.0), "vertex {i}: {:?}", cc.positions[i]);
    }
    let (_, edges) = Topology::build_with_edges(4, &t.triangles);
    for (k, [a, b]) in edges.ends.iter().enumerate() {
        assert!(close(cc.positions[4 + k], (v[*a as usize] + v[*b as usize]) / 3.0));
    }
    for (k, tri) in t.triangles.iter().enumerate() {
        let opposite = (0..4).find(|i| !tri.contains(&(*i as u32))).unwrap();
        assert!(close(cc.positions[4 + 6 + k], -v[opposite] / 3.0));
    }
    // Textbook rule: E_avg = mean of midpoints = v_i/3, P' = (v_i/9 + 2v_i/3)/3 = 7v_i/27.
    let textbook =
        subdivide(&t, &SubdivideOptions { rule: VertexRule::Textbook, ..options(Scheme::Original, 1) }).unwrap();
    for i in 0..4 {
        assert!(close(textbook.positions[i], v[i] * 7.0 / 27.0));
    }
    // Loop: β(3) = 3/16, P' = (1 − 9/16)v_i + 3/16·(−v_i) = v_i/4; edge: ⅜(v_i + v_j) + ⅛(v_k + v_l) = (v_i + v_j)/4.
    let lp = once(&t, Scheme::Loop);
    for i in 0..4 {
        assert!(close(lp.positions[i], v[i] / 4.0));
    }
    for (k, [a, b]) in edges.ends.iter().enumerate() {
        assert!(close(lp.positions[4 + k], (v[*a as usize] + v[*b as usize]) / 4.0));
    }
}

#[test]
fn octahedron_by_hand() {
    let o = octahedron();
    let x = Vec3::X;
    // Loop: β(4) = 31/256; +x has neighbours ±y, ±z (sum 0): P' = (1 − 124/256)·x = 33/64·x.
    let lp = once(&o, Scheme::Loop);
    assert!(close(lp.positions[0], x * 33.0 / 64.0), "{:?}", lp.positions[0]);
    // Edge (+x, +y): ⅜(x + y) + ⅛(z − z).
    let (_, edges) = Topology::build_with_edges(6, &o.triangles);
    let xy = edges.ends.iter().position(|e| *e == [0, 2]).unwrap();
    assert!(close(lp.positions[6 + xy], (Vec3::X + Vec3::Y) * 0.375));
    // Original: F of (+x,+y,+z) = (1,1,1)/3; E(+x,+y) = (x + y + ⅔(x + y))/4 = 5/12·(x + y);
    // +x: F_avg = x/3, E_avg = 5/12·x, P' = (x/3 + 10/12·x + x)/4 = 13/24·x.
    let cc = once(&o, Scheme::Original);
    assert!(close(cc.positions[0], x * 13.0 / 24.0), "{:?}", cc.positions[0]);
    assert!(close(cc.positions[6 + xy], (Vec3::X + Vec3::Y) * 5.0 / 12.0));
    // Textbook: E_avg = x/2, P' = (x/3 + x + x)/4 = 7/12·x.
    let textbook =
        subdivide(&o, &SubdivideOptions { rule: VertexRule::Textbook, ..options(Scheme::Original, 1) }).unwrap();
    assert!(close(textbook.positions[0], x * 7.0 / 12.0));
}

#[test]
fn loop_on_a_regular_patch_uses_the_published_weights() {
    // A valence-6 vertex lifted above a flat hexagon ring, the ring closed underneath by a cone so
    // that every vertex of interest is smooth: Loop (1987) gives 5/8 for the vertex, 1/16 each ring.
    let mut p = vec![[0.0, 0.0, 0.3]];
    for k in 0..6 {
        let a = k as f32 * std::f32::consts::TAU / 6.0;
        p.push([a.cos(), a.sin(), 0.0]);
    }
    p.push([0.0, 0.0, -1.0]);
    let mut t = Vec::new();
    for k in 0..6u32 {
        let (a, b) = (1 + k, 1 + (k + 1) % 6);
        t.push([0, a, b]);
        t.push([7, b, a]);
    }
    let m = mesh(p.clone(), t);
    assert_eq!(estimate(&m, Scheme::Loop, 1).triangles, 48);
    let lp = once(&m, Scheme::Loop);
    let ring: Vec3 = p[1..7].iter().map(|q| Vec3::from(*q)).sum();
    let expected = Vec3::from(p[0]) * (5.0 / 8.0) + ring / 16.0;
    assert!(close(lp.positions[0], expected), "{:?} vs {expected}", lp.positions[0]);
}

#[test]
fn boundary_vertices_and_edges_follow_the_boundary_rules() {
    // A 3×3 grid of quads split into triangles, slightly bumpy: an open surface with a boundary.
    let n = 4;
    let mut p = Vec::new();
    for j in 0..n {
        for i in 0..n {
            p.push([i as f32, j as f32, ((i * 7 + j * 3) % 5) as f32 * 0.1]);
        }
    }
    let id = |i: usize, j: usize| (j * n + i) as u32;
    let mut t = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let m = mesh(p.clone(), t);
    let (_, edges) = Topology::build_with_edges(m.vertex_count(), &m.triangles);
    for scheme in [Scheme::Original, Scheme::Loop] {
        let out = once(&m, scheme);
        let q = |i: usize, j: usize| Vec3::from(p[id(i, j) as usize]);
        // A boundary vertex that is not a corner: (1, 0) between (0, 0) and (2, 0).
        let expected = q(1, 0) * 0.75 + (q(0, 0) + q(2, 0)) * 0.125;
        assert!(close(out.positions[id(1, 0) as usize], expected), "{scheme:?}");
        // A corner with one triangle... (0, 0) touches two boundary edges: the curve rule too.
        let corner = q(0, 0) * 0.75 + (q(1, 0) + q(0, 1)) * 0.125;
        assert!(close(out.positions[id(0, 0) as usize], corner), "{scheme:?}");
        // Boundary edges get their midpoint.
        let e = edges.ends.iter().position(|e| *e == [id(1, 0), id(2, 0)]).unwrap();
        assert!(close(out.positions[m.vertex_count() + e], (q(1, 0) + q(2, 0)) * 0.5), "{scheme:?}");
        // The boundary splits into twice as many edges and stays a single loop of them.
        let before = stats(&m).edges.boundary;
        assert_eq!(stats(&out).edges.boundary, 2 * before, "{scheme:?}");
    }
}

#[test]
fn loop_converges_on_the_icosahedron() {
    let mut m = vena_mesh::samples::icosphere(0);
    // The distances from the centre of the vertices and of the triangles' centroids: a faceted
    // surface has flat faces (centroids further in), a smooth one does not.
    let spread = |m: &Mesh| {
        let centroids =
            m.triangles.iter().map(|t| t.iter().map(|&i| Vec3::from(m.positions[i as usize])).sum::<Vec3>() / 3.0);
        let r: Vec<f32> = m.positions.iter().map(|p| Vec3::from(*p)).chain(centroids).map(|p| p.length()).collect();
        let (lo, hi) = r.iter().fold((f32::MAX, 0.0f32), |(a, b), x| (a.min(*x), b.max(*x)));
        (hi - lo) / (hi + lo) * 2.0
    };
    let first = spread(&m);
    let mut last = first;
    for level in 1..=4 {
        m = once(&m, Scheme::Loop);
        let s = spread(&m);
        assert!(s < last, "level {level}: spread {s} did not shrink from {last}");
        last = s;
    }
    // Loop's limit of an icosahedron is smooth but not a sphere: about 1% out of round.
    assert!(last < 0.02 && last < first / 10.0, "four levels: spread {last}, from {first}");
}

/// The largest angle between the normals of neighbouring triangles.
fn max_dihedral(m: &Mesh) -> f32 {
    let topo = Topology::build(m.vertex_count(), &m.triangles);
    let normal = |t: usize| m.triangle_cross(&m.triangles[t]).normalize_or_zero();
    topo.opposite
        .iter()
        .enumerate()
        .filter(|(_, o)| **o < vena_mesh::topology::NON_MANIFOLD)
        .map(|(h, o)| normal(h / 3).angle_between(normal(*o as usize / 3)))
        .fold(0.0, f32::max)
}

#[test]
fn the_real_aneurysm_gets_smoother() {
    let m = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_vampy.vtp"));
    let before = max_dihedral(&m);
    for scheme in [Scheme::Original, Scheme::Loop] {
        let out = once(&m, scheme);
        let s = stats(&out);
        assert_eq!(s.edges.non_manifold, 0, "{scheme:?}: still manifold");
        assert_eq!(s.components, 1);
        let after = max_dihedral(&out);
        assert!(after < before, "{scheme:?}: largest dihedral angle {after} not below {before}");
    }
}

#[test]
fn broken_inputs_subdivide_without_panics() {
    for rel in [
        "quirks/draco/non_manifold_wrap.obj",
        "quirks/draco/deg_faces.obj",
        "quirks/assimp/box_longline.obj",
        "quirks/assimp/concave_polygon.obj",
        "quirks/trimesh/wallhole.obj",
        "quirks/draco/one_face_123.obj",
    ] {
        let m = common::load(&common::corpus_file(rel));
        for scheme in [Scheme::Original, Scheme::Loop] {
            let out = subdivide(&m, &SubdivideOptions { crease_groups: true, ..options(scheme, 2) }).unwrap();
            out.validate().unwrap_or_else(|e| panic!("{rel}, {scheme:?}: {e}"));
            assert!(out.positions.iter().all(|p| p.iter().all(|c| c.is_finite())), "{rel}");
            assert_eq!(out.triangle_count(), m.triangle_count() * (scheme.factor() as usize).pow(2));
        }
    }
    let wrap = common::load(&common::corpus_file("quirks/draco/non_manifold_wrap.obj"));
    let out = once(&wrap, Scheme::Loop);
    assert_eq!(stats(&out).edges.non_manifold, 2, "the non-manifold edge is a crease, split in two, never torn apart");
}

#[test]
fn group_borders_can_stay_sharp() {
    let m = vena_mesh::samples::neck_veins_with_voxel(6.0);
    let smooth = once(&m, Scheme::Loop);
    let sharp = subdivide(&m, &SubdivideOptions { crease_groups: true, ..options(Scheme::Loop, 1) }).unwrap();
    assert_ne!(smooth.positions, sharp.positions, "vertices on group borders follow the crease rule");
    assert_eq!(smooth.triangles, sharp.triangles);
}

#[test]
fn levels_that_cannot_be_indexed_are_refused() {
    let m = vena_mesh::samples::icosphere(3);
    let e = subdivide(&m, &options(Scheme::Original, 12)).unwrap_err();
    assert!(matches!(e, SubdivideError::TooManyTriangles { .. } | SubdivideError::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("choose fewer levels") || e.to_string().contains("Vena can index"), "{e}");
    // 1280 × 6⁸ = 2.15 G triangles: fits u32, but not the half-edge numbering (3t + i below the
    // two sentinels), so it is refused as unindexable rather than attempted.
    let e = subdivide(&m, &options(Scheme::Original, 8)).unwrap_err();
    assert!(matches!(e, SubdivideError::TooManyTriangles { triangles: 2_149_908_480, .. }), "{e}");
    assert!(e.to_string().contains(&Mesh::MAX_TRIANGLES.to_string()), "{e}");
    // Absurd level counts are refused at once, without overflowing the estimate.
    for levels in [30, 64, u32::MAX] {
        let e = subdivide(&m, &options(Scheme::Loop, levels)).unwrap_err();
        assert!(matches!(e, SubdivideError::TooManyTriangles { .. }), "{levels}: {e}");
    }
}

#[test]
fn point_data_is_interpolated_and_labels_stay_labels() {
    // Pressure = x + 0.5 (a linear field; not whole numbers, which would count as labels) and a
    // label: 1 on the vertices above the equator, else 0.
    let mut m = octahedron();
    let pressure: Vec<f32> = m.positions.iter().map(|p| p[0] + 0.5).collect();
    let label: Vec<f32> = m.positions.iter().map(|p| f32::from(u8::from(p[2] > 0.0))).collect();
    m.point_data = vec![
        vena_mesh::PointArray { name: "Pressure".into(), components: 1, values: pressure.clone() },
        vena_mesh::PointArray { name: "Label".into(), components: 1, values: label },
    ];
    for scheme in [Scheme::Original, Scheme::Loop] {
        let s = subdivide(&m, &options(scheme, 2)).unwrap();
        assert_eq!(s.validate(), Ok(()), "{scheme:?}");
        let names: Vec<&str> = s.point_data.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["Pressure", "Label"], "{scheme:?}");
        let (p, l) = (&s.point_data[0].values, &s.point_data[1].values);
        assert_eq!((p.len(), l.len()), (s.positions.len(), s.positions.len()));
        // The old vertices keep their values; new ones lie between their neighbours'.
        assert_eq!(&p[..pressure.len()], &pressure[..], "{scheme:?}");
        assert!(p.iter().all(|v| (-0.5..=1.5).contains(v)), "{scheme:?}");
        assert!(l.iter().all(|v| *v == 0.0 || *v == 1.0), "{scheme:?}: labels are never blended");
        // One level: each edge point has the mean of its edge's ends (x of −1, 0 or 1), each face
        // point (original scheme) the mean of its triangle's: the data is interpolated, not
        // smoothed with the surface.
        let one = subdivide(&m, &options(scheme, 1)).unwrap();
        let allowed = [-1.0f32, -0.5, -1.0 / 3.0, 0.0, 1.0 / 3.0, 0.5, 1.0];
        let x: Vec<f32> = one.point_data[0].values.iter().map(|v| v - 0.5).collect();
        for v in &x {
            assert!(allowed.iter().any(|a| (a - v).abs() < 1e-6), "{scheme:?}: {v} is no mean of the corners'");
        }
        let halves = x.iter().filter(|v| v.abs() == 0.5).count();
        assert_eq!(halves, 8, "{scheme:?}: the 8 edges from x = ±1 to x = 0 have ±0.5");
    }
}

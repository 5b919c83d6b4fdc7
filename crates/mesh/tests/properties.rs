//! Property tests: normals are unit length or zero for any mesh; orientation makes any scrambled
//! closed surface or open tube face outward, and the load's quick turn, checked afterwards, ends
//! where orienting does.

mod common;

use glam::Vec3;
use proptest::prelude::*;
use vena_mesh::topology::{BOUNDARY, NON_MANIFOLD};
use vena_mesh::{Topology, compute_normals, orient::orient_edge_by_edge};

fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -10.0f32..10.0,
        1 => -1e30f32..1e30,
        1 => -1e-30f32..1e-30,
        1 => Just(0.0f32),
    ]
}

fn any_mesh() -> impl Strategy<Value = (Vec<[f32; 3]>, Vec<[u32; 3]>)> {
    (1usize..40).prop_flat_map(|n| {
        let positions = prop::collection::vec([coordinate(), coordinate(), coordinate()], n);
        let triangles = prop::collection::vec([0..n as u32, 0..n as u32, 0..n as u32], 0..80);
        (positions, triangles)
    })
}

proptest! {
    #[test]
    fn normals_are_unit_or_zero((positions, triangles) in any_mesh()) {
        let normals = compute_normals(&positions, &triangles);
        prop_assert_eq!(normals.len(), positions.len());
        for n in normals {
            let v = Vec3::from(n);
            prop_assert!(v.is_finite(), "{:?}", n);
            let len = v.length();
            prop_assert!(len == 0.0 || (len - 1.0).abs() < 1e-5, "length {}", len);
        }
    }
}

/// A closed, star-shaped surface: a UV sphere with bumpy radius around `centre`.
fn bumpy_sphere(rings: u32, segments: u32, bumps: &[f32], centre: Vec3) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut positions = vec![(centre + Vec3::Y).to_array()];
    for r in 1..rings {
        let phi = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let theta = std::f32::consts::TAU * s as f32 / segments as f32;
            let k = (r * segments + s) as usize % bumps.len();
            let radius = 1.0 + bumps[k];
            positions.push(
                (centre + radius * Vec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin())).to_array(),
            );
        }
    }
    positions.push((centre - Vec3::Y).to_array());
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let bottom = positions.len() as u32 - 1;
    let mut triangles = Vec::new();
    for s in 0..segments {
        triangles.push([0, ring(1, s + 1), ring(1, s)]);
        triangles.push([bottom, ring(rings - 1, s), ring(rings - 1, s + 1)]);
        for r in 1..rings - 1 {
            triangles.push([ring(r, s), ring(r, s + 1), ring(r + 1, s)]);
            triangles.push([ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s)]);
        }
    }
    (positions, triangles)
}

/// An open tube (no caps) bent along an arc: like a cut vessel.
fn bent_tube(segments: u32, length: u32, bend: f32, radius: f32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>, Vec<Vec3>) {
    let mut positions = Vec::new();
    let mut centres = Vec::new();
    for l in 0..=length {
        let t = l as f32 / length as f32;
        let angle = bend * t;
        let c = Vec3::new(angle.sin() * 10.0, (1.0 - angle.cos()) * 10.0, 0.0);
        let tangent = Vec3::new(angle.cos(), angle.sin(), 0.0);
        let normal = Vec3::Z;
        let binormal = tangent.cross(normal);
        centres.push(c);
        for s in 0..segments {
            let theta = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push((c + radius * (theta.cos() * normal + theta.sin() * binormal)).to_array());
        }
    }
    let at = |l: u32, s: u32| l * segments + s % segments;
    let mut triangles = Vec::new();
    for l in 0..length {
        for s in 0..segments {
            triangles.push([at(l, s), at(l + 1, s), at(l, s + 1)]);
            triangles.push([at(l, s + 1), at(l + 1, s), at(l + 1, s + 1)]);
        }
    }
    let per_vertex = (0..positions.len()).map(|i| centres[i / segments as usize]).collect();
    (positions, triangles, per_vertex)
}

fn scramble(triangles: &mut [[u32; 3]], flips: &[bool]) {
    for (k, t) in triangles.iter_mut().enumerate() {
        if flips[k % flips.len()] {
            t.swap(1, 2);
        }
    }
}

fn assert_consistent(triangles: &[[u32; 3]], topology: &Topology) -> Result<(), TestCaseError> {
    for (h, &o) in topology.opposite.iter().enumerate() {
        if o == BOUNDARY || o == NON_MANIFOLD {
            continue;
        }
        let (t, i) = (h / 3, h % 3);
        let (ot, oi) = (o as usize / 3, o as usize % 3);
        prop_assert_eq!(triangles[t][i], triangles[ot][(oi + 1) % 3], "neighbours run their edge the same way");
    }
    Ok(())
}

/// The load's path: the quick turn by volume, then the edge-by-edge check; the triangles and report
/// must be orienting's. A consistently wound surface must need only the turn.
fn turn_then_check_agrees(positions: Vec<[f32; 3]>, triangles: Vec<[u32; 3]>) -> Result<(), TestCaseError> {
    use vena_mesh::orient::{orient_loaded_with, turn_by_volume};
    let mut expected = triangles.clone();
    let mut topology = Topology::build(positions.len(), &expected);
    let consistent = topology.inconsistent_edges == 0;
    let report = orient_edge_by_edge(&positions, &mut expected, &mut topology);
    let mut turned = triangles;
    let winding = vena_mesh::normals::winding(&positions, &turned);
    let (_, unchecked) = turn_by_volume(&positions, &mut turned, None, &winding);
    if consistent && report.patches == 1 {
        prop_assert_eq!(&turned, &expected, "a consistent surface needs only the turn");
    }
    let normals = Some(compute_normals(&positions, &turned));
    let mesh = vena_mesh::Mesh { positions, triangles: turned, normals, ..Default::default() };
    let mut after = Topology::build(mesh.positions.len(), &mesh.triangles);
    let (checked, oriented) = orient_loaded_with(&mesh, &mut after, Some(&unchecked));
    prop_assert_eq!(checked, report);
    prop_assert_eq!(&oriented.as_ref().unwrap_or(&mesh).triangles, &expected);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn closed_surfaces_end_up_with_positive_volume(
        rings in 3u32..12,
        segments in 3u32..16,
        bumps in prop::collection::vec(-0.4f32..0.4, 1..20),
        flips in prop::collection::vec(any::<bool>(), 1..30),
        centre in [-100.0f32..100.0, -100.0f32..100.0, -100.0f32..100.0],
    ) {
        let (positions, mut triangles) = bumpy_sphere(rings, segments, &bumps, Vec3::from(centre));
        scramble(&mut triangles, &flips);
        turn_then_check_agrees(positions.clone(), triangles.clone())?;
        let mut topology = Topology::build(positions.len(), &triangles);
        orient_edge_by_edge(&positions, &mut triangles, &mut topology);
        assert_consistent(&triangles, &topology)?;
        let mesh = vena_mesh::Mesh { positions, triangles, ..Default::default() };
        prop_assert!(common::signed_volume(&mesh) > 0.0);
    }

    #[test]
    fn open_tubes_face_away_from_their_centre_line(
        segments in 3u32..24,
        length in 1u32..40,
        bend in 0.0f32..5.5,
        radius in 0.2f32..3.0,
        flips in prop::collection::vec(any::<bool>(), 1..30),
    ) {
        let (positions, mut triangles, centres) = bent_tube(segments, length, bend, radius);
        scramble(&mut triangles, &flips);
        turn_then_check_agrees(positions.clone(), triangles.clone())?;
        let mut topology = Topology::build(positions.len(), &triangles);
        orient_edge_by_edge(&positions, &mut triangles, &mut topology);
        assert_consistent(&triangles, &topology)?;
        for t in &triangles {
            let p = t.map(|i| Vec3::from(positions[i as usize]));
            let n = (p[1] - p[0]).cross(p[2] - p[0]);
            let c = t.iter().map(|&i| centres[i as usize]).sum::<Vec3>() / 3.0;
            let away = (p[0] + p[1] + p[2]) / 3.0 - c;
            prop_assert!(n.dot(away) > 0.0, "a triangle faces the tube's axis");
        }
    }
}

proptest! {
    #[test]
    fn the_winding_finds_the_vertices_whose_edges_do_not_pair_up(
        (n, triangles) in (3usize..30).prop_flat_map(|n| (Just(n), prop::collection::vec([0..n as u32, 0..n as u32, 0..n as u32], 0..60)))
    ) {
        // By definition: a vertex is open when the half-edges leaving it and those reaching it do
        // not go to and come from the same vertices, as many times each.
        let mut count = std::collections::HashMap::<(u32, u32), i32>::new();
        for t in &triangles {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                *count.entry((a, b)).or_default() += 1;
                *count.entry((b, a)).or_default() -= 1;
            }
        }
        let mut open: Vec<u32> = count.iter().filter(|(_, c)| **c != 0).map(|((a, _), _)| *a).collect();
        open.sort();
        open.dedup();
        let positions = vec![[0.0f32; 3]; n];
        prop_assert_eq!(vena_mesh::normals::winding(&positions, &triangles).open_vertices, open);
    }
}

proptest! {
    #[test]
    fn the_topology_matches_its_definition(
        (n, triangles) in (3usize..30).prop_flat_map(|n| (Just(n), prop::collection::vec([0..n as u32, 0..n as u32, 0..n as u32], 0..60)))
    ) {
        // Random soups: shared, boundary, non-manifold and wound-against edges all occur.
        let triangles: Vec<[u32; 3]> = triangles.into_iter().filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).collect();
        prop_assert_eq!(Topology::build(n, &triangles), common::naive_topology(&triangles));
    }
}

/// Big enough for several counting parts and matching tasks, with vertices numbered out of
/// triangle order: a torus grid with triangles wound against their neighbours, holes and fins.
#[test]
fn the_topology_matches_its_definition_on_a_large_mesh() {
    let (n, m) = (400u32, 300u32);
    let grid = n * m;
    // 7919 is prime and does not divide the vertex count, so this renumbers every vertex.
    let vertex = |i: u32, j: u32| (((i % n) * m + (j % m)) as u64 * 7919 % u64::from(grid)) as u32;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let mut next = grid;
    let mut fins = Vec::new();
    for (k, t) in triangles.iter_mut().enumerate() {
        if k % 97 == 0 {
            t.swap(1, 2);
        }
        if k % 503 == 0 {
            fins.push([t[0], t[1], next]);
            next += 1;
        }
    }
    let mut triangles: Vec<[u32; 3]> =
        triangles.into_iter().enumerate().filter(|(k, _)| k % 1009 != 5).map(|(_, t)| t).collect();
    triangles.extend(fins);
    let vertices = next as usize;
    let by_edges = Topology::build(vertices, &triangles);
    assert!(by_edges == common::naive_topology(&triangles), "the bucketed adjacency differs from the definition");
    let counts = by_edges.edge_counts(&triangles);
    assert!(counts.boundary > 0 && counts.non_manifold > 0 && by_edges.inconsistent_edges > 0, "{counts:?}");
    let (with_edges, edges) = Topology::build_with_edges(vertices, &triangles);
    assert!(with_edges == by_edges);
    assert_eq!(edges.count() as u64, counts.total());
}

proptest! {
    #[test]
    fn edges_are_numbered_once_each(
        (n, triangles) in (3usize..30).prop_flat_map(|n| (Just(n), prop::collection::vec([0..n as u32, 0..n as u32, 0..n as u32], 0..60)))
    ) {
        let triangles: Vec<[u32; 3]> = triangles.into_iter().filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).collect();
        let (topology, edges) = Topology::build_with_edges(n, &triangles);
        prop_assert_eq!(&topology, &Topology::build(n, &triangles));
        let mut distinct: Vec<[u32; 2]> = triangles.iter().flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]]).map(|[a, b]| [a.min(b), a.max(b)]).collect();
        distinct.sort();
        distinct.dedup();
        prop_assert_eq!(edges.count(), distinct.len());
        for (h, &e) in edges.of_half_edge.iter().enumerate() {
            let t = triangles[h / 3];
            let (a, b) = (t[h % 3], t[(h + 1) % 3]);
            prop_assert_eq!(edges.ends[e as usize], [a.min(b), a.max(b)]);
        }
    }
}

#[test]
fn normalising_keeps_unit_length_at_the_ends_of_f32() {
    // A squared length that is partly sub-normal lost digits and gave a normal of length 0.79
    // (found by `normals_are_unit_or_zero` with coordinates near 1e30 and triangles that cancel).
    for v in [
        Vec3::new(1e-20, 3e-21, 0.0),
        Vec3::new(3e-23, -2e-22, 1e-22),
        Vec3::new(3e38, 3e38, -3e38),
        Vec3::new(1e-45, 0.0, 0.0),
        Vec3::new(0.3, -0.4, 12.0),
    ] {
        let n = vena_mesh::normals::normalize_or_zero(v);
        assert!((n.length() - 1.0).abs() < 1e-6, "{v}: {n} has length {}", n.length());
        assert!(n.dot(v.signum()) >= 0.0 || v.min_element() < 0.0, "{v}: {n}");
    }
    for v in [Vec3::ZERO, Vec3::new(f32::NAN, 1.0, 0.0), Vec3::new(f32::INFINITY, 0.0, 0.0)] {
        assert_eq!(vena_mesh::normals::normalize_or_zero(v), Vec3::ZERO, "{v}");
    }
}

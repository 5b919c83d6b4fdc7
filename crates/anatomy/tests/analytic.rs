//! Centrelines of vessels of known shape: where the axis is, how wide the vessel is, where it
//! divides and at what angles, in any unit.

mod shapes;

use glam::Vec3;
use vena_anatomy::{Centrelines, EndKind, Node, Options, centrelines};

fn compute(mesh: &vena_mesh::Mesh) -> Centrelines {
    centrelines(mesh, &Options::default()).unwrap()
}

/// Every centreline point with its two radii, for points at least `margin` from every end.
fn points_away_from_ends(c: &Centrelines, margin: f32) -> Vec<(Vec3, f32, f32)> {
    let ends: Vec<Vec3> = c.ends.iter().map(|e| Vec3::from(e.position)).collect();
    c.branches
        .iter()
        .flat_map(|b| b.points.iter().zip(&b.inscribed).zip(&b.equivalent).map(|((p, r), q)| (Vec3::from(*p), *r, *q)))
        .filter(|(p, _, _)| ends.iter().all(|e| (*p - *e).length() >= margin))
        .collect()
}

fn check_straight_tube(scale: f32) {
    let (r, length) = (1.0 * scale, 12.0 * scale);
    let c = compute(&shapes::straight_tube(r, length));
    assert_eq!(c.ends.len(), 2, "ends: {:?}", c.ends);
    assert!(c.ends.iter().all(|e| e.kind == EndKind::Open));
    assert!(c.ends.iter().all(|e| (e.radius - r).abs() < 0.01 * r), "end radii {:?}", c.ends);
    assert_eq!(c.branches.len(), 1);
    assert!(c.bifurcations.is_empty());
    let pts = points_away_from_ends(&c, 1.5 * r);
    assert!(pts.len() > 20, "{} points", pts.len());
    for (p, inscribed, equivalent) in pts {
        let off_axis = Vec3::new(p.x, p.y, 0.0).length();
        assert!(off_axis < 0.02 * r, "point {p} is {off_axis} off the axis (r = {r})");
        assert!((inscribed - r).abs() < 0.02 * r, "inscribed radius {inscribed} at {p}, r = {r}");
        assert!((equivalent - r).abs() < 0.02 * r, "equivalent radius {equivalent} at {p}, r = {r}");
    }
    let b = &c.branches[0];
    assert!((b.length - length).abs() < 0.02 * length, "length {} of {length}", b.length);
    assert!((b.tortuosity - 1.0).abs() < 0.01, "tortuosity {}", b.tortuosity);
    // Resampled at a fraction of the radius.
    let spacing = b.length / (b.points.len() - 1) as f32;
    assert!(spacing < 0.5 * r && spacing > 0.05 * r, "spacing {spacing} for r = {r}");
}

#[test]
fn straight_tube_axis_and_radii() {
    check_straight_tube(1.0);
}

#[test]
fn straight_tube_in_metres_and_micrometres() {
    check_straight_tube(1000.0);
    check_straight_tube(0.001);
}

#[test]
fn torus_arc_follows_its_circle() {
    let (big, r) = (10.0, 1.0);
    let c = compute(&shapes::torus_arc(big, r));
    assert_eq!(c.ends.len(), 2);
    assert_eq!(c.branches.len(), 1);
    let pts = points_away_from_ends(&c, 1.5 * r);
    assert!(pts.len() > 50);
    for (p, inscribed, _) in pts {
        let off = (Vec3::new(p.x, p.y, 0.0).length() - big).hypot(p.z);
        assert!(off < 0.02 * r, "point {p} is {off} from the circle");
        assert!((inscribed - r).abs() < 0.02 * r, "inscribed radius {inscribed} at {p}");
    }
    let b = &c.branches[0];
    let arc = big * 120f32.to_radians();
    assert!((b.length - arc).abs() < 0.02 * arc, "length {} of {arc}", b.length);
    let chord = 2.0 * big * 60f32.to_radians().sin();
    assert!((b.tortuosity - arc / chord).abs() < 0.02, "tortuosity {}", b.tortuosity);
}

fn check_y(scale: f32) {
    let y = shapes::y_bifurcation(2.0, 1.5, 1.2, 30.0, 12.0, 0.15);
    let mesh = shapes::scaled(&y.mesh, scale);
    let c = compute(&mesh);
    assert_eq!(c.ends.len(), 3, "ends {:?}", c.ends);
    // The trunk is the largest end, so it is the source.
    let source = Vec3::from(c.ends[c.source].position);
    assert!((source - y.ends[0] * scale).length() < 0.1 * scale, "source at {source}");
    assert_eq!(c.branches.len(), 3, "branches {:?}", c.branches.iter().map(|b| (b.start, b.stop)).collect::<Vec<_>>());
    assert_eq!(c.bifurcations.len(), 1);
    let bif = &c.bifurcations[0];
    eprintln!("scale {scale}: voxel {}, bifurcation {:?}", c.voxel, bif);
    assert!(Vec3::from(bif.position).length() < 1.0 * scale, "bifurcation at {:?}", bif.position);
    assert_eq!(bif.daughters.len(), 2);
    assert!(bif.parent.is_some());
    let between = bif.between_daughters[0].degrees;
    assert!((between - 60.0).abs() < 3.0, "angle between daughters {between}");
    for a in &bif.from_parent {
        assert!((a.degrees - 30.0).abs() < 3.0, "angle from parent {}", a.degrees);
    }
    // Each branch's radius, away from its ends and the junction.
    for b in &c.branches {
        let Node::End(e) = (if matches!(b.stop, Node::End(_)) { b.stop } else { b.start }) else { unreachable!() };
        let end = Vec3::from(c.ends[e].position) / scale;
        let k = y.ends.iter().position(|&q| (q - end).length() < 0.5).unwrap();
        let expected = y.radii[k] * scale;
        let mut radii: Vec<f32> = b
            .points
            .iter()
            .zip(&b.inscribed)
            .filter(|(p, _)| {
                let p = Vec3::from(**p) / scale;
                p.length() > 4.0 && (p - y.ends[k]).length() > 2.0
            })
            .map(|(_, r)| *r)
            .collect();
        radii.sort_by(f32::total_cmp);
        assert!(!radii.is_empty());
        let median = radii[radii.len() / 2];
        assert!((median - expected).abs() < 0.03 * expected, "branch to end {k}: radius {median}, expected {expected}");
    }
}

#[test]
fn y_bifurcation_branches_and_angles() {
    check_y(1.0);
}

#[test]
fn y_bifurcation_at_other_scales() {
    check_y(1000.0);
    check_y(0.001);
}

#[test]
fn capped_tube_ends_at_its_flat_caps() {
    // The tube closed with a fan over each end: no boundary, no groups, two flat caps.
    let (r, length) = (1.0, 12.0);
    let open = shapes::straight_tube(r, length);
    let mut positions = open.positions.clone();
    let mut triangles = open.triangles.clone();
    let around = 64u32;
    let rings = positions.len() as u32 / around;
    for (ring, z, flip) in [(0, 0.0, true), (rings - 1, length, false)] {
        let centre = positions.len() as u32;
        positions.push([0.0, 0.0, z]);
        for i in 0..around {
            let (a, b) = (ring * around + i, ring * around + (i + 1) % around);
            triangles.push(if flip { [b, a, centre] } else { [a, b, centre] });
        }
    }
    let mesh = shapes::mesh(positions, triangles);
    let c = compute(&mesh);
    assert_eq!(c.ends.len(), 2, "{:?}", c.ends);
    assert!(c.ends.iter().all(|e| e.kind == EndKind::Cap));
    for e in &c.ends {
        assert!((e.radius - r).abs() < 0.01 * r, "cap radius {}", e.radius);
        let n = Vec3::from(e.normal);
        assert!(n.z.abs() > 0.999, "cap normal {n}");
        // Outward: the cap at z = 0 faces -z.
        assert!(n.z.signum() == (e.position[2] - length / 2.0).signum());
    }
    assert_eq!(c.branches.len(), 1);
    for (p, inscribed, _) in points_away_from_ends(&c, 1.5 * r) {
        assert!(Vec3::new(p.x, p.y, 0.0).length() < 0.02 * r, "point {p} off the axis");
        assert!((inscribed - r).abs() < 0.02 * r);
    }
    // 37.12: near the caps too the line keeps to the axis (it ran 0.26 r off it), and its
    // inscribed sphere is the one a flat cap allows: no larger than the distance to the cap.
    for b in &c.branches {
        for (p, inscribed) in b.points.iter().map(|p| Vec3::from(*p)).zip(&b.inscribed) {
            let off = Vec3::new(p.x, p.y, 0.0).length();
            assert!(off < 0.03 * r, "point {p} near a cap, {off} off the axis");
            let to_cap = p.z.min(length - p.z);
            assert!(*inscribed <= to_cap.min(r) + 0.02 * r, "inscribed {inscribed} at {p}");
        }
    }
}

#[test]
fn radius_field_is_the_distance_to_the_centreline() {
    let (r, length) = (1.5, 12.0);
    let mesh = shapes::straight_tube(r, length);
    let c = compute(&mesh);
    let (radius, branch) = c.vertex_fields(&mesh);
    assert_eq!(radius.len(), mesh.vertex_count());
    let mut checked = 0;
    for (p, (d, b)) in mesh.positions.iter().zip(radius.iter().zip(&branch)) {
        assert_eq!(*b, 0);
        if p[2] > 1.5 * r && p[2] < length - 1.5 * r {
            assert!((d - r).abs() < 0.02 * r, "radius field {d} at {p:?}, r = {r}");
            checked += 1;
        }
    }
    assert!(checked > 100);
}

#[test]
fn holes_in_the_wall_are_capped_not_ends() {
    // A tube with 300 single triangles missing: 300 small boundary loops besides its two ends.
    let (r, length) = (1.0, 12.0);
    let mut mesh = shapes::straight_tube(r, length);
    let n = mesh.triangles.len();
    let mut k = 0;
    mesh.triangles.retain(|_| {
        k += 1;
        !(k % 37 == 0 && k > 64 * 2 * 4 && k < n - 64 * 2 * 4)
    });
    mesh.groups = vec![vena_mesh::Group::new("vessel", 0..mesh.triangles.len() as u32)];
    let c = compute(&mesh);
    assert_eq!(c.ends.len(), 2, "{:?}", c.ends.len());
    assert!(c.warnings.iter().any(|w| w.contains("small hole")), "{:?}", c.warnings);
    assert_eq!(c.branches.len(), 1);
    for (p, inscribed, _) in points_away_from_ends(&c, 1.5 * r) {
        assert!(Vec3::new(p.x, p.y, 0.0).length() < 0.03 * r, "point {p} off the axis");
        assert!((inscribed - r).abs() < 0.03 * r);
    }
}

/// One triangle listed twice on an open end's rim used to lose that end ("the surface encloses no
/// volume"); the same duplicate mid-wall was harmless. Both now give the tube's own centreline.
#[test]
fn a_triangle_listed_twice_on_the_rim_loses_no_end() {
    let tube = shapes::straight_tube(1.0, 12.0);
    let clean = compute(&tube);
    let positions: Vec<Vec3> = tube.positions.iter().map(|p| Vec3::from(*p)).collect();
    let on_rim = |t: &[u32; 3]| t.iter().any(|&v| positions[v as usize].z.abs() < 1e-6);
    let rim = tube.triangles.iter().position(on_rim).expect("a triangle on the rim at z = 0");
    for (k, reversed) in [(rim, false), (rim, true), (tube.triangles.len() / 2, false)] {
        let mut twice = tube.clone();
        let mut t = twice.triangles[k];
        if reversed {
            t.swap(1, 2);
        }
        twice.triangles.push(t);
        if let Some(g) = twice.groups.last_mut() {
            g.triangles.end += 1;
        }
        let c = centrelines(&twice, &Options::default()).unwrap_or_else(|e| panic!("triangle {k} twice: {e}"));
        assert_eq!(c.ends.len(), 2, "triangle {k} twice ({reversed}): {:?}", c.ends);
        let (a, b) = (c.branches[0].length, clean.branches[0].length);
        assert!((a - b).abs() < 0.01 * b, "length {a} against {b}");
        assert!(c.warnings.iter().any(|w| w.contains("listed twice")), "{:?}", c.warnings);
    }
}

/// The least and greatest of `values`.
fn raw_range(values: &[f32]) -> (f32, f32) {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}

/// Checks a branch's statistics against its vessel's radius `r`: within `tolerance` of it (the
/// least only when `min`), said where they are within the part they are taken over.
fn check_statistics(b: &vena_anatomy::Branch, r: f32, tolerance: f32, min: bool, what: &str) {
    let over = b.over.unwrap_or_else(|| panic!("{what}: no statistics"));
    for (name, range) in [("inscribed", b.inscribed_radius), ("equivalent", b.equivalent_radius)] {
        let range = range.unwrap_or_else(|| panic!("{what}: no {name} radius"));
        assert!(!min || (range.min - r).abs() < tolerance * r, "{what}: {name} min {} of r = {r}, {over:?}", range.min);
        assert!((range.max - r).abs() < tolerance * r, "{what}: {name} max {} of r = {r}, {over:?}", range.max);
        assert!((range.mean - r).abs() < 0.03 * r, "{what}: {name} mean {} of r = {r}", range.mean);
        for at in [range.min_at, range.max_at] {
            assert!(at >= over.from && at <= over.to, "{what}: {name} extreme at {at}, outside {over:?}");
        }
    }
}

/// Issue 34: a tube closed by domes. Its line runs into each dome, where the inscribed sphere
/// shrinks to nothing: counted, the branch's least radius would be about 0 (an occlusion).
#[test]
fn radius_statistics_leave_out_the_tips() {
    let (r, length) = (1.0, 12.0);
    let c = compute(&shapes::capsule_tube(r, length, 0.08));
    assert!(c.ends.iter().all(|e| e.kind == EndKind::Tip), "{:?}", c.ends);
    assert_eq!(c.branches.len(), 1);
    let b = &c.branches[0];
    let (raw_min, _) = raw_range(&b.inscribed);
    assert!(raw_min < 0.3 * r, "the line stops short of the domes (raw min {raw_min}): the test shows nothing");
    check_statistics(b, r, 0.05, true, "capsule");
    // The part is the tube less one radius at each end.
    let over = b.over.unwrap();
    assert!((over.from - r).abs() < 0.15 * r && (b.length - over.to - r).abs() < 0.15 * r, "{over:?} of {}", b.length);
}

/// Issue 34: a Y, open and closed by domes. Near the bifurcation the inscribed sphere and the
/// section take in the other vessels: counted, a daughter's greatest radius would be the trunk's
/// and its section would cut through both daughters (an aneurysm). (The open Y's rims are
/// bevelled by the contouring, a voxel and a half inward: its least radii are there, and real.)
#[test]
fn radius_statistics_leave_out_the_bifurcation() {
    for (name, y, min) in [
        ("open", shapes::y_bifurcation(2.0, 1.5, 1.2, 30.0, 12.0, 0.15), false),
        ("closed", shapes::closed_y(2.0, 1.5, 1.2, 30.0, 12.0, 0.15), true),
    ] {
        let c = compute(&y.mesh);
        assert_eq!((c.branches.len(), c.bifurcations.len()), (3, 1), "{name}");
        let mut inflated = 0;
        for b in &c.branches {
            let Node::End(e) = (if matches!(b.stop, Node::End(_)) { b.stop } else { b.start }) else { unreachable!() };
            let end = Vec3::from(c.ends[e].position);
            let k = (0..3).min_by(|&a, &b| (y.ends[a] - end).length().total_cmp(&(y.ends[b] - end).length())).unwrap();
            let r = y.radii[k];
            let (_, raw_max) = raw_range(&b.equivalent);
            if raw_max > 1.2 * r {
                inflated += 1;
            }
            check_statistics(b, r, 0.06, min, &format!("{name} Y, branch to end {k}"));
        }
        assert!(inflated >= 2, "{name}: only {inflated} branches' raw sections are inflated: the test shows nothing");
    }
}

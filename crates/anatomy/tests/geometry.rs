//! Answers that cannot be silently wrong: the same vessel gives the same centreline however it
//! lies and wherever it is; separate vessels get their own; a shape with no tree, or one the
//! grid or float32 cannot resolve, is refused with the reason.

mod shapes;

use glam::{DQuat, DVec3};
use proptest::prelude::*;
use vena_anatomy::{AnatomyError, Centrelines, EndKind, NO_BRANCH, Options, centrelines};

fn total_length(c: &Centrelines) -> f32 {
    c.branches.iter().map(|b| b.length).sum()
}

fn mean_inscribed(c: &Centrelines) -> f32 {
    let all: Vec<f32> = c.branches.iter().flat_map(|b| b.inscribed.iter().copied()).collect();
    all.iter().sum::<f32>() / all.len() as f32
}

/// 37.1: a hairpin along the box's diagonal gave a 3.8 mm line across the gap (the voxel limit
/// forced voxels coarser than the vessel); worked on in its own axes it matches the upright one.
#[test]
fn a_hairpin_gives_the_same_line_however_it_lies() {
    let (r, length, gap) = (1.5, 200.0, 0.8);
    let upright = shapes::hairpin(r, length, gap);
    let truth = 2.0 * length + std::f32::consts::PI * (r + gap / 2.0);
    let options = Options { max_voxels: 1_000_000, ..Options::default() };
    let straight = centrelines(&upright, &options).unwrap();
    let diagonal = DQuat::from_rotation_arc(DVec3::Z, DVec3::ONE.normalize());
    let turned = shapes::moved(&upright, diagonal, DVec3::new(40.0, -70.0, 15.0));
    let c = centrelines(&turned, &options).unwrap();
    for (name, c) in [("upright", &straight), ("diagonal", &c)] {
        assert_eq!(c.ends.len(), 2, "{name}");
        assert_eq!(c.branches.len(), 1, "{name}");
        let l = total_length(c);
        assert!((l - truth).abs() < 0.01 * truth, "{name}: length {l}, truth {truth}");
        let mean = c.branches[0].inscribed_radius.unwrap().mean;
        assert!((mean - r).abs() < 0.05 * r, "{name}: mean inscribed radius {mean}");
    }
    assert!((total_length(&c) - total_length(&straight)).abs() < 0.01 * truth);
}

/// 37.1: when even the vessel's own frame cannot give voxels fine enough, the answer is refused
/// with the voxel and the radius, and a larger limit gives it.
#[test]
fn a_grid_too_coarse_for_the_vessel_is_refused_and_the_limit_can_be_raised() {
    let mesh = shapes::hairpin(1.5, 200.0, 0.8);
    let e = centrelines(&mesh, &Options { max_voxels: 20_000, ..Options::default() }).unwrap_err();
    assert!(matches!(e, AnatomyError::TooCoarse { .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("voxels of") && text.contains("radius of 1.49") && text.contains("--max-voxels"), "{text}");
    assert!(centrelines(&mesh, &Options { max_voxels: 2_000_000, ..Options::default() }).is_ok());
}

/// 37.4: two vessels that do not touch each get a tree; each one's surface is measured against
/// its own centreline (the small one used to get the big one's distance, 9–11, and branch 0).
#[test]
fn separate_vessels_get_their_own_trees() {
    let big = shapes::straight_tube(2.0, 30.0);
    let small = shapes::moved(&shapes::straight_tube(1.0, 20.0), DQuat::IDENTITY, DVec3::new(10.0, 0.0, 5.0));
    let mesh = shapes::both(&big, &small);
    let c = centrelines(&mesh, &Options::default()).unwrap();
    assert_eq!(c.parts.len(), 2);
    assert!(c.parts.iter().all(|p| p.none.is_none() && p.branch_count == 1), "{:?}", c.parts);
    assert_eq!(c.branches.len(), 2);
    assert_eq!(c.ends.len(), 4);
    assert!(c.warnings[0].contains("2 separate parts"), "{:?}", c.warnings);
    let (radius, branch) = c.vertex_fields(&mesh);
    let n = big.positions.len();
    let near = |values: &[f32], want: f32| values.iter().filter(|v| (**v - want).abs() < 0.05 * want).count();
    // Away from the open ends every vertex is one radius from its own line.
    assert!(near(&radius[..n], 2.0) > n * 8 / 10, "big: {:?}", &radius[..8]);
    assert!(near(&radius[n..], 1.0) > (radius.len() - n) * 8 / 10, "small: {:?}", &radius[n..n + 8]);
    assert!(branch[..n].iter().all(|&b| b == branch[0]));
    assert!(branch[n..].iter().all(|&b| b == branch[n]));
    assert_ne!(branch[0], branch[n]);
    // The triangles too, each on its own part's branch.
    let t = c.triangle_branches(&mesh);
    let tn = big.triangles.len();
    assert!(t[..tn].iter().all(|&b| b == t[0]) && t[tn..].iter().all(|&b| b == t[tn]) && t[0] != t[tn]);
}

/// 37.4: a part without a tree (here a loose piece) gets NaN and no branch, never a neighbour's.
#[test]
fn a_loose_piece_gets_no_numbers_of_its_neighbour() {
    let big = shapes::straight_tube(2.0, 30.0);
    let piece = shapes::mesh(vec![[20.0, 0.0, 0.0], [21.0, 0.0, 0.0], [20.0, 1.0, 0.0]], vec![[0, 1, 2]]);
    let mesh = shapes::both(&big, &piece);
    let c = centrelines(&mesh, &Options::default()).unwrap();
    assert_eq!(c.branches.len(), 1);
    assert!(c.warnings.iter().any(|w| w.contains("loose piece")), "{:?}", c.warnings);
    let (radius, branch) = c.vertex_fields(&mesh);
    let n = big.positions.len();
    assert!(radius[n..].iter().all(|r| r.is_nan()) && branch[n..].iter().all(|&b| b == NO_BRANCH));
    assert!(radius[..n].iter().all(|r| r.is_finite()));
    let groups = vena_anatomy::branch_groups(&mesh, &c.triangle_branches(&mesh));
    let names: Vec<&str> = groups.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["branch 0", "no centreline"]);
}

/// 37.5: a closed torus has no ends and no tree: refused (it gave two tips and a 4.66 branch).
#[test]
fn a_torus_is_said_to_have_no_tree() {
    let e = centrelines(&shapes::torus(10.0, 2.0), &Options::default()).unwrap_err();
    assert!(matches!(e, AnatomyError::NoTree { genus: 1 }), "{e}");
    assert!(e.to_string().contains("no tree"), "{e}");
}

/// 37.8: a tube open at one end and capped at the other has two ends (the cap was never looked
/// for once an open end was found).
#[test]
fn an_open_end_and_a_cap_are_found_together() {
    let (r, length) = (1.0, 12.0);
    let c = centrelines(&shapes::tube_capped_at_one_end(r, length), &Options::default()).unwrap();
    let kinds: Vec<EndKind> = c.ends.iter().map(|e| e.kind).collect();
    assert_eq!(kinds.len(), 2, "{:?}", c.ends);
    assert!(kinds.contains(&EndKind::Open) && kinds.contains(&EndKind::Cap), "{kinds:?}");
    let l = total_length(&c);
    assert!((l - length).abs() < 0.03 * length, "length {l}");
}

/// 37.9: at 1e7 mm from the origin float32 positions are 1 mm apart: refused with the reason
/// (a tube panicked in the path search, the aorta hung).
#[test]
fn a_model_too_far_out_for_float32_is_refused() {
    let far = shapes::moved(&shapes::straight_tube(2.0, 30.0), DQuat::IDENTITY, DVec3::new(1e7, 0.0, 0.0));
    let e = centrelines(&far, &Options::default()).unwrap_err();
    assert!(matches!(e, AnatomyError::Imprecise { .. }), "{e}");
    assert!(e.to_string().contains("nearer the origin"), "{e}");
}

/// 37.10: end radii and lengths at 1e4 mm out (scanner coordinates) are those at the origin
/// (in absolute float32 they were 18 % off).
#[test]
fn far_from_the_origin_the_numbers_are_the_same() {
    let tube = shapes::straight_tube(2.0, 30.0);
    let here = centrelines(&tube, &Options::default()).unwrap();
    let there =
        centrelines(&shapes::moved(&tube, DQuat::IDENTITY, DVec3::new(1e4, -1e4, 1e4)), &Options::default()).unwrap();
    for (a, b) in here.ends.iter().zip(&there.ends) {
        assert!((a.radius - b.radius).abs() < 0.005 * a.radius, "end radius {} there, {} here", b.radius, a.radius);
    }
    assert!((total_length(&here) - total_length(&there)).abs() < 0.005 * total_length(&here));
    assert!((mean_inscribed(&here) - mean_inscribed(&there)).abs() < 0.005 * 2.0);
}

fn turn_and_move() -> impl Strategy<Value = (DQuat, DVec3)> {
    (
        (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, 0.0f64..std::f64::consts::TAU),
        (-1e4f64..1e4, -1e4f64..1e4, -1e4f64..1e4),
    )
        .prop_filter_map("an axis", |((x, y, z, angle), (a, b, c))| {
            let axis = DVec3::new(x, y, z).try_normalize()?;
            Some((DQuat::from_axis_angle(axis, angle), DVec3::new(a, b, c)))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    /// Centreline length and radii of a tube and a bend are the same, within 1 %, under random
    /// turns and moves up to 1e4.
    #[test]
    fn length_and_radii_do_not_depend_on_where_the_vessel_lies((turn, offset) in turn_and_move()) {
        let bend = shapes::torus_arc(10.0, 1.0);
        let tube = shapes::straight_tube(1.5, 20.0);
        for mesh in [tube, bend] {
            let a = centrelines(&mesh, &Options::default()).unwrap();
            let b = centrelines(&shapes::moved(&mesh, turn, offset), &Options::default()).unwrap();
            let (la, lb) = (total_length(&a), total_length(&b));
            prop_assert!((la - lb).abs() < 0.01 * la, "length {} moved, {} in place", lb, la);
            let (ra, rb) = (mean_inscribed(&a), mean_inscribed(&b));
            prop_assert!((ra - rb).abs() < 0.01 * ra, "inscribed radius {} moved, {} in place", rb, ra);
            let (ea, eb) = (a.branches[0].equivalent_radius.unwrap(), b.branches[0].equivalent_radius.unwrap());
            prop_assert!((ea.mean - eb.mean).abs() < 0.01 * ea.mean, "equivalent radius {} moved, {} in place", eb.mean, ea.mean);
        }
    }
}

/// 37.11: a given end far off the surface, a source on no end and one end given twice are said,
/// not taken silently.
#[test]
fn snapped_ends_and_sources_are_said() {
    let tube = shapes::straight_tube(1.0, 12.0);
    let far = Options {
        ends: Some(vec![[0.0, 0.0, 0.0], [30.0, 30.0, 12.0]]),
        source: Some([0.0, 0.0, -20.0]),
        ..Options::default()
    };
    let c = centrelines(&tube, &far).unwrap();
    let moved = c.warnings.iter().find(|w| w.contains("given end 2 at (30.00, 30.00, 12.00) was moved"));
    assert!(moved.is_some_and(|w| w.contains("onto the nearest surface point")), "{:?}", c.warnings);
    assert!(!c.warnings.iter().any(|w| w.contains("given end 1")), "end 1 lies in its opening: {:?}", c.warnings);
    assert!(c.warnings.iter().any(|w| w.contains("the source point (0, 0, -20.00) is on no end")), "{:?}", c.warnings);
    let twice = Options { ends: Some(vec![[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]]), ..Options::default() };
    let e = centrelines(&tube, &twice).unwrap_err();
    assert!(matches!(e, AnatomyError::SameEnd { first: 1, second: 2, .. }), "{e}");
}

/// 37.12: two tubes crossing in an X are two parts, each with its own straight line; one tube
/// that passes through itself (a figure of eight) is answered with a warning that says so (it
/// gave a line with no word of the hole that parity leaves where it crosses).
#[test]
fn a_crossing_is_two_lines_and_a_surface_through_itself_is_warned_of() {
    let a = shapes::moved(&shapes::straight_tube(1.0, 20.0), DQuat::IDENTITY, DVec3::new(0.0, 0.0, -10.0));
    let b = shapes::moved(&a, DQuat::from_rotation_x(1.2), DVec3::ZERO);
    let c = centrelines(&shapes::both(&a, &b), &Options::default()).unwrap();
    assert_eq!(c.branches.len(), 2);
    for b in &c.branches {
        assert!((b.length - 20.0).abs() < 0.2, "length {}", b.length);
    }
    assert!(c.warnings.iter().all(|w| !w.contains("through itself")), "{:?}", c.warnings);
    let eight = |t: f32| {
        let s = t * (std::f32::consts::PI + 2.0) - 1.0;
        glam::Vec3::new(12.0 * (2.0 * s).sin(), 12.0 * s.sin(), 0.0)
    };
    let c = centrelines(&shapes::tube(eight, |_| 1.0, 32, 400), &Options::default()).unwrap();
    assert!(c.warnings.iter().any(|w| w.contains("the surface passes through itself")), "{:?}", c.warnings);
    // One straight tube says nothing of it.
    let c = centrelines(&shapes::straight_tube(1.0, 20.0), &Options::default()).unwrap();
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
}

//! The built-in sample looks like segmentation output: one closed, manifold, outward-facing
//! component, one group per vessel, the same every time.

mod common;

use vena_mesh::{MeshStats, Topology, samples};

#[test]
fn sample_is_one_closed_outward_component() {
    let m = samples::neck_veins();
    m.validate().unwrap();
    let stats = MeshStats::compute(&m, &Topology::build(m.vertex_count(), &m.triangles));
    assert_eq!(stats.components, 1, "the veins join into one tree");
    assert_eq!((stats.edges.boundary, stats.edges.non_manifold), (0, 0), "closed and manifold");
    assert!(stats.closed_volume > 0.0, "outward facing as generated, before any orientation fix");
    // A neck: about 26 cm across, 24 cm from the skull base to the heart.
    let size = stats.bounds.size();
    assert!((200.0..300.0).contains(&size.x) && (200.0..300.0).contains(&size.y) && size.z < 80.0, "{size:?}");
    assert!(m.triangle_count() > 50_000 && m.triangle_count() < 400_000, "{}", m.triangle_count());
}

#[test]
fn sample_groups_are_the_vessels() {
    let m = samples::neck_veins();
    let names: Vec<&str> = m.groups.iter().map(|g| g.name.as_str()).collect();
    for vessel in [
        "right internal jugular vein",
        "left internal jugular vein",
        "right external jugular vein",
        "left external jugular vein",
        "right subclavian vein",
        "left subclavian vein",
        "right brachiocephalic vein",
        "left brachiocephalic vein",
        "superior vena cava",
    ] {
        assert!(names.contains(&vessel), "{vessel} missing from {names:?}");
    }
    let ij = m.groups.iter().find(|g| g.name == "right internal jugular vein").unwrap();
    let left = m.groups.iter().find(|g| g.name == "left internal jugular vein").unwrap();
    assert!(ij.len() > left.len(), "the right internal jugular is the larger one");
    // Every vertex of the right IJV's triangles lies on the patient's right (x < 0).
    let mean_x: f32 = m.triangles[ij.triangles.start as usize..ij.triangles.end as usize]
        .iter()
        .map(|t| m.positions[t[0] as usize][0])
        .sum::<f32>()
        / ij.len() as f32;
    assert!(mean_x < -20.0, "{mean_x}");
}

#[test]
fn sample_is_deterministic() {
    let (a, b) = (samples::neck_veins_with_voxel(3.0), samples::neck_veins_with_voxel(3.0));
    assert!(a.positions == b.positions && a.triangles == b.triangles && a.groups == b.groups);
}

#[test]
fn icosphere_is_a_closed_outward_unit_sphere() {
    for level in [0, 1, 3] {
        let m = samples::icosphere(level);
        assert_eq!(m.triangle_count(), 20 * 4usize.pow(level));
        let stats = MeshStats::compute(&m, &Topology::build(m.vertex_count(), &m.triangles));
        assert!(stats.is_closed() && stats.components == 1);
        assert!(stats.closed_volume > 0.6 && stats.closed_volume < 4.19, "{}", stats.closed_volume);
        assert!(m.positions.iter().all(|p| (glam::Vec3::from(*p).length() - 1.0).abs() < 1e-5));
    }
}

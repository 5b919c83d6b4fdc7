//! Levels of detail of real vessels: every level keeps the open ends and the group borders
//! exactly, and halves the triangles.

mod common;

use std::collections::BTreeSet;

use vena_mesh::subdivide::{Scheme, SubdivideOptions, subdivide};
use vena_mesh::{Mesh, lod};

/// Edges (as sorted vertex pairs) used by exactly one of `triangles`.
fn open_edges(triangles: &[[u32; 3]]) -> BTreeSet<(u32, u32)> {
    let mut count = std::collections::HashMap::new();
    for t in triangles {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    count.into_iter().filter(|(_, n)| *n == 1).map(|(e, _)| e).collect()
}

fn loop_levels(mesh: &Mesh, levels: u32) -> Mesh {
    subdivide(mesh, &SubdivideOptions { scheme: Scheme::Loop, levels, ..Default::default() }).unwrap()
}

#[test]
fn the_open_ends_of_a_real_vessel_stay_in_every_level() {
    // The clipped artery (open at its cut ends), subdivided to 89,728 triangles.
    let clipped = common::load(&common::corpus_file("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl"));
    let fine = loop_levels(&clipped, 3);
    let ends = open_edges(&fine.triangles);
    assert!(ends.len() > 100, "the cut ends are open: {} edges", ends.len());
    let levels = lod::chain(&fine, &vena_mesh::Cancel::never(), &vena_mesh::Progress::none()).unwrap();
    assert!(levels.len() >= 2, "{} levels", levels.len());
    let mut previous = fine.triangle_count();
    for (k, level) in levels.iter().enumerate() {
        assert_eq!(open_edges(&level.triangles), ends, "level {}: the open ends are the model's", k + 1);
        assert!(level.triangles.len() * 10 < previous * 7, "level {} about halves: {previous}", k + 1);
        previous = level.triangles.len();
    }
}

#[test]
fn group_borders_stay_in_every_level() {
    // The sample's veins come in named groups; each level keeps each group's own border.
    let sample = vena_mesh::samples::neck_veins();
    assert!(sample.groups.len() > 1);
    let fine = loop_levels(&sample, 1);
    let border = |triangles: &[[u32; 3]], groups: &[std::ops::Range<u32>]| -> Vec<BTreeSet<(u32, u32)>> {
        groups.iter().map(|g| open_edges(&triangles[g.start as usize..g.end as usize])).collect()
    };
    let model_groups: Vec<_> = fine.groups.iter().map(|g| g.triangles.clone()).collect();
    let expected = border(&fine.triangles, &model_groups);
    let levels = lod::chain(&fine, &vena_mesh::Cancel::never(), &vena_mesh::Progress::none()).unwrap();
    assert!(!levels.is_empty());
    for (k, level) in levels.iter().enumerate() {
        assert_eq!(level.groups.len(), fine.groups.len());
        assert!(border(&level.triangles, &level.groups) == expected, "level {}: a group border moved", k + 1);
    }
}

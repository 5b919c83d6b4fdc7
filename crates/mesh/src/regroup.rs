//! Groups made from something else than the file: the connected parts, or any label per triangle
//! (the branches of the centrelines). A group is a contiguous run of triangles, so regrouping
//! sorts the triangles by their new label (stably, cell data along) and remembers where each came
//! from, so that the file's own groups and order can come back exactly.

use crate::mesh::{Group, Mesh};
use crate::topology::Components;

/// A label per triangle and the name of each label; labels without triangles make no group.
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    pub labels: Vec<u32>,
    pub names: Vec<String>,
}

impl Labels {
    /// The connected parts (triangles sharing a vertex), largest first: "part 1", "part 2", ….
    pub fn parts(mesh: &Mesh) -> Labels {
        let components = Components::compute(mesh.positions.len(), &mesh.triangles);
        let sizes = components.sizes();
        let mut by_size: Vec<u32> = (0..components.count).collect();
        by_size.sort_by_key(|&c| std::cmp::Reverse(sizes[c as usize]));
        let mut rank = vec![0u32; by_size.len()];
        for (r, &c) in by_size.iter().enumerate() {
            rank[c as usize] = r as u32;
        }
        Labels {
            labels: components.triangle_labels.iter().map(|&c| rank[c as usize]).collect(),
            names: (1..=by_size.len()).map(|k| format!("part {k}")).collect(),
        }
    }

    /// One group per label value, named `prefix` and the value: "branch 0", "branch 1", ….
    pub fn numbered(labels: Vec<u32>, prefix: &str) -> Labels {
        let count = labels.iter().max().map_or(0, |&m| m as usize + 1);
        Labels { labels, names: (0..count).map(|k| format!("{prefix} {k}")).collect() }
    }
}

/// `mesh` with its triangles sorted by `labels` (file order within a label) and one group per
/// label that has triangles, and for each new triangle the index it had in `mesh`.
pub fn apply(mesh: &Mesh, labels: &Labels) -> (Mesh, Vec<u32>) {
    assert_eq!(labels.labels.len(), mesh.triangles.len(), "a label per triangle");
    let count = labels.names.len().max(labels.labels.iter().max().map_or(0, |&m| m as usize + 1));
    let mut starts = vec![0u32; count + 1];
    for &l in &labels.labels {
        starts[l as usize + 1] += 1;
    }
    for k in 0..count {
        starts[k + 1] += starts[k];
    }
    let mut next = starts.clone();
    let mut order = vec![0u32; mesh.triangles.len()];
    for (t, &l) in labels.labels.iter().enumerate() {
        order[next[l as usize] as usize] = t as u32;
        next[l as usize] += 1;
    }
    let groups = (0..count)
        .filter(|&k| starts[k] < starts[k + 1])
        .map(|k| {
            let name = labels.names.get(k).cloned().unwrap_or_else(|| format!("Group {k}"));
            Group::new(name, starts[k]..starts[k + 1])
        })
        .collect();
    (reordered(mesh, &order, groups), order)
}

/// `mesh` with its triangles back in the order they had when `order` (each triangle's index
/// then) was taken, and `groups` (the groups of that time).
pub fn restore(mesh: &Mesh, order: &[u32], groups: Vec<Group>) -> Mesh {
    assert_eq!(order.len(), mesh.triangles.len(), "an original index per triangle");
    let mut back = vec![0u32; order.len()];
    for (now, &then) in order.iter().enumerate() {
        back[then as usize] = now as u32;
    }
    reordered(mesh, &back, groups)
}

/// The triangles (and cell data) of `mesh` in `order`, with `groups`.
fn reordered(mesh: &Mesh, order: &[u32], groups: Vec<Group>) -> Mesh {
    let mut out = mesh.clone();
    out.triangles = order.iter().map(|&t| mesh.triangles[t as usize]).collect();
    for (a, from) in out.cell_data.iter_mut().zip(&mesh.cell_data) {
        let c = from.components;
        a.values = order.iter().flat_map(|&t| &from.values[t as usize * c..(t as usize + 1) * c]).copied().collect();
    }
    out.groups = groups;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::PointArray;

    /// Three separate triangles, interleaved: a small one between two halves of a large part.
    fn pieces() -> Mesh {
        let mut positions = Vec::new();
        for k in 0..3 {
            let x = k as f32 * 10.0;
            positions.extend([[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x, 1.0, 0.0], [x + 1.0, 1.0, 0.0]]);
        }
        let triangles = vec![[0, 1, 2], [4, 5, 6], [1, 3, 2], [8, 9, 10], [9, 11, 10]];
        Mesh {
            positions,
            triangles,
            groups: vec![Group::new("a", 0..2), Group::new("b", 2..5)],
            cell_data: vec![PointArray {
                name: "Id".into(),
                components: 2,
                values: (0..5).flat_map(|t| [t as f32, -(t as f32)]).collect(),
            }],
            ..Mesh::default()
        }
    }

    #[test]
    fn parts_are_largest_first_and_contiguous() {
        let mesh = pieces();
        let parts = Labels::parts(&mesh);
        // Parts: {0, 2} (2 triangles), {1} (1), {3, 4} (2): the first of two equal sizes first.
        assert_eq!(parts.labels, vec![0, 2, 0, 1, 1]);
        let (regrouped, order) = apply(&mesh, &parts);
        assert_eq!(order, vec![0, 2, 3, 4, 1]);
        let names: Vec<(&str, std::ops::Range<u32>)> =
            regrouped.groups.iter().map(|g| (g.name.as_str(), g.triangles.clone())).collect();
        assert_eq!(names, vec![("part 1", 0..2), ("part 2", 2..4), ("part 3", 4..5)]);
        assert_eq!(regrouped.triangles[4], mesh.triangles[1]);
        assert_eq!(&regrouped.cell_data[0].values[8..10], &[1.0, -1.0]);
        regrouped.validate().unwrap();
    }

    #[test]
    fn restore_gives_the_file_back_exactly() {
        let mesh = pieces();
        let (by_branch, order) = apply(&mesh, &Labels::numbered(vec![3, 0, 3, 1, 0], "branch"));
        let names: Vec<&str> = by_branch.groups.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, vec!["branch 0", "branch 1", "branch 3"], "no group for the label without triangles");
        // Regrouped again from the regrouped mesh: the original indices compose.
        let (parts, again) = apply(&by_branch, &Labels::parts(&by_branch));
        let original: Vec<u32> = again.iter().map(|&t| order[t as usize]).collect();
        let back = restore(&parts, &original, mesh.groups.clone());
        assert_eq!(back, mesh);
    }
}

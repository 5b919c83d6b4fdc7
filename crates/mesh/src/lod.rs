//! Levels of detail, so that a large model can be drawn at full visual quality with fewer
//! triangles: a chain of simplifications by meshoptimizer's edge-collapse simplifier (the `meshopt`
//! crate), each a list of triangles over the model's own vertices, with how far (in model units)
//! it may depart from the model. A renderer picks, per picture, the coarsest level whose error
//! projects to at most half a pixel. Open boundaries (the cut ends of vessels) and the borders
//! between groups are locked, so they stay exactly where they are.

use crate::mesh::Mesh;

/// One level: the triangles (indices into the model's vertices, each group's after the previous
/// group's, as in the model) and the geometric error it may show, in model units.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub triangles: Vec<[u32; 3]>,
    /// Each group's run of `triangles`, in the model's order of groups.
    pub groups: Vec<std::ops::Range<u32>>,
    pub error: f32,
}

/// Below this many triangles a model draws fast enough in full, and gets no levels.
pub const SMALLEST: usize = 20_000;

/// The levels of `mesh`, finest first, each about half the triangles of the one before, down to
/// [`SMALLEST`] triangles or until the locked borders stop the simplifier from halving. `progress`
/// gets the fraction done (stage "Making levels of detail"); `None` when `cancel` was raised.
/// The stage levels of detail report.
pub const STAGE: &str = "Making levels of detail";

pub fn chain(mesh: &Mesh, cancel: &crate::Cancel, progress: &crate::Progress) -> Option<Vec<Level>> {
    let positions: &[u8] = bytemuck::cast_slice(&mesh.positions);
    let Ok(vertices) = meshopt::VertexDataAdapter::new(positions, 12, 0) else { return Some(Vec::new()) };
    let several = mesh.groups.len() > 1;
    // Each group alone: a group's border is then a border of what is simplified, and is locked.
    let mut options = meshopt::SimplifyOptions::LockBorder | meshopt::SimplifyOptions::ErrorAbsolute;
    if several {
        options |= meshopt::SimplifyOptions::Sparse;
    }
    let groups: Vec<std::ops::Range<usize>> = if mesh.groups.is_empty() {
        std::iter::once(0..mesh.triangles.len()).collect()
    } else {
        mesh.groups.iter().map(|g| g.triangles.start as usize..g.triangles.end as usize).collect()
    };
    let mut current: Vec<Vec<u32>> =
        groups.iter().map(|r| bytemuck::cast_slice::<[u32; 3], u32>(&mesh.triangles[r.clone()]).to_vec()).collect();
    let extent = mesh.bounds().size().max_element().max(f32::MIN_POSITIVE);
    let total = mesh.triangles.len();
    let mut levels: Vec<Level> = Vec::new();
    let mut error = 0.0f32;
    // The work of the whole chain is about twice that of its first level.
    let mut done = 0.0f32;
    while current.iter().map(Vec::len).sum::<usize>() / 3 >= 2 * SMALLEST {
        let before: usize = current.iter().map(Vec::len).sum();
        let mut step_error = 0.0f32;
        let mut next = Vec::with_capacity(current.len());
        for indices in &current {
            if cancel.is_cancelled() {
                return None;
            }
            let target = (indices.len() / 6) * 3;
            let mut e = 0.0f32;
            let simplified = meshopt::simplify(indices, &vertices, target, extent, options, Some(&mut e));
            step_error = step_error.max(e);
            done += indices.len() as f32 / (6 * total) as f32;
            progress.report(STAGE, done);
            next.push(simplified);
        }
        let after: usize = next.iter().map(Vec::len).sum();
        if after == 0 || after * 10 > before * 9 {
            break;
        }
        // Each level is made from the one before: its departure from the model is at most the
        // sum of the steps'.
        error += step_error;
        let triangles: Vec<[u32; 3]> =
            next.iter().flat_map(|i| bytemuck::cast_slice::<u32, [u32; 3]>(i).iter().copied()).collect();
        let mut start = 0u32;
        let groups = next
            .iter()
            .map(|i| {
                let run = start..start + (i.len() / 3) as u32;
                start = run.end;
                run
            })
            .collect();
        levels.push(Level { triangles, groups, error });
        current = next;
    }
    progress.report(STAGE, 1.0);
    Some(levels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fine_sphere_gets_halving_levels_with_growing_small_errors() {
        let sphere = crate::samples::icosphere(7); // 327,680 triangles
        let levels = chain(&sphere, &crate::Cancel::never(), &crate::Progress::none()).unwrap();
        assert!(levels.len() >= 3, "{} levels", levels.len());
        let mut previous = sphere.triangle_count();
        for l in &levels {
            let n = l.triangles.len();
            assert!(n * 10 < previous * 6 && n * 10 > previous * 3, "about half: {previous} → {n}");
            assert!(l.triangles.iter().flatten().all(|&v| (v as usize) < sphere.vertex_count()));
            previous = n;
        }
        assert!(levels.windows(2).all(|w| w[0].error <= w[1].error), "coarser levels may depart further");
        // A unit sphere: every kept vertex is on it, and the error is a small part of its radius.
        assert!(levels.last().unwrap().error < 0.05, "{}", levels.last().unwrap().error);
        assert!(levels.last().unwrap().triangles.len() >= SMALLEST);
    }

    #[test]
    fn small_models_get_none_and_cancelling_stops() {
        let small = crate::samples::icosphere(4); // 5,120 triangles
        assert!(chain(&small, &crate::Cancel::never(), &crate::Progress::none()).unwrap().is_empty());
        let stop = crate::Cancel::new();
        stop.cancel();
        assert!(chain(&crate::samples::icosphere(6), &stop, &crate::Progress::none()).is_none());
    }
}

//! Iso-surfaces of a sampled scalar field: marching tetrahedra (six per cube, Kuhn's split), which,
//! unlike marching-cubes tables, cannot produce holes or non-manifold edges in ambiguous cells. The
//! built-in sample is contoured with it, and so are the analytic vessels of the anatomy tests.

use std::collections::HashMap;

use glam::Vec3;

/// The surface `value = 0` of a field sampled at `origin + (x, y, z) * voxel` (x fastest), with
/// negative values inside: vertices on grid edges (shared, so the surface is closed where the field
/// is negative only away from the grid's faces) and triangles facing outward.
pub fn marching_tetrahedra(
    values: &[f32],
    dims: [usize; 3],
    origin: Vec3,
    voxel: f32,
) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let grid = Grid { values, dims, origin, voxel };
    grid.contour()
}

struct Grid<'a> {
    values: &'a [f32],
    dims: [usize; 3],
    origin: Vec3,
    voxel: f32,
}

impl Grid<'_> {
    fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    fn contour(&self) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        const CORNERS: [[usize; 3]; 8] =
            [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];
        // Kuhn's six tetrahedra: paths 000 → 111 stepping one axis at a time.
        const TETS: [[usize; 4]; 6] =
            [[0, 1, 2, 6], [0, 1, 5, 6], [0, 4, 5, 6], [0, 4, 7, 6], [0, 3, 7, 6], [0, 3, 2, 6]];
        let mut positions: Vec<[f32; 3]> = Vec::new();
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        let mut edges: HashMap<(usize, usize), u32> = HashMap::new();
        let [nx, ny, nz] = self.dims;
        if nx < 2 || ny < 2 || nz < 2 || self.values.len() < nx * ny * nz {
            return (positions, triangles);
        }
        for z in 0..nz - 1 {
            for y in 0..ny - 1 {
                for x in 0..nx - 1 {
                    let ids = CORNERS.map(|c| self.index(x + c[0], y + c[1], z + c[2]));
                    let inside = ids.map(|i| self.values[i] < 0.0);
                    if inside.iter().all(|&b| b) || inside.iter().all(|&b| !b) {
                        continue;
                    }
                    for tet in TETS {
                        let v = tet.map(|k| ids[k]);
                        let ins: Vec<usize> = v.iter().copied().filter(|&i| self.values[i] < 0.0).collect();
                        let outs: Vec<usize> = v.iter().copied().filter(|&i| self.values[i] >= 0.0).collect();
                        let mut vertex = |a: usize, b: usize| self.edge_vertex(a, b, &mut edges, &mut positions);
                        let polygon: Vec<u32> = match (ins.len(), outs.len()) {
                            (1, 3) => outs.iter().map(|&o| vertex(ins[0], o)).collect(),
                            (3, 1) => ins.iter().map(|&i| vertex(i, outs[0])).collect(),
                            (2, 2) => vec![
                                vertex(ins[0], outs[0]),
                                vertex(ins[0], outs[1]),
                                vertex(ins[1], outs[1]),
                                vertex(ins[1], outs[0]),
                            ],
                            _ => continue,
                        };
                        let centre = |s: &[usize]| s.iter().map(|&i| self.grid_point(i)).sum::<Vec3>() / s.len() as f32;
                        let outward = centre(&outs) - centre(&ins);
                        for k in 1..polygon.len() - 1 {
                            let mut t = [polygon[0], polygon[k], polygon[k + 1]];
                            let p = t.map(|i| Vec3::from(positions[i as usize]));
                            if (p[1] - p[0]).cross(p[2] - p[0]).dot(outward) < 0.0 {
                                t.swap(1, 2);
                            }
                            triangles.push(t);
                        }
                    }
                }
            }
        }
        (positions, triangles)
    }

    fn grid_point(&self, i: usize) -> Vec3 {
        let x = i % self.dims[0];
        let y = (i / self.dims[0]) % self.dims[1];
        let z = i / (self.dims[0] * self.dims[1]);
        self.origin + Vec3::new(x as f32, y as f32, z as f32) * self.voxel
    }

    fn edge_vertex(
        &self,
        inside: usize,
        outside: usize,
        edges: &mut HashMap<(usize, usize), u32>,
        positions: &mut Vec<[f32; 3]>,
    ) -> u32 {
        let key = (inside.min(outside), inside.max(outside));
        *edges.entry(key).or_insert_with(|| {
            let (a, b) = (self.values[inside], self.values[outside]);
            // Clamped away from the corners so that no triangle degenerates to a sliver.
            let t = (a / (a - b)).clamp(0.05, 0.95);
            let p = self.grid_point(inside).lerp(self.grid_point(outside), t);
            positions.push(p.to_array());
            positions.len() as u32 - 1
        })
    }
}

//! The in-memory triangle mesh every reader produces and every later stage consumes.

use std::ops::Range;

use glam::Vec3;

use crate::warning::Warning;

/// A triangle mesh: shared vertices, `u32` triangles, named groups and what the reader noticed.
///
/// Invariants kept by every reader and operation in this crate:
/// - every index in `triangles` is `< positions.len()`, and every position is finite;
/// - `normals` and `colours`, when present, have one entry per position;
/// - `groups` are non-empty, contiguous, in order and together cover `0..triangles.len()`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// Per-vertex unit normals (or zero where undefined, e.g. isolated vertices).
    pub normals: Option<Vec<[f32; 3]>>,
    /// Per-vertex linear RGB in 0..=1, when the file carries vertex colours.
    pub colours: Option<Vec<[f32; 3]>>,
    pub groups: Vec<Group>,
    /// The file's values per vertex (simulation results, wall thickness, labels), in file order.
    pub point_data: Vec<PointArray>,
    /// The file's values per triangle (a polygon's go to each of its triangles): face ids,
    /// SimVascular's `ModelFaceID`, results per cell.
    pub cell_data: Vec<PointArray>,
    /// What the reader fixed, skipped or could not use; shown to the user, never fatal.
    pub warnings: Vec<Warning>,
}

/// A named array of values per vertex (or, as cell data, per triangle), `components` each (1 for
/// a scalar, 3 for a vector).
#[derive(Debug, Clone, PartialEq)]
pub struct PointArray {
    pub name: String,
    pub components: usize,
    /// `components` values per vertex, vertex after vertex.
    pub values: Vec<f32>,
}

impl PointArray {
    /// One component per vertex.
    pub fn component(&self, c: usize) -> Vec<f32> {
        self.values.chunks_exact(self.components.max(1)).map(|v| v.get(c).copied().unwrap_or(f32::NAN)).collect()
    }

    /// The length of each vertex's vector (the value itself for a scalar).
    pub fn magnitude(&self) -> Vec<f32> {
        self.values.chunks_exact(self.components.max(1)).map(|v| v.iter().map(|x| x * x).sum::<f32>().sqrt()).collect()
    }

    /// The least and greatest finite value of any component, if any is finite.
    pub fn range(&self) -> Option<[f32; 2]> {
        let finite = self.values.iter().copied().filter(|v| v.is_finite());
        finite.fold(None, |r: Option<[f32; 2]>, v| Some(r.map_or([v, v], |[lo, hi]| [lo.min(v), hi.max(v)])))
    }
}

/// A named run of triangles: an OBJ `g`/`o`/`usemtl` section, a PLY/VTK part, a vessel of the sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub name: String,
    /// The OBJ material (`usemtl`) the group's faces use, if any.
    pub material: Option<String>,
    /// The material's diffuse colour (`Kd` in the .mtl), when it could be read.
    pub colour: Option<[f32; 3]>,
    pub triangles: Range<u32>,
}

impl Group {
    pub fn new(name: impl Into<String>, triangles: Range<u32>) -> Self {
        Self { name: name.into(), material: None, colour: None, triangles }
    }

    pub fn len(&self) -> usize {
        (self.triangles.end - self.triangles.start) as usize
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}

/// An axis-aligned box; `min > max` on every axis when empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    pub const EMPTY: Self = Self { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }

    pub fn include(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn union(self, other: Self) -> Self {
        Self { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    pub fn center(&self) -> Vec3 {
        if self.is_empty() { Vec3::ZERO } else { (self.min + self.max) * 0.5 }
    }

    pub fn size(&self) -> Vec3 {
        if self.is_empty() { Vec3::ZERO } else { self.max - self.min }
    }

    /// The sphere around the box (SPEC §1.5 frames the camera on it): centre and half diagonal.
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        (self.center(), self.size().length() * 0.5)
    }
}

impl Mesh {
    /// The most triangles a mesh may have: half-edges are numbered `3t + i` in `u32` with the
    /// two highest values kept as sentinels (topology.rs), and the GPU's index count is `3t` in
    /// `u32`. Every reader and subdivision refuses more, with a clear error, instead of wrapping.
    pub const MAX_TRIANGLES: usize = ((u32::MAX - 1) / 3) as usize;

    /// The most vertices a mesh may have: indices are `u32`.
    pub const MAX_VERTICES: usize = u32::MAX as usize;

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Bounds of the vertices that triangles use (isolated vertices do not widen the frame).
    pub fn bounds(&self) -> Bounds {
        use rayon::prelude::*;
        if self.triangles.is_empty() {
            return Bounds::EMPTY;
        }
        self.triangles
            .par_chunks(16 * 1024)
            .map(|chunk| {
                let mut b = Bounds::EMPTY;
                for t in chunk {
                    for &i in t {
                        b.include(Vec3::from(self.positions[i as usize]));
                    }
                }
                b
            })
            .reduce(|| Bounds::EMPTY, Bounds::union)
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        area_of(&self.positions, &self.triangles)
    }

    /// `(b - a) × (c - a)` for triangle `t`: twice its area, along its front-facing normal.
    pub fn triangle_cross(&self, t: &[u32; 3]) -> Vec3 {
        triangle_cross(&self.positions, t)
    }

    /// Checks the invariants documented on [`Mesh`]; readers call it before returning, tests call it always.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.positions.len();
        if let Some(bad) = self.triangles.iter().position(|t| t.iter().any(|&i| i as usize >= n)) {
            return Err(format!("triangle {bad} refers to a vertex past the {n} vertices"));
        }
        if let Some(bad) = self.positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(format!("vertex {bad} has a non-finite coordinate"));
        }
        if self.triangles.len() > Self::MAX_TRIANGLES {
            return Err(format!(
                "{} triangles, more than the {} a mesh may have",
                self.triangles.len(),
                Self::MAX_TRIANGLES
            ));
        }
        if let Some(bad) =
            self.colours.as_ref().and_then(|c| c.iter().position(|c| !c.iter().all(|x| (0.0..=1.0).contains(x))))
        {
            return Err(format!("vertex {bad} has a colour component that is not a number from 0 to 1"));
        }
        for a in &self.cell_data {
            if a.components == 0 || a.values.len() != a.components * self.triangles.len() {
                return Err(format!(
                    "cell data '{}' has {} values for {} triangles of {} components",
                    a.name,
                    a.values.len(),
                    self.triangles.len(),
                    a.components
                ));
            }
        }
        for a in &self.point_data {
            if a.components == 0 || a.values.len() != a.components * n {
                return Err(format!(
                    "point data '{}' has {} values for {n} vertices of {} components",
                    a.name,
                    a.values.len(),
                    a.components
                ));
            }
        }
        for (what, attr) in [("normals", &self.normals), ("colors", &self.colours)] {
            if let Some(a) = attr
                && a.len() != n
            {
                return Err(format!("{} {what} for {n} vertices", a.len()));
            }
        }
        let mut next = 0u32;
        for g in &self.groups {
            if g.triangles.start != next || g.triangles.is_empty() {
                return Err(format!("group '{}' covers {:?}, expected to start at {next}", g.name, g.triangles));
            }
            next = g.triangles.end;
        }
        if next as usize != self.triangles.len() {
            return Err(format!("groups cover {next} of {} triangles", self.triangles.len()));
        }
        Ok(())
    }

    /// The group each triangle belongs to, by index into `groups`.
    pub fn group_of_triangle(&self, triangle: u32) -> Option<usize> {
        let i = self.groups.partition_point(|g| g.triangles.end <= triangle);
        (i < self.groups.len()).then_some(i)
    }
}

/// [`Mesh::area`] of triangles not yet made a mesh (a load's, while it orients them).
pub(crate) fn area_of(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> f64 {
    use rayon::prelude::*;
    triangles
        .par_chunks(16 * 1024)
        .map(|chunk| chunk.iter().map(|t| f64::from(triangle_cross(positions, t).length()) * 0.5).sum::<f64>())
        .sum()
}

fn triangle_cross(positions: &[[f32; 3]], t: &[u32; 3]) -> Vec3 {
    let a = Vec3::from(positions[t[0] as usize]);
    let b = Vec3::from(positions[t[1] as usize]);
    let c = Vec3::from(positions[t[2] as usize]);
    (b - a).cross(c - a)
}

//! Which surface a picture shows, on the CPU: the kept side of the clipping plane, outside the
//! hidden and fully transparent groups, nothing of a model of opacity 0. Picking (`vena pick`, the
//! viewer's clicks, whether a mark is hidden) goes through it, so the point picked is the point
//! drawn.

use glam::Vec3;

use crate::RenderOptions;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct VisibleSurface {
    /// The clipping plane's equation (n, −n·p), positive on the kept side.
    pub clip: Option<[f32; 4]>,
    /// The triangles not drawn, as their groups' ranges.
    pub hidden: Vec<std::ops::Range<u32>>,
    /// The whole model is invisible (opacity 0).
    pub nothing: bool,
}

impl VisibleSurface {
    /// What `options` show of `mesh`.
    pub fn of(mesh: &vena_mesh::Mesh, options: &RenderOptions) -> VisibleSurface {
        let hidden = mesh
            .groups
            .iter()
            .zip(&options.groups)
            .filter(|(_, s)| !s.visible || s.opacity <= 0.0)
            .map(|(g, _)| g.triangles.clone())
            .collect();
        VisibleSurface { clip: options.clip.map(|c| c.equation()), hidden, nothing: options.opacity <= 0.0 }
    }

    /// Whether `triangle` is drawn at `p` (model coordinates).
    pub fn shows(&self, triangle: u32, p: Vec3) -> bool {
        !self.nothing
            && self.clip.is_none_or(|[a, b, c, d]| a * p.x + b * p.y + c * p.z + d >= 0.0)
            && !self.hidden.iter().any(|r| r.contains(&triangle))
    }
}

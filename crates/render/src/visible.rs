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

    /// Why nothing of `mesh` is drawn, if nothing is: a picture of only the background is
    /// then said to be one, not passed off as the model.
    pub fn nothing_shown(&self, mesh: &vena_mesh::Mesh) -> Option<&'static str> {
        if self.nothing {
            return Some("the model's opacity is 0");
        }
        let kept = |p: &[f32; 3]| self.clip.is_none_or(|[a, b, c, d]| a * p[0] + b * p[1] + c * p[2] + d >= 0.0);
        let shown = mesh.triangles.iter().enumerate().any(|(t, tri)| {
            !self.hidden.iter().any(|r| r.contains(&(t as u32)))
                && tri.iter().any(|&v| kept(&mesh.positions[v as usize]))
        });
        match shown {
            true => None,
            false
                if mesh
                    .triangles
                    .iter()
                    .enumerate()
                    .all(|(t, _)| self.hidden.iter().any(|r| r.contains(&(t as u32)))) =>
            {
                Some("every group is hidden or fully transparent")
            }
            false => Some("the clipping plane keeps none of the model"),
        }
    }

    /// Whether `triangle` is drawn at `p` (model coordinates).
    pub fn shows(&self, triangle: u32, p: Vec3) -> bool {
        !self.nothing
            && self.clip.is_none_or(|[a, b, c, d]| a * p.x + b * p.y + c * p.z + d >= 0.0)
            && !self.hidden.iter().any(|r| r.contains(&triangle))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_picture_of_nothing_says_why() {
        let mesh = vena_mesh::Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
            groups: vec![vena_mesh::Group::new("g", 0..1)],
            ..Default::default()
        };
        let all = VisibleSurface::default();
        assert_eq!(all.nothing_shown(&mesh), None);
        let away = VisibleSurface { clip: Some([0.0, 0.0, 1.0, -5.0]), ..Default::default() };
        assert_eq!(away.nothing_shown(&mesh), Some("the clipping plane keeps none of the model"));
        let touching = VisibleSurface { clip: Some([1.0, 0.0, 0.0, -0.5]), ..Default::default() };
        assert_eq!(touching.nothing_shown(&mesh), None);
        let hidden = VisibleSurface { hidden: vec![std::ops::Range { start: 0, end: 1 }], ..Default::default() };
        assert_eq!(hidden.nothing_shown(&mesh), Some("every group is hidden or fully transparent"));
        assert_eq!(
            VisibleSurface { nothing: true, ..Default::default() }.nothing_shown(&mesh),
            Some("the model's opacity is 0")
        );
    }
}

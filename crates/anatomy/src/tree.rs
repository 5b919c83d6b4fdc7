//! The vessel tree as users read it: branches with their lengths, tortuosity and radii, and
//! bifurcations with the angles between their branches.

use glam::Vec3;
use serde::Serialize;

/// Where a branch starts or stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Node {
    /// The end with this index in [`crate::Centrelines::ends`].
    End(usize),
    /// The bifurcation with this index in [`crate::Centrelines::bifurcations`].
    Bifurcation(usize),
}

/// The mean, least and greatest of a radius over the part of a branch its statistics are taken
/// over ([`Branch::over`]), and where along the branch (distance from its start) the least and
/// greatest are.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    pub mean: f32,
    pub min: f32,
    pub min_at: f32,
    pub max: f32,
    pub max_at: f32,
}

impl Range {
    /// Over the finite values whose `along` is within `over`; `None` when there are none.
    pub(crate) fn of(values: &[f32], along: &[f32], over: Over) -> Option<Range> {
        let mut sum = 0.0f64;
        let mut n = 0usize;
        let mut r = Range { mean: 0.0, min: f32::INFINITY, min_at: 0.0, max: f32::NEG_INFINITY, max_at: 0.0 };
        for (&v, &s) in values.iter().zip(along) {
            if !v.is_finite() || s < over.from || s > over.to {
                continue;
            }
            sum += f64::from(v);
            n += 1;
            if v < r.min {
                (r.min, r.min_at) = (v, s);
            }
            if v > r.max {
                (r.max, r.max_at) = (v, s);
            }
        }
        (n > 0).then(|| Range { mean: (sum / n as f64) as f32, ..r })
    }
}

/// The part of a branch, in distance along it from its start, whose points its radius statistics
/// are taken over: what is left when the zones of its joints are taken off ([`statistics`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Over {
    pub from: f32,
    pub to: f32,
}

/// A vessel segment from an end or bifurcation to the next, source side first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    pub start: Node,
    pub stop: Node,
    /// The branch it continues, toward the source.
    pub parent: Option<usize>,
    #[serde(skip)]
    pub points: Vec<[f32; 3]>,
    /// The radius of the largest sphere centred at each point that stays inside the surface.
    #[serde(skip)]
    pub inscribed: Vec<f32>,
    /// √(A/π) of the section across the centreline at each point (NaN where it is not closed).
    #[serde(skip)]
    pub equivalent: Vec<f32>,
    /// Distance along the centrelines from the source, at each point.
    #[serde(skip)]
    pub from_source: Vec<f32>,
    pub length: f32,
    /// Length over the straight distance between its ends (1 for a straight vessel).
    pub tortuosity: f32,
    /// Where the radius statistics are taken: `None` when the zones of its ends leave nothing
    /// (the statistics are `None` too).
    pub over: Option<Over>,
    pub inscribed_radius: Option<Range>,
    pub equivalent_radius: Option<Range>,
}

/// The angle (degrees) between two daughters of a bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DaughterAngle {
    pub a: usize,
    pub b: usize,
    pub degrees: f32,
}

/// The angle (degrees) by which a daughter turns from the direction of its parent (0: straight on).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParentAngle {
    pub branch: usize,
    pub degrees: f32,
}

/// A point where a vessel divides.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bifurcation {
    pub position: [f32; 3],
    /// The inscribed-sphere radius there.
    pub radius: f32,
    pub parent: Option<usize>,
    pub daughters: Vec<usize>,
    pub between_daughters: Vec<DaughterAngle>,
    pub from_parent: Vec<ParentAngle>,
}

/// Length and tortuosity of a branch from its points.
pub(crate) fn measure(branch: &mut Branch) {
    let p: Vec<Vec3> = branch.points.iter().map(|p| Vec3::from(*p)).collect();
    branch.length = p.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let chord = match (p.first(), p.last()) {
        (Some(a), Some(b)) => (*b - *a).length(),
        _ => 0.0,
    };
    branch.tortuosity = if chord > 0.0 { branch.length / chord } else { f32::NAN };
}

/// The direction a branch leaves (or, `backward`, enters) its joint: the chord between its points
/// at arc lengths `near` and `far` from the joint, which skips the bend where vessels merge.
pub(crate) fn direction(points: &[[f32; 3]], near: f32, far: f32, backward: bool) -> Vec3 {
    let p: Vec<Vec3> = if backward {
        points.iter().rev().map(|p| Vec3::from(*p)).collect()
    } else {
        points.iter().map(|p| Vec3::from(*p)).collect()
    };
    let total: f32 = p.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let (near, far) = if far > total { (near * total / far, total) } else { (near, far) };
    let at = |s: f32| {
        let mut length = 0.0;
        for w in p.windows(2) {
            let l = (w[1] - w[0]).length();
            if length + l >= s {
                return w[0].lerp(w[1], if l > 0.0 { (s - length) / l } else { 0.0 });
            }
            length += l;
        }
        p.last().copied().unwrap_or(Vec3::ZERO)
    };
    (at(far) - at(near)).normalize_or_zero()
}

pub(crate) fn degrees(a: Vec3, b: Vec3) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

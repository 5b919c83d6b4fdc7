//! Where a branch's radius statistics mean something. Near a closed end (a tip of the skeleton, a
//! flat cap, a given end on the wall) the inscribed sphere shrinks to nothing as the line runs into
//! the dome; near a bifurcation the sphere and the cross-section take in the other vessels. A
//! minimum or maximum taken there reads as an occlusion or an aneurysm. So each branch's min, mean
//! and max are taken over [`Over`], the branch less the zones of its two joints:
//!
//! - **A closed end:** the points nearer it, along the line, than the vessel's radius there: the
//!   largest inscribed radius of the points within two radii of the end (inside a dome of radius R
//!   each point is about as far from the end as its radius; past the dome the radius is R).
//! - **A bifurcation:** as VMTK blanks it when it splits branches (Antiga and Steinman, "Robust and
//!   objective decomposition and mapping of bifurcating vessels", IEEE TMI 23(6), 2004): the points
//!   inside the bifurcation's maximal inscribed sphere or inside the tube (the inscribed spheres)
//!   of another branch that meets there; and, as the section across the line is the other radius,
//!   the points whose section reaches a wall nearer another of those branches' lines than this
//!   one's (it cuts through two vessels at once). The zone runs from the joint to the first point
//!   that is in none of these.
//! - **An open end** has no zone: the wall there is the vessel's own.
//!
//! The per-point values stay as measured (the centreline file keeps them all).

use glam::Vec3;

use crate::ends::{End, EndKind};
use crate::refine;
use crate::surface::Surface;
use crate::tree::{Bifurcation, Branch, Node, Over, Range};

/// Sets every branch's [`Branch::over`] and its radius statistics over it.
pub(crate) fn statistics(branches: &mut [Branch], bifurcations: &[Bifurcation], ends: &[End], surface: &Surface) {
    use rayon::prelude::*;
    let lines = Lines::new(branches);
    // How far from a point another branch's tube can reach: the largest inscribed radius.
    let reach = branches.iter().flat_map(|b| b.inscribed.iter().copied()).filter(|r| r.is_finite()).fold(0.0, f32::max);
    // Whether each point's section reaches a wall nearer another branch's line than its own.
    let shared: Vec<Vec<bool>> = branches
        .par_iter()
        .enumerate()
        .map(|(i, b)| {
            let p: Vec<Vec3> = b.points.iter().map(|q| Vec3::from(*q)).collect();
            let t = refine::tangents(&p);
            (0..p.len())
                .map(|k| {
                    b.equivalent[k].is_finite()
                        && refine::section_wall(surface, p[k], t[k]).is_some_and(|wall| lines.shared(i, &wall))
                })
                .collect()
        })
        .collect();
    let overs: Vec<Option<Over>> = (0..branches.len())
        .into_par_iter()
        .map(|i| {
            let b = &branches[i];
            let length = along(&b.points).last().copied().unwrap_or(0.0);
            let joints = Joints { bifurcations, ends, lines: &lines, reach };
            let zone = |node, backward| zone(branches, i, node, backward, &joints, &shared[i]);
            let (from, to) = (zone(b.start, false), length - zone(b.stop, true));
            (from < to).then_some(Over { from, to })
        })
        .collect();
    for ((b, over), shared) in branches.iter_mut().zip(overs).zip(&shared) {
        let along = along(&b.points);
        let own: Vec<f32> = b.equivalent.iter().zip(shared).map(|(&v, &s)| if s { f32::NAN } else { v }).collect();
        b.inscribed_radius = over.and_then(|o| Range::of(&b.inscribed, &along, o));
        b.equivalent_radius = over.and_then(|o| Range::of(&own, &along, o));
        b.over = over.filter(|_| b.inscribed_radius.is_some());
    }
}

/// Distance along the line from its first point, at each point.
pub(crate) fn along(points: &[[f32; 3]]) -> Vec<f32> {
    let mut s = 0.0;
    let mut out = Vec::with_capacity(points.len());
    for k in 0..points.len() {
        if k > 0 {
            s += (Vec3::from(points[k]) - Vec3::from(points[k - 1])).length();
        }
        out.push(s);
    }
    out
}

/// Every branch's line as segments, with the inscribed radius at their start, for the questions
/// of which line a wall point is nearest and which tubes a point is in.
struct Lines {
    /// Branch, start, end, radius at the start.
    segments: Vec<(usize, Vec3, Vec3, f32)>,
}

impl Lines {
    fn new(branches: &[Branch]) -> Lines {
        let mut segments = Vec::new();
        for (i, b) in branches.iter().enumerate() {
            for k in 0..b.points.len() {
                let a = Vec3::from(b.points[k]);
                let e = b.points.get(k + 1).map_or(a, |q| Vec3::from(*q));
                segments.push((i, a, e, b.inscribed[k]));
            }
        }
        Lines { segments }
    }

    /// The segments that come within `reach` of the box `lo`–`hi`.
    fn near(&self, lo: Vec3, hi: Vec3, reach: f32) -> Vec<(usize, Vec3, Vec3, f32)> {
        let (lo, hi) = (lo - Vec3::splat(reach), hi + Vec3::splat(reach));
        self.segments
            .iter()
            .copied()
            .filter(|(_, a, b, _)| a.min(*b).cmple(hi).all() && a.max(*b).cmpge(lo).all())
            .collect()
    }

    /// Whether a point of `wall` (a section of branch `i`) is nearer another branch's line than
    /// branch `i`'s.
    fn shared(&self, i: usize, wall: &[Vec3]) -> bool {
        let (lo, hi) = wall
            .iter()
            .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &w| (lo.min(w), hi.max(w)));
        // A wall point is within half the section's width of its own line.
        let near = self.near(lo, hi, 0.5 * (hi - lo).max_element());
        wall.iter().any(|&w| {
            let (mut own, mut other) = (f32::INFINITY, f32::INFINITY);
            for &(j, a, b, _) in &near {
                let d = segment_distance(a, b, w);
                if j == i { own = own.min(d) } else { other = other.min(d) }
            }
            other < own
        })
    }

    /// Whether `p` is inside the tube of a branch other than `i`: within the inscribed radius of
    /// one of its points.
    fn in_other_tube(&self, i: usize, p: Vec3, reach: f32) -> bool {
        self.near(p, p, reach).iter().any(|&(j, a, _, r)| j != i && (p - a).length() < r)
    }
}

/// What the zones of the joints are found from: the joints, the lines and their tubes' reach.
struct Joints<'a> {
    bifurcations: &'a [Bifurcation],
    ends: &'a [End],
    lines: &'a Lines,
    /// The largest inscribed radius of any branch.
    reach: f32,
}

/// How far from the joint `node` (the branch's stop when `backward`, else its start) branch `i`'s
/// statistics begin; `shared`: its points whose sections cut through another vessel.
fn zone(branches: &[Branch], i: usize, node: Node, backward: bool, joints: &Joints<'_>, shared: &[bool]) -> f32 {
    let Joints { bifurcations, ends, lines, reach } = *joints;
    let b = &branches[i];
    let order: Vec<usize> = if backward { (0..b.points.len()).rev().collect() } else { (0..b.points.len()).collect() };
    let p: Vec<[f32; 3]> = order.iter().map(|&k| b.points[k]).collect();
    let r: Vec<f32> = order.iter().map(|&k| b.inscribed[k]).collect();
    let s = along(&p);
    match node {
        Node::End(e) => match ends.get(e).map(|e| e.kind) {
            Some(EndKind::Open) | None => 0.0,
            Some(EndKind::Tip | EndKind::Cap | EndKind::Given) => closed_end_zone(&s, &r),
        },
        Node::Bifurcation(f) => {
            let Some(fork) = bifurcations.get(f) else { return 0.0 };
            let centre = Vec3::from(fork.position);
            let blanked = |k: usize| {
                let q = Vec3::from(p[k]);
                (q - centre).length() < fork.radius || shared[order[k]] || lines.in_other_tube(i, q, reach)
            };
            // The zone ends where a run of points over a radius is in none of them (a single
            // section that misses the wall does not end it): the points are looked at from the
            // joint on only until such a run is found.
            let mut run: Option<usize> = None;
            for k in 0..p.len() {
                if blanked(k) {
                    run = None;
                    continue;
                }
                let start = *run.get_or_insert(k);
                if s[k] - s[start] >= r[start].max(0.0) || k == p.len() - 1 {
                    return s[start];
                }
            }
            s.last().copied().unwrap_or(0.0)
        }
    }
}

/// See the module's doc: `s` and `r` run from the end inward.
fn closed_end_zone(s: &[f32], r: &[f32]) -> f32 {
    s.iter().zip(r).filter(|(s, r)| r.is_finite() && **s <= 2.0 * **r).map(|(_, r)| *r).fold(0.0, f32::max)
}

fn segment_distance(a: Vec3, b: Vec3, p: Vec3) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dome_is_left_out_to_the_vessels_radius() {
        // A dome of radius 2 at the end: each point's radius is its distance from the end, then 2.
        let s: Vec<f32> = (0..40).map(|k| k as f32 * 0.2).collect();
        let r: Vec<f32> = s.iter().map(|&s| s.min(2.0)).collect();
        assert!((closed_end_zone(&s, &r) - 2.0).abs() < 1e-6);
        // The line stops short of the wall, by 0.5: the zone is still the radius.
        let r: Vec<f32> = s.iter().map(|&s| (s + 0.5).min(2.0)).collect();
        assert!((closed_end_zone(&s, &r) - 2.0).abs() < 1e-6);
        // A line that meets the wall at a slant (in the dome, the radius two thirds of the
        // distance).
        let r: Vec<f32> = s.iter().map(|&s| (s / 1.5).min(2.0)).collect();
        assert!((closed_end_zone(&s, &r) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn statistics_are_taken_over_the_part_and_say_where() {
        let along = [0.0, 1.0, 2.0, 3.0, 4.0];
        let values = [0.0, 5.0, 3.0, f32::NAN, 9.0];
        let r = Range::of(&values, &along, Over { from: 0.5, to: 3.5 }).unwrap();
        assert_eq!((r.min, r.min_at, r.max, r.max_at, r.mean), (3.0, 2.0, 5.0, 1.0, 4.0));
        assert!(Range::of(&values, &along, Over { from: 2.5, to: 3.5 }).is_none());
    }
}

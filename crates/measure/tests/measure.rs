//! Picking against brute force, surface distances and sections against exact values.

use std::f32::consts::PI;

use glam::Vec3;
use vena_measure::{Picker, Ray, Surface, SurfacePoint, section_at, surface_distance, thinnest_section};

/// A sphere of radius `r` (an icosphere, projected onto it).
fn sphere(level: u32, r: f32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let m = vena_mesh::samples::icosphere(level);
    (m.positions.iter().map(|p| (Vec3::from(*p).normalize() * r).to_array()).collect(), m.triangles)
}

/// An open cylinder along z, radius `r`, from 0 to `h`, `n` around and `rows` rows of squares cut
/// into two triangles each.
fn cylinder(r: f32, h: f32, n: u32, rows: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for j in 0..=rows {
        for i in 0..n {
            let a = i as f32 / n as f32 * 2.0 * PI;
            p.push([r * a.cos(), r * a.sin(), h * j as f32 / rows as f32]);
        }
    }
    let mut t = Vec::new();
    for j in 0..rows {
        for i in 0..n {
            let (a, b) = (j * n + i, j * n + (i + 1) % n);
            let (c, d) = (a + n, b + n);
            t.push([a, b, d]);
            t.push([a, d, c]);
        }
    }
    (p, t)
}

fn at(picker: &Picker, p: Vec3) -> SurfacePoint {
    let hit = picker.closest(p);
    SurfacePoint { point: hit.point, triangle: hit.triangle }
}

#[test]
fn pole_to_pole_on_a_sphere_is_half_its_circumference() {
    let r = 7.5;
    let (p, t) = sphere(5, r);
    let (picker, surface) = (Picker::new(&p, &t).unwrap(), Surface::new(&p, &t).unwrap());
    let path = surface_distance(
        &surface,
        at(&picker, Vec3::Y * r),
        at(&picker, -Vec3::Y * r),
        &vena_mesh::Cancel::never(),
        &vena_mesh::Progress::none(),
    )
    .unwrap();
    let exact = PI * r;
    assert!((path.length - exact).abs() / exact < 0.005, "{} vs {exact}", path.length);
    // Every point of the path is on the sphere, and it runs from pole to pole.
    assert!(path.points.iter().all(|q| (q.length() - r).abs() < 0.02 * r));
    assert!((path.points[0] - Vec3::Y * r).length() < 0.01 * r);
    // A quarter of the way around, and the straight distance is shorter.
    let q = surface_distance(
        &surface,
        at(&picker, Vec3::Y * r),
        at(&picker, Vec3::X * r),
        &vena_mesh::Cancel::never(),
        &vena_mesh::Progress::none(),
    )
    .unwrap();
    assert!((q.length - exact / 2.0).abs() / (exact / 2.0) < 0.01, "{}", q.length);
}

#[test]
fn around_and_along_a_cylinder_is_the_unrolled_straight_line() {
    let (r, h) = (2.0, 10.0);
    let (p, t) = cylinder(r, h, 96, 60);
    let (picker, surface) = (Picker::new(&p, &t).unwrap(), Surface::new(&p, &t).unwrap());
    for (turn, rise) in [(PI / 2.0, 6.0), (PI * 0.9, 1.0), (0.3, 8.0)] {
        let a = Vec3::new(r, 0.0, 1.0);
        let b = Vec3::new(r * turn.cos(), r * turn.sin(), 1.0 + rise);
        let exact = ((r * turn).powi(2) + rise * rise).sqrt();
        let path = surface_distance(
            &surface,
            at(&picker, a),
            at(&picker, b),
            &vena_mesh::Cancel::never(),
            &vena_mesh::Progress::none(),
        )
        .unwrap();
        assert!((path.length - exact).abs() / exact < 0.005, "turn {turn}: {} vs {exact}", path.length);
        assert!(path.length >= (b - a).length());
    }
}

#[test]
fn unjoined_parts_have_no_path() {
    let (mut p, mut t) = sphere(2, 1.0);
    let n = p.len() as u32;
    let (q, s) = sphere(2, 1.0);
    p.extend(q.iter().map(|v| [v[0] + 5.0, v[1], v[2]]));
    t.extend(s.iter().map(|f| f.map(|v| v + n)));
    let (picker, surface) = (Picker::new(&p, &t).unwrap(), Surface::new(&p, &t).unwrap());
    let e = surface_distance(
        &surface,
        at(&picker, Vec3::X),
        at(&picker, Vec3::new(4.0, 0.0, 0.0)),
        &vena_mesh::Cancel::never(),
        &vena_mesh::Progress::none(),
    );
    assert_eq!(e.err(), Some(vena_measure::MeasureError::NotConnected));
}

#[test]
fn the_section_across_a_cylinder_is_its_circle() {
    let r = 2.0;
    let (p, t) = cylinder(r, 10.0, 96, 40);
    let (picker, surface) = (Picker::new(&p, &t).unwrap(), Surface::new(&p, &t).unwrap());
    let point = at(&picker, Vec3::new(0.0, r, 4.3));
    let s = section_at(&surface, point, Vec3::Z).unwrap();
    assert!((s.diameter - 2.0 * r).abs() < 0.01 * r, "{}", s.diameter);
    assert!((s.min_diameter - 2.0 * r).abs() < 0.01 * r && (s.max_diameter - 2.0 * r).abs() < 0.01 * r);
    assert!((s.perimeter - 2.0 * PI * r).abs() < 0.01 * r);
    assert!(s.centre.truncate().length() < 1e-3 && (s.centre.z - 4.3).abs() < 1e-3);
    // A tilted plane cuts an ellipse: larger, wider one way.
    let tilted = section_at(&surface, point, Vec3::new(0.0, 0.5, 1.0)).unwrap();
    assert!(tilted.area > s.area * 1.05 && tilted.max_diameter > s.max_diameter * 1.05);
    // With no centreline, the least-area plane is the one across the axis.
    let thin = thinnest_section(&surface, point).unwrap();
    assert!(thin.normal.z.abs() > 0.999, "{:?}", thin.normal);
    assert!((thin.diameter - s.diameter).abs() < 1e-3 * r);
    // A plane along the axis runs into the open ends.
    assert!(section_at(&surface, point, Vec3::X).is_err());
}

#[test]
fn picks_match_brute_force_on_random_rays() {
    let (p, t) = sphere(3, 1.0);
    let (mut q, s) = cylinder(0.4, 3.0, 24, 12);
    let n = p.len() as u32;
    let mut p = p;
    let mut t = t;
    q.iter_mut().for_each(|v| v[0] += 0.5);
    p.extend(q);
    t.extend(s.iter().map(|f| f.map(|v| v + n)));
    let picker = Picker::new(&p, &t).unwrap();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut random = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let mut hits = 0;
    for _ in 0..500 {
        let origin = Vec3::new(random(), random(), random()) * 4.0;
        let direction = (Vec3::new(random(), random(), random()) * 0.9 - origin).normalize_or(Vec3::X);
        let ray = Ray { origin, direction };
        let brute = t
            .iter()
            .enumerate()
            .filter_map(|(k, f)| {
                let [a, b, c] = f.map(|v| Vec3::from(p[v as usize]));
                moller_trumbore(origin, direction, a, b, c).map(|d| (d, k as u32))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let hit = picker.cast(&ray);
        match (hit, brute) {
            (Some(h), Some((d, _))) => {
                hits += 1;
                assert!((h.distance - d).abs() < 1e-4, "{} vs {d}", h.distance);
                let [a, b, c] = t[h.triangle as usize].map(|v| Vec3::from(p[v as usize]));
                assert!(moller_trumbore(origin, direction, a, b, c).is_some_and(|e| (e - d).abs() < 1e-4));
            }
            (None, None) => {}
            (h, b) => panic!("picker {h:?}, brute force {b:?}"),
        }
    }
    assert!(hits > 100, "{hits} of 500 rays hit");
    // The nearest surface point, against every triangle's.
    for _ in 0..200 {
        let q = Vec3::new(random(), random(), random()) * 2.5;
        let brute = t
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| Vec3::from(p[v as usize]));
                nearest_by_sampling(q, a, b, c)
            })
            .fold(f32::INFINITY, f32::min);
        let near = picker.closest(q);
        assert!(near.distance <= brute + 1e-5, "{} vs {brute}", near.distance);
        assert!(near.distance >= brute - 2e-3, "{} vs {brute}", near.distance);
        assert!(((near.point - q).length() - near.distance).abs() < 1e-5);
    }
}

/// The nearest of a fine grid of points on the triangle (an upper bound a little above the exact).
fn nearest_by_sampling(q: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let n = 40;
    let mut best = f32::INFINITY;
    for i in 0..=n {
        for j in 0..=n - i {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            best = best.min((a + (b - a) * u + (c - a) * v - q).length());
        }
    }
    best
}

fn moller_trumbore(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let tv = o - a;
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
}

/// A point on a vertex, as ParaView's point picking hands them out, puts the plane through a
/// corner of its triangle; it used to fail with "the plane only touches the surface there".
#[test]
fn a_section_through_a_mesh_vertex_is_measured() {
    let r = 2.0;
    let (p, t) = cylinder(r, 10.0, 96, 40);
    let surface = Surface::new(&p, &t).unwrap();
    // Vertex 20 · 96 + 5 is on ring 20, at z = 5; take it in each triangle round it.
    let v = 20 * 96 + 5;
    let point = Vec3::from(p[v as usize]);
    let round: Vec<u32> = (0..t.len() as u32).filter(|&k| t[k as usize].contains(&v)).collect();
    assert_eq!(round.len(), 6);
    for triangle in round {
        let s = section_at(&surface, SurfacePoint { point, triangle }, Vec3::Z)
            .unwrap_or_else(|e| panic!("from triangle {triangle}: {e}"));
        assert!((s.diameter - 2.0 * r).abs() < 0.01 * r, "{}", s.diameter);
        assert!((s.centre.z - 5.0).abs() < 1e-3, "{}", s.centre);
    }
}

/// 37.12: from 1e5 away, float32 squared distances tie over several units of a wall seen side
/// on (the snap moved by 5.2): the nearest point is the one a triangle-by-triangle search finds.
#[test]
fn the_nearest_point_from_far_away_is_the_nearest() {
    let (p, t) = cylinder(2.0, 40.0, 48, 40);
    let picker = Picker::new(&p, &t).unwrap();
    for from in [Vec3::new(1e5, 0.3, 17.3), Vec3::new(-7e4, 7e4, 31.0), Vec3::new(3.0, -1e5, 4.0)] {
        let far = from.as_dvec3();
        let best = t
            .iter()
            .map(|tri| Picker::new(&p, &[*tri]).unwrap().closest(from).point)
            .min_by(|a, b| (a.as_dvec3() - far).length().total_cmp(&(b.as_dvec3() - far).length()))
            .unwrap();
        let got = picker.closest(from).point;
        assert!((got - best).length() < 1e-3, "from {from}: {got}, the nearest is {best}");
    }
}

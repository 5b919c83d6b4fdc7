//! Times picking and measuring on one file: `cargo run --release -p vena-measure --example measure FILE`.
//! Prints the hierarchy's build, a pick's mean time over rays through the model's box, the edge
//! structure's build, one distance along the surface across the model and one diameter.
use std::time::Instant;

use glam::Vec3;
use vena_measure::{Picker, Ray, Surface, SurfacePoint, surface_distance, thinnest_section};

fn main() {
    let path = std::env::args().nth(1).expect("FILE");
    let mesh = vena_mesh::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let b = mesh.bounds();
    let t = Instant::now();
    let picker = Picker::new(&mesh.positions, &mesh.triangles).unwrap();
    println!("hierarchy over {} triangles: {:.1} ms", mesh.triangle_count(), t.elapsed().as_secs_f64() * 1e3);
    let (centre, size) = (b.center(), b.size());
    let n = 10_000;
    let t = Instant::now();
    let mut hits = 0;
    for k in 0..n {
        let (x, y) = ((k % 100) as f32 / 99.0 - 0.5, (k / 100) as f32 / 99.0 - 0.5);
        let origin = centre + Vec3::new(x * size.x, y * size.y, size.z * 2.0);
        hits += usize::from(picker.cast(&Ray { origin, direction: -Vec3::Z }).is_some());
    }
    println!("pick: {:.2} µs each ({hits} of {n} rays hit)", t.elapsed().as_secs_f64() * 1e6 / f64::from(n));
    let t = Instant::now();
    let surface = Surface::new(&mesh.positions, &mesh.triangles).unwrap();
    println!("edge structure: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let at = |p: Vec3| {
        let h = picker.closest(p);
        SurfacePoint { point: h.point, triangle: h.triangle }
    };
    let (a, c) = (at(centre - size * Vec3::new(0.5, 0.0, 0.0)), at(centre + size * Vec3::new(0.5, 0.0, 0.0)));
    let t = Instant::now();
    match surface_distance(&surface, a, c, &vena_mesh::Cancel::never(), &vena_mesh::Progress::none()) {
        Ok(p) => println!(
            "along the surface: {:.4} (straight {:.4}, {} points) in {:.1} ms",
            p.length,
            (c.point - a.point).length(),
            p.points.len(),
            t.elapsed().as_secs_f64() * 1e3
        ),
        Err(e) => println!("along the surface: {e}"),
    }
    let t = Instant::now();
    match thinnest_section(&surface, a) {
        Ok(s) => println!("thinnest section: diameter {:.4} in {:.1} ms", s.diameter, t.elapsed().as_secs_f64() * 1e3),
        Err(e) => println!("thinnest section: {e}"),
    }
}

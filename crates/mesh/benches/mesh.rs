//! Criterion benchmarks of the CPU geometry on the built-in sample and a real vessel mesh.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let sample = vena_mesh::samples::neck_veins();
    c.bench_function("normals/sample", |b| {
        b.iter(|| vena_mesh::compute_normals(black_box(&sample.positions), black_box(&sample.triangles)))
    });
    c.bench_function("topology/sample", |b| {
        b.iter(|| vena_mesh::Topology::build(sample.positions.len(), black_box(&sample.triangles)))
    });
}

criterion_group!(mesh, benches);
criterion_main!(mesh);

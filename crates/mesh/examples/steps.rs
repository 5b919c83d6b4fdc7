//! Times the load pipeline's steps on one file, best of N runs: `cargo run --release -p vena-mesh --example steps FILE [N]`.
use std::time::Instant;

fn best<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
        out = Some(r);
    }
    (best, out.unwrap())
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("FILE");
    let n = args.next().and_then(|a| a.parse().ok()).unwrap_or(5);
    let keep = vena_mesh::LoadOptions { orientation: vena_mesh::Orientation::KeepFile, ..Default::default() };
    let (ms, loaded) = best(n, || vena_mesh::load_with(&path, &keep).unwrap());
    println!("load (keep winding, normals): {ms:.1} ms");
    let (ms, _) = best(n, || vena_mesh::load_with(&path, &Default::default()).unwrap());
    println!("load (the default: normals, turned outward): {ms:.1} ms");
    let checked = vena_mesh::LoadOptions { orientation: vena_mesh::Orientation::Checked, ..Default::default() };
    let (ms, _) = best(n, || vena_mesh::load_with(&path, &checked).unwrap());
    println!("load (checked edge by edge): {ms:.1} ms");
    let m = loaded.mesh;
    let (ms, topo) = best(n, || vena_mesh::Topology::build(m.positions.len(), &m.triangles));
    println!("topology: {ms:.1} ms");
    let (ms, _) = best(n, || {
        let mut t = m.triangles.clone();
        let mut topo = topo.clone();
        vena_mesh::orient::orient_edge_by_edge(&m.positions, &mut t, &mut topo)
    });
    println!("orient (incl. clone of triangles and topology): {ms:.1} ms");
    let (ms, _) = best(n, || (m.triangles.clone(), topo.clone()));
    println!("  of which the clones: {ms:.1} ms");
    let (ms, _) = best(n, || vena_mesh::compute_normals(&m.positions, &m.triangles));
    println!("normals: {ms:.1} ms");
    let (ms, _) = best(n, || vena_mesh::normals::compute_normals_and_winding(&m.positions, &m.triangles));
    println!("normals and winding: {ms:.1} ms");
    let (ms, _) = best(n, || vena_mesh::topology::Components::compute(m.positions.len(), &m.triangles));
    println!("components: {ms:.1} ms");
    let (ms, _) = best(n, || vena_mesh::MeshStats::compute(&m, &topo));
    println!("stats: {ms:.1} ms");
    let (ms, proxy) = best(n, || vena_mesh::simplify::cluster(&m, 150_000));
    println!("level-of-detail proxy ({} triangles): {ms:.1} ms", proxy.triangle_count());
}

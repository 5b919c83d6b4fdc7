//! Times one level of subdivision, best of N, with its peak memory against the output's own size:
//! `cargo run --release -p vena-mesh --example subdiv FILE SCHEME [N]` (SCHEME: loop or original).
use std::time::Instant;

fn status(key: &str) -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines().find(|l| l.starts_with(key)).and_then(|l| l.split_whitespace().nth(1)?.parse().ok()).unwrap_or(0) * 1024
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("FILE");
    let scheme =
        vena_mesh::subdivide::Scheme::parse(&args.next().unwrap_or_else(|| "loop".into())).expect("loop or original");
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let mut mesh = vena_mesh::load(&path).unwrap_or_else(|e| panic!("{e}"));
    mesh.normals = None;
    let options = vena_mesh::subdivide::SubdivideOptions { scheme, levels: 1, ..Default::default() };
    let mut best = f64::INFINITY;
    let mut peak_extra = 0u64;
    let mut output = (0usize, 0usize, 0u64);
    for _ in 0..runs {
        // Reset the peak resident size, so it measures this subdivision alone.
        let _ = std::fs::write("/proc/self/clear_refs", "5");
        let before = status("VmRSS:");
        let t = Instant::now();
        let out = vena_mesh::subdivide::subdivide(&mesh, &options).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        peak_extra = peak_extra.max(status("VmHWM:").saturating_sub(before));
        let own = (out.positions.len() * 24 + out.triangles.len() * 12) as u64;
        output = (out.vertex_count(), out.triangle_count(), own);
    }
    let (v, t, own) = output;
    println!(
        "{} level of {}: {} → {} triangles ({v} vertices) in {:.3} s = {:.1} M output triangles/s; peak {:.0} MB = {:.2}× the output's {:.0} MB",
        1,
        scheme.name(),
        mesh.triangle_count(),
        t,
        best,
        t as f64 / best / 1e6,
        peak_extra as f64 / 1e6,
        peak_extra as f64 / own as f64,
        own as f64 / 1e6
    );
}

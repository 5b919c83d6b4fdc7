//! Loads one file and prints the time and peak memory: `cargo run --release -p vena-mesh --example load FILE [--keep-winding]`.
fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("FILE");
    let keep = args.next().is_some_and(|a| a == "--keep-winding");
    let opts = vena_mesh::LoadOptions {
        orientation: if keep { vena_mesh::Orientation::KeepFile } else { vena_mesh::Orientation::Outward },
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let loaded = vena_mesh::load_with(&path, &opts).unwrap_or_else(|e| panic!("{e}"));
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let peak = status.lines().find(|l| l.starts_with("VmHWM")).unwrap_or("VmHWM: ?").to_owned();
    println!("{} triangles in {ms:.1} ms, {peak}", loaded.mesh.triangle_count());
    for (step, d) in &loaded.timings {
        println!("  {step}: {:.1} ms", d.as_secs_f64() * 1e3);
    }
}

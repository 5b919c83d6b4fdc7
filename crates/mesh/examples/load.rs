//! Loads one file and prints the time and peak memory:
//! `cargo run --release -p vena-mesh --example load FILE [--keep-winding | --checked | --confirm]`.
//! `--confirm` checks the default load's orientation edge by edge afterwards and prints that too.
fn peak_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let line = status.lines().find(|l| l.starts_with("VmHWM")).unwrap_or("VmHWM: 0 kB");
    line.split_whitespace().nth(1).and_then(|k| k.parse().ok()).unwrap_or(0)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("FILE");
    let how = args.next().unwrap_or_default();
    let orientation = match how.as_str() {
        "--keep-winding" => vena_mesh::Orientation::KeepFile,
        "--checked" => vena_mesh::Orientation::Checked,
        _ => vena_mesh::Orientation::Outward,
    };
    let opts = vena_mesh::LoadOptions { orientation, ..Default::default() };
    let t = std::time::Instant::now();
    let mut loaded = vena_mesh::load_with(&path, &opts).unwrap_or_else(|e| panic!("{e}"));
    let ms = t.elapsed().as_secs_f64() * 1e3;
    println!("{} triangles in {ms:.1} ms, VmHWM:\t{} kB", loaded.mesh.triangle_count(), peak_kb());
    if how == "--confirm" {
        loaded.confirm();
    }
    for (step, d) in &loaded.timings {
        println!("  {step}: {:.1} ms", d.as_secs_f64() * 1e3);
    }
    if how == "--confirm" {
        println!("  checked: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
        println!("  peak_checked: {} B", peak_kb() * 1024);
    }
}

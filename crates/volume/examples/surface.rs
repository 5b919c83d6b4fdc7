//! Times a volume file → smoothed surfaces in process, for `scripts/bench volume`.
//!
//! usage: surface FILE [SMOOTHING PASSES]

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = std::path::PathBuf::from(args.next().ok_or("usage: surface FILE [PASSES]")?);
    let passes = args.next().map(|p| p.parse()).transpose()?.unwrap_or(vena_volume::surface::DEFAULT_SMOOTHING);
    let start = Instant::now();
    let volume = vena_volume::read(&path)?;
    let read = start.elapsed().as_secs_f64();
    let options = vena_volume::SurfaceOptions { smooth: passes, ..Default::default() };
    let made = vena_volume::surface(&volume, &options).map_err(|k| k.at(&path))?;
    let total = start.elapsed().as_secs_f64();
    println!(
        "read {read:.3} s, surfaces {:.3} s, total {total:.3} s, {} triangles, {} labels",
        total - read,
        made.mesh.triangle_count(),
        made.labels.len()
    );
    Ok(())
}

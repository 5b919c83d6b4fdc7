//! Loading models for the command line, with a progress bar once loading takes over a second.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use vena_mesh::{LoadOptions, Loaded, NormalsSource, Orientation, WriteFormat};

use crate::cli::{ConvertArgs, LoadArgs, SubdivideArgs, SubdivisionArgs};

/// The name that stands for the built-in sample model.
pub const SAMPLE: &str = vena_mesh::samples::SAMPLE_NAME;

pub fn options(args: &LoadArgs) -> LoadOptions {
    LoadOptions {
        orientation: if args.keep_winding { Orientation::KeepFile } else { Orientation::Checked },
        normals: if args.file_normals { NormalsSource::File } else { NormalsSource::Compute },
        ..LoadOptions::default()
    }
}

/// Loads `path` (or the sample), showing progress on stderr when it is slow.
pub fn load(path: &Path, args: &LoadArgs) -> Result<Loaded> {
    load_oriented(path, args, options(args).orientation)
}

/// [`load`] with the surface only turned outward by its volume, for the caller to check it edge
/// by edge afterwards ([`Loaded::unchecked`]; unless `--keep-winding` keeps the file's winding).
pub fn load_unchecked(path: &Path, args: &LoadArgs) -> Result<Loaded> {
    let orientation = if args.keep_winding { Orientation::KeepFile } else { Orientation::Outward };
    load_oriented(path, args, orientation)
}

fn load_oriented(path: &Path, args: &LoadArgs, orientation: Orientation) -> Result<Loaded> {
    let (bar, report) = late_progress_bar();
    let mut mesh = options(args);
    mesh.orientation = orientation;
    mesh.progress = report;
    let volume = vena_volume::SurfaceOptions {
        label: args.label,
        level: args.level,
        inside: args.inside.unwrap_or_default(),
        reading: match (args.labels, args.grey) {
            (true, _) => vena_volume::Reading::Labels,
            (_, true) => vena_volume::Reading::Grey,
            _ => vena_volume::Reading::Auto,
        },
        smooth: args.smooth,
        decimate: args.decimate,
        ..Default::default()
    };
    let loaded = vena_open::open(path, &vena_open::OpenOptions { mesh, volume, series: args.series.clone() });
    bar.finish_and_clear();
    let mut loaded = loaded?;
    if let Some(units) = args.units {
        loaded.units = units;
    }
    Ok(loaded)
}

/// A progress bar on stderr that appears only once the work has taken over a second, and the
/// function that moves it (with a new stage name, or `None` to keep the message).
pub fn late_progress_bar() -> (ProgressBar, vena_mesh::Progress) {
    let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{msg:>18} [{bar:40}] {percent:>3}%  {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let shown = AtomicBool::new(false);
    let progress_bar = bar.clone();
    let report = vena_mesh::Progress::new(move |stage: &str, fraction: f32| {
        if started.elapsed() > Duration::from_secs(1) && !shown.swap(true, Ordering::Relaxed) {
            progress_bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        progress_bar.set_message(stage.to_owned());
        progress_bar.set_position((fraction * 1000.0) as u64);
    });
    (bar, report)
}

pub fn convert(args: &ConvertArgs) -> Result<()> {
    let Some(format) = WriteFormat::from_path(&args.output, args.ascii) else {
        bail!("{}: cannot tell the output format: use a .obj, .stl, .ply or .vtp extension", args.output.display());
    };
    let loaded = load(&args.input, &args.load)?;
    for w in &loaded.mesh.warnings {
        eprintln!("vena: warning: {}: {w}", args.input.display());
    }
    if loaded.mesh.triangle_count() == 0 {
        bail!("{}: nothing to write: the surface has no triangles (a --decimate too small?)", args.input.display());
    }
    if args.fields.is_empty() {
        vena_mesh::save(&loaded.mesh, &args.output, format)
            .with_context(|| format!("{}: cannot write", args.output.display()))?;
    } else {
        if format != WriteFormat::Vtp {
            bail!("{}: fields are written as point data of a .vtp file", args.output.display());
        }
        let fields = crate::anatomy::fields(&args.input, &loaded.mesh, &args.fields)?;
        let write = || -> std::io::Result<()> {
            let mut w = std::io::BufWriter::new(std::fs::File::create(&args.output)?);
            vena_mesh::io::write::write_vtp(&loaded.mesh, &fields, &mut w)?;
            std::io::Write::flush(&mut w)
        };
        write().with_context(|| format!("{}: cannot write", args.output.display()))?;
    }
    eprintln!(
        "wrote {} ({} vertices, {} triangles)",
        args.output.display(),
        loaded.mesh.vertex_count(),
        loaded.mesh.triangle_count()
    );
    Ok(())
}

/// Subdivides `mesh` as asked, with a progress bar when it takes over a second.
pub fn subdivide_mesh(mesh: &vena_mesh::Mesh, levels: u32, how: &SubdivisionArgs) -> Result<vena_mesh::Mesh> {
    if levels == 0 {
        return Ok(mesh.clone());
    }
    let (bar, report) = late_progress_bar();
    bar.set_message("Subdividing");
    let options = vena_mesh::subdivide::SubdivideOptions {
        scheme: how.scheme,
        rule: how.rule,
        levels,
        crease_groups: how.crease_groups,
        progress: report,
        cancel: vena_mesh::Cancel::never(),
    };
    let result = vena_mesh::subdivide::subdivide(mesh, &options);
    bar.finish_and_clear();
    Ok(result?)
}

pub fn subdivide(args: &SubdivideArgs) -> Result<()> {
    let Some(format) = WriteFormat::from_path(&args.output, args.ascii) else {
        bail!("{}: cannot tell the output format: use a .obj, .stl, .ply or .vtp extension", args.output.display());
    };
    let loaded = load(&args.input, &args.load)?;
    let start = Instant::now();
    let mesh = subdivide_mesh(&loaded.mesh, args.levels, &args.how)
        .with_context(|| format!("{}: cannot subdivide", args.input.display()))?;
    let took = start.elapsed();
    vena_mesh::save(&mesh, &args.output, format).with_context(|| format!("{}: cannot write", args.output.display()))?;
    eprintln!(
        "wrote {} ({} vertices, {} triangles; {} level(s) of {} subdivision in {:.2} s)",
        args.output.display(),
        mesh.vertex_count(),
        mesh.triangle_count(),
        args.levels,
        args.how.scheme.name(),
        took.as_secs_f64()
    );
    Ok(())
}

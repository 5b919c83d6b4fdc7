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
    let start = Instant::now();
    if let Some(mesh) = vena_mesh::samples::named(path) {
        return Ok(Loaded {
            mesh,
            format: vena_mesh::Format::Obj,
            file_size: 0,
            elapsed: start.elapsed(),
            orientation: Default::default(),
            timings: vec![("generate", start.elapsed())],
            topology: None,
            made_from: None,
            unchecked: None,
        });
    }
    if vena_volume::is_volume(path) {
        return load_volume(path, args, start);
    }
    let (bar, report) = late_progress_bar();
    let mut opts = options(args);
    opts.orientation = orientation;
    opts.progress = report;
    let loaded = vena_mesh::load_with(path, &opts);
    bar.finish_and_clear();
    Ok(loaded?)
}

/// The surfaces of a segmentation volume, as `--label`, `--level`, `--smooth` and `--decimate` ask.
fn load_volume(path: &Path, args: &LoadArgs, start: Instant) -> Result<Loaded> {
    let (bar, report) = late_progress_bar();
    report.report("Reading", 0.0);
    let volume = vena_volume::read(path)?;
    let read = start.elapsed();
    let options = vena_volume::SurfaceOptions {
        label: args.label,
        level: args.level,
        reading: match (args.labels, args.grey) {
            (true, _) => vena_volume::Reading::Labels,
            (_, true) => vena_volume::Reading::Grey,
            _ => vena_volume::Reading::Auto,
        },
        max_faces: None,
        smooth: args.smooth,
        decimate: args.decimate,
        progress: report,
        cancel: vena_mesh::Cancel::never(),
    };
    let made = vena_volume::surface(&volume, &options);
    bar.finish_and_clear();
    let made = made.map_err(|k| k.at(path))?;
    let size = std::fs::metadata(path).map_or(0, |m| m.len());
    let description = vena_volume::describe(&volume, &made);
    Ok(Loaded {
        mesh: made.mesh,
        // Not a mesh format: `made_from` says what it is, and `vena info` prints that instead.
        format: vena_mesh::Format::Vtp,
        file_size: size,
        elapsed: start.elapsed(),
        orientation: Default::default(),
        timings: vec![("read the volume", read), ("surfaces", start.elapsed() - read)],
        topology: None,
        made_from: Some((description, true)),
        unchecked: None,
    })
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

//! `vena segment VOLUME --seed x,y,z …`: a vessel grown from seeds (vena-volume's `segment`),
//! written as its smoothed surface, with its centrelines on request.

use std::time::Instant;

use anyhow::{Context, Result, bail};
use glam::DVec3;
use serde::Serialize;
use vena_mesh::WriteFormat;
use vena_volume::segment::{self, SegmentOptions};

use crate::cli::SegmentArgs;

#[derive(Serialize)]
struct Report {
    file: String,
    voxels: u64,
    /// mm³.
    volume: f64,
    range: [f32; 2],
    mean: f32,
    deviation: f32,
    triangles: usize,
    seconds: f64,
    centerlines: Option<usize>,
}

pub fn run(args: &SegmentArgs) -> Result<()> {
    let Some(format) = WriteFormat::from_path(&args.output, false) else {
        bail!("{}: the surface is written as .vtp, .stl, .obj or .ply", args.output.display());
    };
    if let Some(c) = &args.centerlines
        && !c.extension().is_some_and(|e| e.eq_ignore_ascii_case("vtp"))
    {
        bail!("{}: centrelines are written as .vtp", c.display());
    }
    let start = Instant::now();
    let (bar, report) = crate::load::late_progress_bar();
    let dicom = vena_volume::dicom::DicomOptions { series: args.series.clone(), ..Default::default() };
    let volume = vena_volume::read_with(&args.input, &dicom)?;
    let options = SegmentOptions {
        seeds: args.seed.iter().map(|&s| DVec3::from_array(s)).collect(),
        stops: args.stop.iter().map(|&s| DVec3::from_array(s)).collect(),
        stop_radius: args.stop_radius,
        threshold: args.threshold.map(|[a, b]| (a.min(b), a.max(b))),
        multiplier: args.multiplier,
        roi: args.roi.map(|r| (DVec3::new(r[0], r[1], r[2]), DVec3::new(r[3], r[4], r[5]))),
        progress: report.part(0.0, 0.5),
        ..Default::default()
    };
    let name = args.input.display();
    let seg = segment::segment(&volume, &options).map_err(|k| k.at(&args.input))?;
    if seg.voxels < 8 {
        bail!(
            "{name}: only {} voxels grew from the seeds (values {:.1} to {:.1}): is the seed inside the vessel, or the range too narrow?",
            seg.voxels,
            seg.range.0,
            seg.range.1
        );
    }
    let (field, level) = segment::wall_field(&volume, &seg);
    let surface_options = vena_volume::SurfaceOptions {
        level: Some(level),
        inside: vena_volume::Inside::Above,
        smooth: args.smooth,
        progress: report.part(0.5, 0.4),
        ..Default::default()
    };
    let made = vena_volume::surface(&field, &surface_options).map_err(|k| k.at(&args.input))?;
    let mut mesh = made.mesh;
    mesh.groups[0].name = "segmented vessel".to_owned();
    vena_mesh::save(&mesh, &args.output, format).with_context(|| format!("{}: cannot write", args.output.display()))?;
    let mut branches = None;
    if let Some(out) = &args.centerlines {
        let c = crate::anatomy::compute(&args.input, &mesh, &crate::cli::EndsArgs::default())?;
        crate::anatomy::write_vtp(out, &vena_anatomy::centreline_polydata(&c))?;
        branches = Some(c.branches.len());
    }
    bar.finish_and_clear();
    let r = Report {
        file: name.to_string(),
        voxels: seg.voxels,
        volume: seg.voxels as f64 * volume.voxel_volume(),
        range: [seg.range.0, seg.range.1],
        mean: seg.mean,
        deviation: seg.deviation,
        triangles: mesh.triangle_count(),
        seconds: start.elapsed().as_secs_f64(),
        centerlines: branches,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "{name}: {} voxels ({:.1} mm³) grew from {} seed{}, values {:.1} to {:.1} (region mean {:.1}, deviation {:.1}); surface of {} triangles{} in {:.2} s",
            r.voxels,
            r.volume,
            args.seed.len(),
            if args.seed.len() == 1 { "" } else { "s" },
            r.range[0],
            r.range[1],
            r.mean,
            r.deviation,
            r.triangles,
            branches.map(|b| format!(", {b} centreline branches")).unwrap_or_default(),
            r.seconds
        );
    }
    eprintln!("wrote {}", args.output.display());
    Ok(())
}

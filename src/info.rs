//! `vena info`: what a model file holds, for people (aligned text) and scripts (`--json`).

use std::path::Path;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;
use vena_camera::Framing;
use vena_mesh::{Loaded, MeshStats, Topology};

use crate::cli::InfoArgs;
use crate::load::load;

/// Everything `vena info` reports about one file.
#[derive(Debug, Serialize)]
pub struct Report {
    pub file: String,
    pub format: String,
    pub file_size: u64,
    /// What its lengths are in: "mm", or null when the file does not say (then every length,
    /// area and volume here is in the model's own units).
    pub units: Option<&'static str>,
    #[serde(skip)]
    pub unit: vena_mesh::units::Units,
    pub vertices: usize,
    pub triangles: usize,
    pub groups: Vec<GroupReport>,
    /// The file's values per vertex.
    pub point_data: Vec<ArrayReport>,
    /// The file's values per cell (each triangle made from a cell has the cell's).
    pub cell_data: Vec<ArrayReport>,
    pub components: u32,
    pub closed_components: u32,
    pub boundary_edges: u64,
    pub non_manifold_edges: u64,
    pub closed: bool,
    pub bounds_min: [f32; 3],
    pub bounds_max: [f32; 3],
    /// Radius of the sphere around the bounding box: the model size that framing and stereo use.
    pub radius: f32,
    /// The camera's distance from the centre when framed in a square 30° view: the default
    /// stereo convergence distance, in model units.
    pub framing_distance: f32,
    /// The default eye separation there (a thirtieth of it).
    pub default_eye_separation: f32,
    pub area: f64,
    /// Enclosed volume of the closed components (null when none is closed).
    pub volume: Option<f64>,
    pub triangles_flipped: u64,
    pub warnings: Vec<String>,
    pub load_ms: f64,
    pub analysis_ms: f64,
    /// Each step of loading and its milliseconds.
    pub timings: Vec<(String, f64)>,
    /// A DICOM folder's series (null for other files).
    pub dicom: Option<DicomReport>,
}

/// What a DICOM folder holds.
#[derive(Debug, Serialize)]
pub struct DicomReport {
    pub series: Vec<SeriesReport>,
    /// Files that are not DICOM images.
    pub skipped_files: usize,
}

#[derive(Debug, Serialize)]
pub struct SeriesReport {
    pub number: Option<i64>,
    pub uid: String,
    pub modality: String,
    pub description: String,
    /// Columns, rows, slices.
    pub size: [u64; 3],
    /// Between columns, between rows, between slices (from their positions), mm.
    pub spacing_mm: [Option<f64>; 3],
    pub files: usize,
    pub transfer_syntaxes: Vec<String>,
    /// Why it cannot be read as a volume (null when it can).
    pub unsupported: Option<String>,
    /// Whether it is the series read.
    pub read: bool,
}

/// The series of a DICOM folder, the one read marked.
fn dicom_report(path: &Path, series: Option<&str>) -> Option<DicomReport> {
    if vena_open::reader_for(path).is_some_and(|r| !r.extensions.contains(&"dcm"))
        || !vena_volume::dicom::is_dicom(path)
    {
        return None;
    }
    let scan = vena_volume::dicom::scan(path).ok()?;
    // A file (not a DICOMDIR) reads its own series, which the files' list does not repeat.
    let index = path.file_name().is_some_and(|n| n.eq_ignore_ascii_case("DICOMDIR"));
    let chosen = vena_volume::dicom::choose(&scan, series)
        .ok()
        .map(|(s, _)| s.uid.clone())
        .filter(|_| path.is_dir() || index || series.is_some());
    Some(DicomReport {
        series: scan
            .series
            .iter()
            .map(|s| SeriesReport {
                number: s.number,
                uid: s.uid.clone(),
                modality: s.modality.clone(),
                description: s.description.clone(),
                size: [u64::from(s.columns), u64::from(s.rows), s.slices as u64],
                spacing_mm: [s.pixel_spacing.map(|p| p[1]), s.pixel_spacing.map(|p| p[0]), s.slice_spacing()],
                files: s.files,
                transfer_syntaxes: s.transfer_syntaxes.clone(),
                unsupported: s.unsupported.clone(),
                read: chosen.as_ref() == Some(&s.uid),
            })
            .collect(),
        skipped_files: scan.skipped_count,
    })
}

/// A data array: its name, where it lives, its components and the range of its values.
#[derive(Debug, Serialize)]
pub struct ArrayReport {
    pub name: String,
    pub association: &'static str,
    pub components: usize,
    /// Least and greatest finite value of any component (null when none is finite).
    pub range: Option<[f32; 2]>,
}

#[derive(Debug, Serialize)]
pub struct GroupReport {
    pub name: String,
    pub triangles: usize,
}

pub fn report(path: &Path, loaded: &Loaded) -> Report {
    let start = Instant::now();
    let mesh = &loaded.mesh;
    let built;
    let topology = match &loaded.topology {
        Some(t) => t,
        None => {
            built = Topology::build(mesh.positions.len(), &mesh.triangles);
            &built
        }
    };
    let stats = MeshStats::compute(mesh, topology);
    let fov = vena_camera::DEFAULT_FOV_Y_DEGREES.to_radians();
    let framing = Framing::for_box(stats.bounds.min, stats.bounds.max, fov, 1.0);
    Report {
        file: path.display().to_string(),
        format: loaded.origin.describe().to_owned(),
        file_size: loaded.file_size,
        units: loaded.units.name(),
        unit: loaded.units,
        vertices: stats.vertices,
        triangles: stats.triangles,
        groups: mesh.groups.iter().map(|g| GroupReport { name: g.name.clone(), triangles: g.len() }).collect(),
        point_data: mesh
            .point_data
            .iter()
            .map(|a| ArrayReport {
                name: a.name.clone(),
                association: "point",
                components: a.components,
                range: a.range(),
            })
            .collect(),
        cell_data: mesh
            .cell_data
            .iter()
            .map(|a| ArrayReport {
                name: a.name.clone(),
                association: "cell",
                components: a.components,
                range: a.range(),
            })
            .collect(),
        components: stats.components,
        closed_components: stats.closed_components,
        boundary_edges: stats.edges.boundary,
        non_manifold_edges: stats.edges.non_manifold,
        closed: stats.is_closed(),
        bounds_min: stats.bounds.min.to_array(),
        bounds_max: stats.bounds.max.to_array(),
        radius: framing.radius,
        framing_distance: framing.distance,
        default_eye_separation: framing.distance * vena_camera::StereoRig::SEPARATION_PER_CONVERGENCE,
        area: stats.area,
        volume: (stats.closed_components > 0).then_some(stats.closed_volume),
        triangles_flipped: loaded.orientation.made_consistent + loaded.orientation.flipped_triangles,
        warnings: mesh.warnings.iter().map(ToString::to_string).collect(),
        load_ms: loaded.elapsed.as_secs_f64() * 1e3,
        analysis_ms: start.elapsed().as_secs_f64() * 1e3,
        timings: loaded.timings.iter().map(|(s, d)| (s.to_string(), d.as_secs_f64() * 1e3)).collect(),
        dicom: None,
    }
}

pub fn run(args: &InfoArgs) -> Result<()> {
    let mut reports = Vec::new();
    let mut failed = None;
    for path in &args.files {
        match load(path, &args.load) {
            Ok(loaded) => {
                let mut r = report(path, &loaded);
                r.dicom = dicom_report(path, args.load.series.as_deref());
                if !args.json {
                    print_text(&r);
                    if args.timings {
                        let steps: Vec<String> = r.timings.iter().map(|(s, ms)| format!("{s} {ms:.1}")).collect();
                        println!("  timings (ms) {}", steps.join(", "));
                    }
                }
                reports.push(r);
            }
            Err(e) if args.files.len() == 1 => return Err(e),
            Err(e) => {
                eprintln!("vena: {e:#}");
                failed = Some(e);
            }
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    }
    match failed {
        Some(_) => anyhow::bail!("some files could not be read"),
        None => Ok(()),
    }
}

/// A point or size, with the decimals `d`.
fn vec3(v: [f32; 3], d: usize) -> String {
    format!("({:.d$}, {:.d$}, {:.d$})", v[0], v[1], v[2])
}

/// Text from a file (group, array and segment names) as it may be printed: control characters
/// escaped, at most 200 characters (the whole description, with every label, may be longer).
fn shown(text: &str, max: usize) -> String {
    vena_mesh::text::printable(text, max)
}

fn print_text(r: &Report) {
    println!("{}", shown(&r.file, 4096));
    let size = if r.file_size > 0 { format!(", {:.1} kB", r.file_size as f64 / 1e3) } else { String::new() };
    println!(
        "  format       {}{size}, loaded in {:.1} ms (+{:.1} ms analysis)",
        shown(&r.format, 64 * 1024),
        r.load_ms,
        r.analysis_ms
    );
    if let Some(d) = &r.dicom {
        let skipped = match d.skipped_files {
            0 => String::new(),
            n => format!(" ({n} files that are not DICOM images skipped)"),
        };
        println!("  DICOM        {} series{skipped}", d.series.len());
        for s in &d.series {
            let mm = |v: Option<f64>| v.map_or_else(|| "?".to_owned(), |v| format!("{v:.3}"));
            let number = s.number.map_or_else(|| "–".to_owned(), |n| n.to_string());
            println!(
                "    {} series {number:>3}  {:<3} {:?}  {}×{}×{} voxels, {}×{}×{} mm, {} files, {}{}",
                if s.read { "*" } else { " " },
                s.modality,
                shown(&s.description, 64),
                s.size[0],
                s.size[1],
                s.size[2],
                mm(s.spacing_mm[0]),
                mm(s.spacing_mm[1]),
                mm(s.spacing_mm[2]),
                s.files,
                s.transfer_syntaxes.join(", "),
                s.unsupported.as_ref().map_or_else(String::new, |w| format!("; cannot be read: {w}"))
            );
            println!("                 {}", s.uid);
        }
        println!("               (* the series read; --series N or UID reads another)");
    }
    println!("  vertices     {}", vena_mesh::stats::thousands(r.vertices as u64));
    println!("  triangles    {}", vena_mesh::stats::thousands(r.triangles as u64));
    println!("  groups       {}", r.groups.len());
    for g in r.groups.iter().take(40) {
        println!(
            "               {} ({} triangles)",
            shown(&g.name, 200),
            vena_mesh::stats::thousands(g.triangles as u64)
        );
    }
    if r.groups.len() > 40 {
        println!("               … and {} more", r.groups.len() - 40);
    }
    for (what, arrays) in [("point data", &r.point_data), ("cell data ", &r.cell_data)] {
        if arrays.is_empty() {
            continue;
        }
        println!("  {what}   {}", arrays.len());
        for a in arrays {
            let range = a.range.map_or_else(|| "no finite value".to_owned(), |[lo, hi]| format!("{lo} to {hi}"));
            println!(
                "               {} ({} component{}, {range})",
                shown(&a.name, 200),
                a.components,
                if a.components == 1 { "" } else { "s" }
            );
        }
    }
    println!("  components   {} ({} closed)", r.components, r.closed_components);
    println!(
        "  edges        {} boundary, {} non-manifold: {}",
        vena_mesh::stats::thousands(r.boundary_edges),
        vena_mesh::stats::thousands(r.non_manifold_edges),
        if r.closed { "closed" } else { "open" }
    );
    let size = [0, 1, 2].map(|k| r.bounds_max[k] - r.bounds_min[k]);
    // Decimals from the model's size: a model in metres keeps its digits.
    let d = vena_mesh::stats::decimals(f64::from(r.radius), 5, 4, 20);
    let u = r.unit;
    match u.unknown_note() {
        None => println!("  units        {}", u.length()),
        Some(_) => println!("  units        model units: the file does not say (--units mm if they are millimetres)"),
    }
    let mm = u.length();
    println!("  bounds       min {}  max {} {mm}", vec3(r.bounds_min, d), vec3(r.bounds_max, d));
    println!("  size         {} {mm}  (bounding sphere radius {:.d$} {mm})", vec3(size, d), r.radius);
    println!(
        "  stereo       framed at distance {:.d$} {mm} (square 30° view): default convergence there, eye separation {:.d$} {mm}",
        r.framing_distance, r.default_eye_separation
    );
    println!("  area         {:.*} {}", vena_mesh::stats::decimals(r.area, 5, 6, 20), r.area, u.area());
    match r.volume {
        Some(v) => {
            println!(
                "  volume       {v:.*} {} (closed components)",
                vena_mesh::stats::decimals(v, 5, 6, 20),
                u.volume()
            )
        }
        None => println!("  volume       none (no closed component)"),
    }
    if r.triangles_flipped > 0 {
        println!("  orientation  {} triangles turned outward", vena_mesh::stats::thousands(r.triangles_flipped));
    }
    if r.warnings.is_empty() {
        println!("  warnings     none");
    } else {
        println!("  warnings     {}", r.warnings.len());
        for w in &r.warnings {
            println!("               {w}");
        }
    }
}

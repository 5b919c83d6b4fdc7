//! `vena sections IN…`: the lumen's sections across the centrelines at steps along every branch,
//! and each branch's stenosis, as a table (CSV), JSON or VTP (the sections as closed polylines),
//! through vena-measure's `along`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::Vec3;
use serde::Serialize;
use vena_measure::along::{self, Along, Stenosis};
use vena_measure::{Picker, Surface};
use vena_mesh::units::Units;

use crate::cli::SectionsArgs;
use crate::load::load;
use crate::measure::significant;

/// One branch's sections and stenosis.
#[derive(Serialize)]
struct BranchSections {
    branch: usize,
    /// The part of the branch the stenosis is taken over (its statistics' part), from its start.
    over: Option<vena_anatomy::Over>,
    /// The distance from the source at the branch's start.
    from_source: f32,
    #[serde(serialize_with = "lean")]
    sections: Vec<Along>,
    stenosis: Option<Stenosis>,
}

/// A section's numbers, without its loop's points (the .vtp has those): the sample's JSON was
/// 20 MB with them.
#[derive(Serialize)]
struct Lean {
    at: f32,
    centre: Vec3,
    direction: Vec3,
    area: f32,
    perimeter: f32,
    diameter: f32,
    min_diameter: f32,
    max_diameter: f32,
    ellipticity: f32,
}

fn lean<S: serde::Serializer>(sections: &[Along], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(sections.iter().map(|a| Lean {
        at: a.at,
        centre: a.centre,
        direction: a.direction,
        area: a.section.area,
        perimeter: a.section.perimeter,
        diameter: a.section.diameter,
        min_diameter: a.section.min_diameter,
        max_diameter: a.section.max_diameter,
        ellipticity: ellipticity(a),
    }))
}

/// One model's sections.
#[derive(Serialize)]
struct Model {
    file: PathBuf,
    units: Option<&'static str>,
    branches: Vec<BranchSections>,
    #[serde(skip)]
    unit: Units,
}

enum Output {
    Csv,
    Json,
    Vtp,
}

pub fn run(args: &SectionsArgs) -> Result<()> {
    let output = match &args.output {
        None => None,
        Some(p) => Some(match p.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).as_deref() {
            Some("csv") => Output::Csv,
            Some("json") => Output::Json,
            Some("vtp") => Output::Vtp,
            _ => bail!("{}: sections are written as .csv, .json or .vtp", p.display()),
        }),
    };
    if let Some(step) = args.step
        && !(step.is_finite() && step > 0.0)
    {
        bail!("--step {step}: give a length above 0");
    }
    if args.input.len() > 1 && matches!(output, Some(Output::Vtp)) {
        bail!("-o .vtp takes one model; several go into one table with -o FILE.csv (or .json)");
    }
    let mut models = Vec::new();
    for input in &args.input {
        models.push(sections_of(input, args)?);
    }
    match (&output, &args.output) {
        (Some(Output::Csv), Some(p)) => write_csv(p, &models)?,
        (Some(Output::Json), Some(p)) => {
            let text = if models.len() == 1 {
                serde_json::to_string_pretty(&models[0])?
            } else {
                serde_json::to_string_pretty(&models)?
            };
            std::fs::write(p, text).with_context(|| format!("{}: cannot write", p.display()))?;
        }
        (Some(Output::Vtp), Some(p)) => write_vtp(p, &models[0])?,
        _ => {}
    }
    if args.json {
        if models.len() == 1 {
            println!("{}", serde_json::to_string_pretty(&models[0])?);
        } else {
            println!("{}", serde_json::to_string_pretty(&models)?);
        }
    } else {
        for m in &models {
            print_summary(m);
        }
    }
    if let Some(p) = &args.output {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

fn sections_of(input: &Path, args: &SectionsArgs) -> Result<Model> {
    let loaded = load(input, &args.load)?;
    let mesh = &loaded.mesh;
    let name = input.display();
    let c = crate::anatomy::compute(input, mesh, &args.ends)?;
    let surface = Surface::new(&mesh.positions, &mesh.triangles).with_context(|| format!("{name}"))?;
    let picker = Picker::new(&mesh.positions, &mesh.triangles).with_context(|| format!("{name}"))?;
    let (bar, report) = crate::load::late_progress_bar();
    let mut branches = Vec::new();
    for (i, b) in c.branches.iter().enumerate() {
        report.report("Taking sections", i as f32 / c.branches.len().max(1) as f32);
        let points: Vec<Vec3> = b.points.iter().map(|&p| Vec3::from(p)).collect();
        // The inscribed radius is there at every point, where a section may not be.
        let radii = &b.inscribed;
        let step = |r: f32| args.step.unwrap_or(r / 5.0);
        let sections = along::sections_along(&surface, &picker, &points, radii, step, || false)
            .with_context(|| format!("{name}: branch {i}"))?;
        let stenosis = b.over.and_then(|o| along::stenosis(&sections, o.from, o.to));
        branches.push(BranchSections {
            branch: i,
            over: b.over,
            from_source: b.from_source.first().copied().unwrap_or(0.0),
            sections,
            stenosis,
        });
    }
    bar.finish_and_clear();
    Ok(Model { file: input.to_path_buf(), units: loaded.units.name(), branches, unit: loaded.units })
}

fn ellipticity(a: &Along) -> f32 {
    a.section.max_diameter / a.section.min_diameter
}

fn write_csv(path: &Path, models: &[Model]) -> Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("{}: cannot write", path.display()))?;
    // The columns' units are those of the first model; a file of other units says so in `units`.
    let units = models.first().map_or(Units::Unknown, |m| m.unit);
    let (mm, mm2) = (units.length(), units.area());
    let header = [
        "file".to_owned(),
        "units".to_owned(),
        "branch".to_owned(),
        "section".to_owned(),
        format!("along_branch ({mm})"),
        format!("from_source ({mm})"),
        format!("x ({mm})"),
        format!("y ({mm})"),
        format!("z ({mm})"),
        format!("area ({mm2})"),
        format!("perimeter ({mm})"),
        format!("equivalent_diameter ({mm})"),
        format!("min_diameter ({mm})"),
        format!("max_diameter ({mm})"),
        "ellipticity".to_owned(),
        "in_statistics".to_owned(),
        "narrowest".to_owned(),
    ];
    w.write_record(&header)?;
    for m in models {
        let file = m.file.display().to_string();
        for b in &m.branches {
            for (k, a) in b.sections.iter().enumerate() {
                let s = &a.section;
                let inside = b.over.is_some_and(|o| (o.from..=o.to).contains(&a.at));
                let narrowest = b.stenosis.as_ref().is_some_and(|st| st.narrowest == k);
                w.write_record([
                    file.clone(),
                    m.unit.length().to_owned(),
                    b.branch.to_string(),
                    k.to_string(),
                    a.at.to_string(),
                    (b.from_source + a.at).to_string(),
                    a.centre.x.to_string(),
                    a.centre.y.to_string(),
                    a.centre.z.to_string(),
                    s.area.to_string(),
                    s.perimeter.to_string(),
                    s.diameter.to_string(),
                    s.min_diameter.to_string(),
                    s.max_diameter.to_string(),
                    ellipticity(a).to_string(),
                    inside.to_string(),
                    narrowest.to_string(),
                ])?;
            }
        }
    }
    w.flush().with_context(|| format!("{}: cannot write", path.display()))
}

fn write_vtp(path: &Path, m: &Model) -> Result<()> {
    use vena_mesh::io::vtp_write::{DataArray, PolyData};
    let mut data = PolyData::default();
    let (mut branch, mut index, mut at, mut area, mut perimeter, mut diameter, mut lo, mut hi, mut ell) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for b in &m.branches {
        for (k, a) in b.sections.iter().enumerate() {
            let first = data.points.len() as u32;
            data.points.extend(a.section.points.iter().map(|p| p.to_array()));
            let mut line: Vec<u32> = (first..data.points.len() as u32).collect();
            line.push(first);
            data.lines.push(line);
            branch.push(b.branch as i32);
            index.push(k as i32);
            at.push(a.at);
            area.push(a.section.area);
            perimeter.push(a.section.perimeter);
            diameter.push(a.section.diameter);
            lo.push(a.section.min_diameter);
            hi.push(a.section.max_diameter);
            ell.push(ellipticity(a));
        }
    }
    data.cell_data = vec![
        DataArray::i32("BranchId", branch),
        DataArray::i32("SectionId", index),
        DataArray::f32("Abscissa", 1, at),
        DataArray::f32("Area", 1, area),
        DataArray::f32("Perimeter", 1, perimeter),
        DataArray::f32("EquivalentDiameter", 1, diameter),
        DataArray::f32("MinDiameter", 1, lo),
        DataArray::f32("MaxDiameter", 1, hi),
        DataArray::f32("Ellipticity", 1, ell),
    ];
    crate::anatomy::write_vtp(path, &data)
}

fn print_summary(m: &Model) {
    let (mm, mm2) = (m.unit.length(), m.unit.area());
    println!("{}:", m.file.display());
    for b in &m.branches {
        let Some(first) = b.sections.first() else {
            println!("  branch {}: no closed section across it", b.branch);
            continue;
        };
        let last = b.sections.last().unwrap_or(first);
        print!(
            "  branch {}: {} sections from {} to {} {mm}",
            b.branch,
            b.sections.len(),
            significant(f64::from(first.at)),
            significant(f64::from(last.at))
        );
        match &b.stenosis {
            None => println!(" (too short for a stenosis: nothing clear of its ends)"),
            Some(s) => {
                print!(
                    "; narrowest {} {mm} across (area {} {mm2}) at {} {mm}",
                    significant(f64::from(s.diameter)),
                    significant(f64::from(s.area)),
                    significant(f64::from(s.at))
                );
                let say = |what: &str, missing: &str, r: &Option<along::Reference>| match r {
                    Some(r) => format!(
                        "; {:.1} % diameter, {:.1} % area against {what} ({} {mm}, {} sections)",
                        r.diameter_reduction_percent,
                        r.area_reduction_percent,
                        significant(f64::from(r.diameter)),
                        r.sections.len()
                    ),
                    None => format!("; no healthy section {missing}"),
                };
                println!(
                    "{}{}",
                    say("the healthy diameter distal to it", "distal to it", &s.distal),
                    say("healthy sections on both sides", "on each side of it", &s.both_sides)
                );
            }
        }
    }
    if let Some(note) = m.unit.unknown_note() {
        println!("({note})");
    }
}

//! `vena centreline` and `vena branches`: the vessel tree of a model, written for VMTK, ParaView
//! and 3D Slicer, and printed for people or scripts.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use vena_anatomy::{Centrelines, Node, Options};
use vena_mesh::{Mesh, WriteFormat};

use vena_anatomy::field::SurfaceField;

use crate::cli::{BranchesArgs, CentrelineArgs, EndsArgs};
use crate::load::{late_progress_bar, load};

pub(crate) fn compute(input: &Path, mesh: &Mesh, ends: &EndsArgs) -> Result<Centrelines> {
    let (bar, report) = late_progress_bar();
    let options = Options {
        ends: ends.ends.as_ref().map(|p| p.0.clone()),
        source: ends.source,
        max_voxels: ends.max_voxels.unwrap_or(0),
        progress: report,
        ..Options::default()
    };
    let result = vena_anatomy::centrelines(mesh, &options);
    bar.finish_and_clear();
    let c = result.with_context(|| format!("{}: cannot compute centrelines", input.display()))?;
    for w in &c.warnings {
        eprintln!("vena: warning: {}: {w}", input.display());
    }
    Ok(c)
}

pub(crate) fn write_vtp(path: &Path, data: &vena_mesh::io::vtp_write::PolyData) -> Result<()> {
    let mut w = BufWriter::new(File::create(path).with_context(|| format!("{}: cannot write", path.display()))?);
    vena_mesh::io::vtp_write::write_polydata(data, &mut w)
        .and_then(|()| w.flush())
        .with_context(|| format!("{}: cannot write", path.display()))
}

fn is_vtp(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("vtp"))
}

pub fn centreline(args: &CentrelineArgs) -> Result<()> {
    if let Some(out) = &args.output
        && !is_vtp(out)
    {
        bail!("{}: centrelines are written as .vtp", out.display());
    }
    if args.input.len() > 1 && (args.output.is_some() || args.json) {
        bail!("-o and --json take one model; several go into one table with --csv FILE");
    }
    let mut tables = crate::morphometry::Tables::default();
    for input in &args.input {
        let loaded = load(input, &args.load)?;
        let start = Instant::now();
        let c = compute(input, &loaded.mesh, &args.ends)?;
        let took = start.elapsed();
        if let Some(out) = &args.output {
            write_vtp(out, &vena_anatomy::centreline_polydata(&c))?;
        }
        let units = loaded.units;
        if args.json {
            /// The centrelines with what their lengths are in ("mm", or null when the file does not say).
            #[derive(serde::Serialize)]
            struct WithUnits<'a> {
                units: Option<&'static str>,
                #[serde(flatten)]
                centrelines: &'a Centrelines,
            }
            println!("{}", serde_json::to_string_pretty(&WithUnits { units: units.name(), centrelines: &c })?);
        } else {
            if args.input.len() > 1 {
                println!("{}:", input.display());
            }
            print_summary(&c, units);
        }
        eprintln!(
            "centrelines of {} in {:.3} s ({} triangles, {:.4} voxel){}",
            input.display(),
            took.as_secs_f64(),
            loaded.mesh.triangle_count(),
            c.voxel,
            args.output.as_ref().map(|o| format!("; wrote {}", o.display())).unwrap_or_default()
        );
        tables.add(input, units, c);
    }
    if let Some(csv) = &args.csv {
        let (branches, forks) = tables.write(csv)?;
        eprintln!("wrote {} and {}", branches.display(), forks.display());
    }
    Ok(())
}

fn node(n: Node) -> String {
    match n {
        Node::End(e) => format!("end {e}"),
        Node::Bifurcation(b) => format!("bifurcation {b}"),
    }
}

fn print_summary(c: &Centrelines, units: vena_mesh::units::Units) {
    let mm = units.length();
    println!(
        "{} ends (source: end {}), {} branches, {} bifurcations; lengths in {mm}{}",
        c.ends.len(),
        c.source,
        c.branches.len(),
        c.bifurcations.len(),
        if units.unknown_note().is_some() {
            " (the file does not say; --units mm if they are millimetres)"
        } else {
            ""
        }
    );
    // A coordinate a millionth of the tree's extent from zero is zero: what float rounding
    // leaves of it would print as 1.904e-6.
    let extent = c.ends.iter().flat_map(|e| e.position).fold(0.0f32, |m, v| m.max(v.abs()));
    let coordinate = |v: f32| g(if v.abs() < 1e-6 * extent { 0.0 } else { v });
    for (i, e) in c.ends.iter().enumerate() {
        let [x, y, z] = e.position;
        println!(
            "  end {i}: {:?} at ({}, {}, {}), radius {} {mm}",
            e.kind,
            coordinate(x),
            coordinate(y),
            coordinate(z),
            g(e.radius)
        );
    }
    for (i, b) in c.branches.iter().enumerate() {
        println!(
            "  branch {i}: {} -> {}, length {} {mm}, tortuosity {:.3}, {}",
            node(b.start),
            node(b.stop),
            g(b.length),
            b.tortuosity,
            radii(b, mm)
        );
    }
    for (i, f) in c.bifurcations.iter().enumerate() {
        let [x, y, z] = f.position.map(|v| if v.abs() < 1e-6 * extent { 0.0 } else { v });
        let angles: Vec<String> =
            f.between_daughters.iter().map(|a| format!("{}-{} {:.1}°", a.a, a.b, a.degrees)).collect();
        println!(
            "  bifurcation {i}: at ({}, {}, {}), radius {} {mm}, daughters {:?}, angles {}",
            g(x),
            g(y),
            g(z),
            g(f.radius),
            f.daughters,
            angles.join(", ")
        );
    }
}

/// A branch's radii over the part where they mean something, with where the least and greatest
/// are (distances along the branch from its start).
fn radii(b: &vena_anatomy::Branch, mm: &str) -> String {
    let Some(over) = b.over else {
        return "radii: none (too short between the zones of its ends)".to_owned();
    };
    let range = |r: Option<vena_anatomy::Range>| match r {
        Some(r) => {
            format!("{} {mm} (min {} at {}, max {} at {})", g(r.mean), g(r.min), g(r.min_at), g(r.max), g(r.max_at))
        }
        None => "none".to_owned(),
    };
    format!(
        "inscribed radius {}, equivalent radius {}, over {}-{} {mm} along it",
        range(b.inscribed_radius),
        range(b.equivalent_radius),
        g(over.from),
        g(over.to)
    )
}

/// A length for people: four significant digits whatever the model's units (at micrometre scale
/// three decimals printed every radius as 0.000).
fn g(x: f32) -> String {
    crate::measure::significant(f64::from(x))
}

pub fn branches(args: &BranchesArgs) -> Result<()> {
    let obj = matches!(WriteFormat::from_path(&args.output, false), Some(WriteFormat::Obj));
    if !obj && !is_vtp(&args.output) {
        bail!("{}: the split surface is written as .vtp or .obj", args.output.display());
    }
    let loaded = load(&args.input, &args.load)?;
    let c = compute(&args.input, &loaded.mesh, &args.ends)?;
    let labels = c.triangle_branches(&loaded.mesh);
    if let Some(csv) = &args.csv {
        let mut tables = crate::morphometry::Tables::default();
        tables.add(&args.input, loaded.units, c.clone());
        let (branches, forks) = tables.write(csv)?;
        eprintln!("wrote {} and {}", branches.display(), forks.display());
    }
    if obj {
        let grouped = vena_anatomy::branch_groups(&loaded.mesh, &labels);
        vena_mesh::save(&grouped, &args.output, WriteFormat::Obj)
            .with_context(|| format!("{}: cannot write", args.output.display()))?;
    } else {
        write_vtp(&args.output, &vena_anatomy::surface_polydata(&loaded.mesh, &labels))?;
    }
    eprintln!("wrote {} ({} triangles in {} branches)", args.output.display(), labels.len(), c.branches.len());
    Ok(())
}

/// `mesh` with its groups from `groups`: the connected parts or the branches (centrelines
/// computed), or `None` for the file's own.
pub fn regroup(input: &Path, mesh: &Mesh, groups: crate::cli::Groups) -> Result<Option<Mesh>> {
    use vena_mesh::regroup::{Labels, apply};
    let labels = match groups {
        crate::cli::Groups::File => return Ok(None),
        crate::cli::Groups::Parts => Labels::parts(mesh),
        crate::cli::Groups::Branches => {
            let c = compute(input, mesh, &EndsArgs { ends: None, source: None, max_voxels: None })?;
            vena_anatomy::branch_labels(&c.triangle_branches(mesh))
        }
    };
    Ok(Some(apply(mesh, &labels).0))
}

/// The point-data arrays `vena convert --fields` writes, with the names ParaView's own filters use
/// (the centrelines, when two fields need them, are computed once).
pub fn fields(input: &Path, mesh: &Mesh, names: &[SurfaceField]) -> Result<Vec<vena_mesh::io::vtp_write::DataArray>> {
    use vena_mesh::io::vtp_write::DataArray;
    let curvature = names
        .iter()
        .any(|n| matches!(n, SurfaceField::MeanCurvature | SurfaceField::GaussianCurvature))
        .then(|| vena_mesh::fields::curvatures(mesh));
    let vessel = if names.iter().any(|n| n.needs_centrelines()) {
        let c = compute(input, mesh, &EndsArgs { ends: None, source: None, max_voxels: None })?;
        Some(c.vertex_fields(mesh))
    } else {
        None
    };
    let mut out = Vec::new();
    for &name in names {
        let values = match (name, &curvature, &vessel) {
            (SurfaceField::MeanCurvature, Some((mean, _)), _) => mean.clone(),
            (SurfaceField::GaussianCurvature, Some((_, gauss)), _) => gauss.clone(),
            (SurfaceField::Radius, _, Some((radius, _))) => radius.clone(),
            (SurfaceField::Branch, _, Some((_, branch))) => {
                out.push(DataArray::i32(name.array_name(), branch.iter().map(|&b| b as i32).collect()));
                continue;
            }
            _ => continue,
        };
        out.push(DataArray::f32(name.array_name(), 1, values));
    }
    Ok(out)
}

/// The values a picture is coloured by, and what a legend would say about them.
pub struct Colouring {
    pub values: Vec<f32>,
    pub text: String,
    /// What the legend calls the field, and the values' least and greatest.
    pub title: String,
    pub full: [f32; 2],
}

/// Computes `field` on `mesh` and chooses the map and range ([`vena_render::ColourBy::automatic`]
/// unless given).
pub fn colour_by(
    input: &Path,
    mesh: &Mesh,
    units: vena_mesh::units::Units,
    source: &vena_anatomy::field::ColourSource,
    map: Option<vena_render::ColourMap>,
    range: Option<[f32; 2]>,
) -> Result<(vena_render::ColourBy, Colouring)> {
    let (bar, report) = late_progress_bar();
    let options = Options { progress: report, ..Options::default() };
    let values = source.values(mesh, &options, None);
    bar.finish_and_clear();
    let (values, labels) =
        values.with_context(|| format!("{}: cannot colour by {}", input.display(), source.label()))?;
    let Some((automatic, full)) = vena_render::ColourBy::automatic(&values, labels, map) else {
        bail!("{}: {} has no value anywhere on this model", input.display(), source.label());
    };
    let (map, range) = (automatic.map, range.unwrap_or(automatic.range));
    let text = format!(
        "coloured by {} ({}, {:.4} to {:.4}; values {:.4} to {:.4})",
        source.title(units),
        map.name(),
        range[0],
        range[1],
        full[0],
        full[1]
    );
    Ok((vena_render::ColourBy { map, range }, Colouring { values, text, title: source.title(units), full }))
}

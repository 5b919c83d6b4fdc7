//! `vena case …`: the case library from the command line, through vena-cases. Every command that
//! changes the library prints its success only after the change is committed.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result};
use vena_cases::{CaseStore, Landmark, Library, NewCase, NewFile};

use crate::cli::{CaseArgs, CaseCommand, LoadArgs};

/// Prints a line; a reader that went away (a closed pipe) is no error, the change is committed.
/// A line of text for people: what came from a case (names, notes, labels, imported from
/// anywhere) has its control characters escaped, so it cannot act on the terminal or fake lines.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), "{}", vena_mesh::text::escape_controls(&format!($($t)*)));
    }};
}

/// JSON as serde writes it (its strings already escape what must be).
macro_rules! say_json {
    ($value:expr) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), "{}", $value);
    }};
}

fn library(args: &CaseArgs) -> Result<Library> {
    let dir = match &args.library {
        Some(d) => d.clone(),
        None => vena_cases::default_dir()
            .context("no data directory on this system: give --library DIR or set VENA_LIBRARY")?,
    };
    Ok(Library::open(&dir)?)
}

pub fn run(args: &CaseArgs) -> Result<()> {
    let mut lib = library(args)?;
    match &args.command {
        CaseCommand::Add { files, name, fields, note, link, json } => {
            let name = name.clone().unwrap_or_else(|| {
                files[0].file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "case".to_owned())
            });
            let new = NewCase {
                name,
                fields: fields.iter().cloned().collect::<BTreeMap<_, _>>(),
                notes: note.iter().map(|n| n.as_str().into()).collect(),
                files: files.iter().map(|f| NewFile { path: f.clone(), link: *link, ..Default::default() }).collect(),
                ..Default::default()
            };
            let id = lib.add_case(&new)?;
            if *json {
                say_json!(serde_json::json!({ "id": id }));
            } else {
                say!("{id}");
            }
        }
        CaseCommand::List { search, json } => {
            let cases = lib.list(search.as_deref())?;
            if *json {
                say_json!(serde_json::to_string_pretty(&cases)?);
            } else {
                for c in &cases {
                    let fields: Vec<String> = c.fields.iter().map(|(k, v)| format!("{k}={v}")).collect();
                    say!(
                        "{:>6}  {}  {}  [{}]  {} notes, {} landmarks  {}",
                        c.id,
                        c.modified,
                        c.name,
                        c.files.join(", "),
                        c.notes,
                        c.landmarks,
                        fields.join(" ")
                    );
                }
                if cases.is_empty() {
                    eprintln!("no cases{}", search.as_ref().map(|s| format!(" match '{s}'")).unwrap_or_default());
                }
            }
        }
        CaseCommand::Show { id, json } => {
            let c = lib.case(*id)?;
            if *json {
                say_json!(serde_json::to_string_pretty(&c)?);
            } else {
                say!("case {}: {} (made {}, changed {})", c.id, c.name, c.created, c.modified);
                for (k, v) in &c.fields {
                    say!("  {k}: {v}");
                }
                for f in &c.files {
                    let at = match &f.storage {
                        vena_cases::Storage::Copied => "copied into the library".to_owned(),
                        vena_cases::Storage::Linked(p) => format!("linked at {}", p.display()),
                    };
                    say!("  file {} ({} bytes, {}, {at}, blake3 {})", f.name, f.size, f.space.name(), &f.hash[..16]);
                }
                for n in &c.notes {
                    say!("  note {}: {}", n.created, n.text);
                }
                for l in &c.landmarks {
                    let p = l.position;
                    say!(
                        "  landmark {} at {:.4}, {:.4}, {:.4}{}",
                        l.label,
                        p[0],
                        p[1],
                        p[2],
                        if l.comment.is_empty() { String::new() } else { format!(": {}", l.comment) }
                    );
                }
                for m in &c.measurements {
                    say!("  {} {}: {:.4} {}", m.kind.name(), m.label, m.value, m.unit);
                }
                for v in &c.views {
                    say!("  view {}", v.name);
                }
            }
        }
        CaseCommand::Note { id, text } => {
            lib.add_note(*id, text)?;
            say!("saved the note to case {id}");
        }
        CaseCommand::Landmark { id, at, label, comment, no_snap } => {
            let position = if *no_snap { *at } else { snap(&lib, *id, at.map(|v| v as f32))? };
            lib.add_landmark(*id, &Landmark { label: label.clone(), comment: comment.clone(), position, file: 0 })?;
            say!("saved landmark {label} at {:.4}, {:.4}, {:.4} to case {id}", position[0], position[1], position[2]);
        }
        CaseCommand::Markups { id, file } => {
            let case = lib.case(*id)?;
            let space = case.files.first().map(|f| f.space).unwrap_or_default();
            let got = vena_cases::markups::read(file, space).map_err(|e| anyhow::anyhow!(e))?;
            for s in &got.skipped {
                eprintln!("vena: {}: left out: {s}", file.display());
            }
            // Appended in one change: a landmark saved meanwhile by another command stays.
            let added = vena_cases::Annotations {
                landmarks: got.landmarks.clone(),
                measurements: got.lines.clone(),
                ..Default::default()
            };
            lib.add_annotations(*id, &added)?;
            say!(
                "saved {} landmarks and {} lines from {} to case {id}",
                got.landmarks.len(),
                got.lines.len(),
                file.display()
            );
        }
        CaseCommand::Remove { id } => {
            lib.remove(*id)?;
            say!("removed case {id}");
        }
        CaseCommand::Export { id, dir } => {
            vena_cases::exchange::export(&lib, *id, dir)?;
            say!("wrote case {id} to {}", dir.display());
        }
        CaseCommand::Import { dir } => {
            let id = vena_cases::exchange::import(&mut lib, dir)?;
            say!("{id}");
        }
        CaseCommand::Check { clean } => {
            if *clean {
                for line in lib.clean()? {
                    say!("{line}");
                }
            }
            let r = lib.check()?;
            for p in &r.problems {
                say!("{p}");
            }
            if !r.problems.is_empty() {
                anyhow::bail!("{} problems in {} cases ({} files checked)", r.problems.len(), r.cases, r.files_checked);
            }
            say!("the library is sound: {} cases, {} files checked", r.cases, r.files_checked);
        }
    }
    Ok(())
}

/// The surface point of the case's first model nearest `at`.
fn snap(lib: &Library, id: i64, at: [f32; 3]) -> Result<[f64; 3]> {
    let case = lib.case(id)?;
    let file =
        case.files.first().with_context(|| format!("case {id} has no model to put the landmark on (use --no-snap)"))?;
    let path: PathBuf = lib.open_file(file)?;
    let load = LoadArgs {
        keep_winding: true,
        file_normals: true,
        label: None,
        level: None,
        inside: None,
        labels: false,
        grey: false,
        smooth: vena_volume::surface::DEFAULT_SMOOTHING,
        decimate: None,
        units: None,
        series: None,
    };
    let loaded = crate::load::load(&path, &load)?;
    crate::measure::near_model(&format!("case {id}: --at"), at, &loaded.mesh.bounds())?;
    let picker = vena_measure::Picker::new(&loaded.mesh.positions, &loaded.mesh.triangles)?;
    Ok(picker.closest(glam::Vec3::from(at)).point.to_array().map(f64::from))
}

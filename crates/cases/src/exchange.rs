//! A case as a directory, to move it between libraries or hand it to other tools:
//!
//! ```text
//! case.json            the case (schema below)
//! models/NAME          each model file, byte for byte
//! landmarks.mrk.json   the landmarks of the first model as a Slicer point list (landmarks-K.mrk.json
//!                      for the K-th model, counting from 1)
//! lines.mrk.json       the straight distances as Slicer lines
//! ```
//!
//! `case.json` (`"format": "vena-case"`, `"version": 1`): `name`; `created` (when the case was
//! made, ISO 8601 UTC); `fields` (string → string);
//! `notes` [{`created`, `text`}]; `files` [{`path` (relative, under `models/`), `name`, `blake3`
//! (hex), `size` (bytes), `space` ("LPS" or "RAS")}]; `landmarks` [{`label`, `comment`,
//! `position` [x, y, z] in the file's coordinates, `file` (index into `files`)}];
//! `measurements` [{`kind` (distance, surface-distance, diameter, angle), `label`, `comment`,
//! `points`, `value`, `unit`, `file`}]; `views` [{`name`, `state` (the viewer's camera and
//! display settings)}].
//!
//! Import trusts nothing in the directory: `case.json` and every model must be plain files inside
//! it (no `..`, no absolute paths, no symbolic links), sizes and hashes must match, and the JSON
//! is bounded in size; all of it is checked before anything is written.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::space::Space;
use crate::{
    Annotations, CaseError, CaseId, CaseStore, Landmark, Measurement, MeasurementKind, NewCase, NewFile, NewNote, Note,
    SavedView, files, hooks, markups,
};

/// The most `case.json` may hold.
pub const MAX_CASE_JSON: u64 = 16 << 20;

#[derive(Debug, Serialize, Deserialize)]
struct CaseJson {
    format: String,
    version: u32,
    name: String,
    /// When the case was made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    created: Option<String>,
    #[serde(default)]
    fields: BTreeMap<String, String>,
    #[serde(default)]
    notes: Vec<Note>,
    #[serde(default)]
    files: Vec<FileJson>,
    #[serde(default)]
    landmarks: Vec<Landmark>,
    #[serde(default)]
    measurements: Vec<Measurement>,
    #[serde(default)]
    views: Vec<SavedView>,
}

#[derive(Debug, Serialize, Deserialize)]
struct FileJson {
    path: String,
    name: String,
    blake3: String,
    size: u64,
    #[serde(default)]
    space: Space,
}

/// Writes case `id` into `dir` (which must not exist yet, or be empty). The case is written
/// into a folder beside `dir` and renamed into place at the end, so a failed export leaves
/// nothing behind and a retry starts clean.
pub fn export(store: &dyn CaseStore, id: CaseId, dir: &Path) -> Result<(), CaseError> {
    let case = store.case(id)?;
    let existed = dir.exists();
    if existed && std::fs::read_dir(dir).map_err(CaseError::io(dir))?.next().is_some() {
        return Err(CaseError::Invalid(format!("{}: not empty; export into a new directory", dir.display())));
    }
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "case".to_owned());
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let partial = parent.join(format!(".{name}.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&partial);
    std::fs::create_dir_all(&partial).map_err(CaseError::io(&partial))?;
    let result = write_case(store, &case, &partial).and_then(|()| {
        if existed {
            std::fs::remove_dir(dir).map_err(CaseError::io(dir))?;
        }
        std::fs::rename(&partial, dir).map_err(CaseError::io(dir))
    });
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&partial);
    }
    result
}

fn write_case(store: &dyn CaseStore, case: &crate::Case, dir: &Path) -> Result<(), CaseError> {
    let models = dir.join("models");
    std::fs::create_dir_all(&models).map_err(CaseError::io(&models))?;
    let names = file_names(case.files.iter().map(|f| f.name.as_str()));
    let mut files_json = Vec::new();
    for (f, name) in case.files.iter().zip(names) {
        let from = store.locate(f)?;
        // Hashed as it is copied, in one pass: the copy holds exactly the bytes that were checked.
        files::copy_verified(&from, &models.join(&name), &f.name, &f.hash)?;
        files_json.push(FileJson {
            path: format!("models/{name}"),
            name: f.name.clone(),
            blake3: f.hash.clone(),
            size: f.size,
            space: f.space,
        });
    }
    let json = CaseJson {
        format: "vena-case".into(),
        version: 1,
        name: case.name.clone(),
        created: Some(case.created.clone()),
        fields: case.fields.clone(),
        notes: case.notes.clone(),
        files: files_json,
        landmarks: case.landmarks.clone(),
        measurements: case.measurements.clone(),
        views: case.views.clone(),
    };
    write_json(&dir.join("case.json"), &serde_json::to_value(&json).map_err(|e| CaseError::Invalid(e.to_string()))?)?;
    let space_of = |file: u32| case.files.get(file as usize).map(|f| f.space).unwrap_or_default();
    let sets: std::collections::BTreeSet<u32> = case.landmarks.iter().map(|l| l.file).collect();
    for file in sets {
        let set: Vec<Landmark> = case.landmarks.iter().filter(|l| l.file == file).cloned().collect();
        let name = if file == 0 { "landmarks.mrk.json".to_owned() } else { format!("landmarks-{}.mrk.json", file + 1) };
        write_json(&dir.join(name), &markups::landmarks_json(&set, space_of(file)))?;
    }
    // Each line in the system of the model it was measured on.
    let lines: Vec<(&Measurement, Space)> = case
        .measurements
        .iter()
        .filter(|m| m.kind == MeasurementKind::Distance)
        .map(|m| (m, space_of(m.file)))
        .collect();
    if !lines.is_empty() {
        write_json(&dir.join("lines.mrk.json"), &markups::lines_json(&lines))?;
    }
    if let Some(png) = &case.thumbnail {
        let p = dir.join("thumbnail.png");
        std::fs::write(&p, png).map_err(CaseError::io(&p))?;
    }
    Ok(())
}

/// A file name under `models/` for each stored name, no two alike even where case is ignored
/// (macOS, Windows), and a renamed one never taking another file's own name: of `a.obj`,
/// `sub/a.obj` and `2-a.obj`, the second becomes `5-a.obj`.
fn file_names<'a>(names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let names: Vec<String> = names.map(sanitise).collect();
    let mut taken: std::collections::HashSet<String> = std::collections::HashSet::new();
    let mut out = Vec::with_capacity(names.len());
    for (k, base) in names.iter().enumerate() {
        let mut name = base.clone();
        let mut n = k + 1;
        while taken.contains(&name.to_lowercase())
            || (name != *base && names.iter().any(|b| b.eq_ignore_ascii_case(&name)))
        {
            name = format!("{n}-{base}");
            n += names.len();
        }
        taken.insert(name.to_lowercase());
        out.push(name);
    }
    out
}

/// Adds the case in `dir` (as [`export`] writes it) to the library; returns its new id.
pub fn import(store: &mut dyn CaseStore, dir: &Path) -> Result<CaseId, CaseError> {
    let bad = |reason: String| CaseError::Import { path: dir.to_owned(), reason };
    let root = dir.canonicalize().map_err(CaseError::io(dir))?;
    let case_json = inside(&root, "case.json").map_err(&bad)?;
    let meta = std::fs::metadata(&case_json).map_err(CaseError::io(&case_json))?;
    if meta.len() > MAX_CASE_JSON {
        return Err(bad(format!("case.json is {} bytes; at most {MAX_CASE_JSON} are read", meta.len())));
    }
    let text = std::fs::read_to_string(&case_json).map_err(CaseError::io(&case_json))?;
    let json: CaseJson = serde_json::from_str(&text).map_err(|e| bad(format!("case.json: {e}")))?;
    if json.format != "vena-case" || json.version != 1 {
        return Err(bad(format!(
            "case.json is \"{}\" version {}, not a vena-case of version 1",
            json.format, json.version
        )));
    }
    if json.name.trim().is_empty() {
        return Err(bad("case.json: the case has no name".into()));
    }
    let mut paths = Vec::new();
    for (k, f) in json.files.iter().enumerate() {
        let path = inside(&root, &f.path).map_err(|r| bad(format!("file {}: {r}", k + 1)))?;
        // The hash and size are checked on the copy as it is made, from one handle that does
        // not follow a symbolic link: a file swapped after the checks above is refused.
        paths.push(NewFile {
            path,
            link: false,
            name: Some(f.name.clone()),
            space: Some(f.space),
            expect: Some((f.blake3.clone(), f.size)),
        });
    }
    let count = json.files.len() as u32;
    if let Some(l) = json.landmarks.iter().find(|l| l.file >= count.max(1)) {
        return Err(bad(format!("landmark '{}' names file {}, but the case has {count}", l.label, l.file)));
    }
    if let Some(m) = json.measurements.iter().find(|m| m.file >= count.max(1) || !m.value.is_finite()) {
        return Err(bad(format!("measurement '{}' names a file the case lacks or has no finite value", m.label)));
    }
    let thumbnail = match inside(&root, "thumbnail.png") {
        Ok(p) => Some(read_thumbnail(&p).map_err(&bad)?),
        Err(_) => None,
    };
    let new = NewCase {
        name: json.name,
        fields: json.fields,
        notes: json.notes.into_iter().map(|n| NewNote { text: n.text, created: Some(n.created) }).collect(),
        created: json.created,
        files: paths,
        annotations: Annotations {
            landmarks: json.landmarks,
            measurements: json.measurements,
            views: json.views,
            thumbnail,
        },
    };
    hooks::at("import-checked");
    store.add_case(&new).map_err(|e| match e {
        CaseError::Import { path, reason } => {
            let at = path.strip_prefix(&root).unwrap_or(&path).display().to_string();
            bad(format!("{at}: {reason}"))
        }
        CaseError::Invalid(reason) => bad(reason),
        other => other,
    })
}

/// The most a thumbnail may hold.
const MAX_THUMBNAIL: u64 = 4 << 20;

fn read_thumbnail(path: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read as _;
    let file = files::open_regular(path, false).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    file.take(MAX_THUMBNAIL + 1).read_to_end(&mut bytes).map_err(|e| format!("thumbnail.png: {e}"))?;
    if bytes.len() as u64 > MAX_THUMBNAIL {
        return Err(format!("thumbnail.png is more than {MAX_THUMBNAIL} bytes"));
    }
    if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        return Err("thumbnail.png is not a PNG".to_owned());
    }
    Ok(bytes)
}

/// `relative` as a plain file inside `root`: no absolute path, no `..`, no symbolic link anywhere
/// along it.
fn inside(root: &Path, relative: &str) -> Result<PathBuf, String> {
    let rel = Path::new(relative);
    if relative.is_empty() || rel.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(format!("'{relative}' is not a plain relative path inside the directory"));
    }
    let mut at = root.to_owned();
    for c in rel.components() {
        at.push(c);
        let meta = std::fs::symlink_metadata(&at).map_err(|e| format!("'{relative}': {e}"))?;
        if meta.file_type().is_symlink() {
            return Err(format!("'{relative}' goes through a symbolic link"));
        }
    }
    if !std::fs::symlink_metadata(&at).is_ok_and(|m| m.is_file()) {
        return Err(format!("'{relative}' is not a file"));
    }
    Ok(at)
}

/// A stored name as a plain file name.
fn sanitise(name: &str) -> String {
    let base = Path::new(name).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let clean: String = base.chars().map(|c| if c.is_control() || c == '/' || c == '\\' { '_' } else { c }).collect();
    if clean.is_empty() || clean == "." || clean == ".." { "model".to_owned() } else { clean }
}

fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), CaseError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CaseError::Invalid(e.to_string()))?;
    std::fs::write(path, text + "\n").map_err(CaseError::io(path))
}

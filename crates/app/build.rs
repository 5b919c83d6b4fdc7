//! Generates the licence list shown under Help → Licences from the real dependency graph: every
//! crate linked into the `vena` binary (normal dependencies, this target), with its licence
//! expression and the licence files it ships. Uses `cargo metadata` on the workspace's Cargo.lock.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

struct Crate {
    name: String,
    version: String,
    license: String,
    repository: String,
    texts: Vec<(String, usize)>,
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let root = manifest.join("../..");
    println!("cargo::rerun-if-changed={}", root.join("Cargo.lock").display());
    println!("cargo::rerun-if-changed=build.rs");
    for f in ["LICENSE-MIT", "LICENSE-APACHE"] {
        println!("cargo::rerun-if-changed={}", root.join(f).display());
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default()).join("licences.rs");
    let code = match generate(&root) {
        Ok(code) => code,
        Err(e) => {
            println!("cargo::warning=the licence list could not be generated: {e}");
            format!(
                "pub static TEXTS: &[&str] = &[];\npub static CRATES: &[Crate] = &[];\npub static PROBLEM: Option<&str> = Some({:?});\n",
                e
            )
        }
    };
    std::fs::write(out, code).unwrap_or_else(|e| panic!("cannot write the licence list: {e}"));
}

fn metadata(root: &Path, offline: bool) -> Result<serde_json::Value, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let target = std::env::var("TARGET").unwrap_or_default();
    let mut cmd = Command::new(cargo);
    cmd.arg("metadata").arg("--format-version=1").arg("--locked").arg("--manifest-path").arg(root.join("Cargo.toml"));
    if !target.is_empty() {
        cmd.arg("--filter-platform").arg(target);
    }
    if offline {
        cmd.arg("--offline");
    }
    let output = cmd.output().map_err(|e| format!("cargo metadata did not run: {e}"))?;
    if !output.status.success() {
        return Err(format!("cargo metadata failed: {}", String::from_utf8_lossy(&output.stderr).trim()));
    }
    serde_json::from_slice(&output.stdout).map_err(|e| format!("cargo metadata printed no JSON: {e}"))
}

fn generate(root: &Path) -> Result<String, String> {
    let meta = metadata(root, true).or_else(|_| metadata(root, false))?;
    let packages = meta["packages"].as_array().ok_or("no packages")?;
    let by_id: HashMap<&str, &serde_json::Value> =
        packages.iter().filter_map(|p| Some((p["id"].as_str()?, p))).collect();
    let binary = packages
        .iter()
        .find(|p| p["name"] == "vena" && p["source"].is_null())
        .and_then(|p| p["id"].as_str())
        .ok_or("no `vena` package in the workspace")?;
    let nodes: HashMap<&str, &serde_json::Value> = meta["resolve"]["nodes"]
        .as_array()
        .ok_or("no resolve graph")?
        .iter()
        .filter_map(|n| Some((n["id"].as_str()?, n)))
        .collect();
    // Normal dependencies, transitively: what is compiled into the binary.
    let mut linked: HashSet<&str> = HashSet::new();
    let mut stack = vec![binary];
    while let Some(id) = stack.pop() {
        if !linked.insert(id) {
            continue;
        }
        let Some(node) = nodes.get(id) else { continue };
        for dep in node["deps"].as_array().into_iter().flatten() {
            let normal = dep["dep_kinds"].as_array().into_iter().flatten().any(|k| k["kind"].is_null());
            if let (true, Some(pkg)) = (normal, dep["pkg"].as_str()) {
                stack.push(pkg);
            }
        }
    }
    let mut texts: Vec<String> = Vec::new();
    let mut text_index: HashMap<String, usize> = HashMap::new();
    let mut crates: BTreeMap<(String, String), Crate> = BTreeMap::new();
    for id in &linked {
        let p = by_id.get(id).ok_or_else(|| format!("package {id} missing from the metadata"))?;
        let name = p["name"].as_str().unwrap_or_default().to_owned();
        let version = p["version"].as_str().unwrap_or_default().to_owned();
        let dir = Path::new(p["manifest_path"].as_str().unwrap_or_default())
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        // The workspace's own crates share the licence files at its root.
        let dir = if p["source"].is_null() { root.to_path_buf() } else { dir };
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map(|rd| {
                rd.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|f| f.is_file())
                    .filter(|f| {
                        let n = f.file_name().map(|n| n.to_string_lossy().to_uppercase()).unwrap_or_default();
                        ["LICENSE", "LICENCE", "COPYING", "NOTICE", "UNLICENSE", "COPYRIGHT"]
                            .iter()
                            .any(|k| n.starts_with(k))
                    })
                    .collect()
            })
            .unwrap_or_default();
        if let Some(extra) = p["license_file"].as_str() {
            files.push(dir.join(extra));
        }
        files.sort();
        files.dedup();
        let mut entry_texts = Vec::new();
        for f in files {
            let Ok(text) = std::fs::read_to_string(&f) else { continue };
            let text: String = text.chars().take(64 * 1024).collect();
            let index = *text_index.entry(text.clone()).or_insert_with(|| {
                texts.push(text);
                texts.len() - 1
            });
            entry_texts.push((f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(), index));
        }
        crates.insert(
            (name.clone(), version.clone()),
            Crate {
                name,
                version,
                license: p["license"].as_str().unwrap_or("(not stated)").to_owned(),
                repository: p["repository"].as_str().unwrap_or_default().to_owned(),
                texts: entry_texts,
            },
        );
    }
    let mut code = String::new();
    code.push_str("pub static TEXTS: &[&str] = &[\n");
    for t in &texts {
        let _ = writeln!(code, "    {t:?},");
    }
    code.push_str("];\npub static CRATES: &[Crate] = &[\n");
    for c in crates.values() {
        let texts: Vec<String> = c.texts.iter().map(|(f, i)| format!("({f:?}, {i})")).collect();
        let _ = writeln!(
            code,
            "    Crate {{ name: {:?}, version: {:?}, license: {:?}, repository: {:?}, texts: &[{}] }},",
            c.name,
            c.version,
            c.license,
            c.repository,
            texts.join(", ")
        );
    }
    code.push_str("];\npub static PROBLEM: Option<&str> = None;\n");
    Ok(code)
}

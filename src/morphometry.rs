//! `--csv`: the vessel trees of one or more models as tables for statistics, one row per branch
//! (FILE) and one per bifurcation (FILE's name with `-bifurcations` before its extension), with a
//! `file` column so that a study's models go in one table, and a `units` column ("mm", or
//! "model units" when the file does not say).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use vena_anatomy::{Centrelines, Node, Range};
use vena_mesh::units::Units;

/// The trees of a batch, in the order the files were given.
#[derive(Default)]
pub struct Tables {
    trees: Vec<(String, Units, Centrelines)>,
}

const BRANCH_COLUMNS: [&str; 23] = [
    "file",
    "units",
    "branch",
    "start",
    "stop",
    "parent",
    "length",
    "tortuosity",
    "turn_from_parent_deg",
    "over_from",
    "over_to",
    "inscribed_mean",
    "inscribed_min",
    "inscribed_min_at",
    "inscribed_max",
    "inscribed_max_at",
    "equivalent_mean",
    "equivalent_min",
    "equivalent_min_at",
    "equivalent_max",
    "equivalent_max_at",
    "from_source_start",
    "from_source_stop",
];

const BIFURCATION_COLUMNS: [&str; 10] =
    ["file", "units", "bifurcation", "x", "y", "z", "radius", "parent", "daughters", "daughter_angles_deg"];

/// A number as written (shortest exact float), or an empty cell for NaN or none.
fn cell(v: Option<f32>) -> String {
    v.filter(|v| v.is_finite()).map(|v| v.to_string()).unwrap_or_default()
}

fn node(n: Node) -> String {
    match n {
        Node::End(e) => format!("end {e}"),
        Node::Bifurcation(b) => format!("bifurcation {b}"),
    }
}

/// `path` with `-bifurcations` before its extension.
pub fn bifurcations_path(path: &Path) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match path.extension() {
        Some(e) => format!("{stem}-bifurcations.{}", e.to_string_lossy()),
        None => format!("{stem}-bifurcations"),
    };
    path.with_file_name(name)
}

impl Tables {
    pub fn add(&mut self, file: &Path, units: Units, c: Centrelines) {
        self.trees.push((file.display().to_string(), units, c));
    }

    /// Writes the branch table to `path` and the bifurcation table beside it; returns both paths.
    pub fn write(&self, path: &Path) -> Result<(PathBuf, PathBuf)> {
        let forks = bifurcations_path(path);
        let mut w = csv::Writer::from_path(path).with_context(|| format!("{}: cannot write", path.display()))?;
        w.write_record(BRANCH_COLUMNS)?;
        for (file, units, c) in &self.trees {
            for (i, b) in c.branches.iter().enumerate() {
                let range = |r: Option<Range>| {
                    let r = r.as_ref();
                    [r.map(|r| r.mean), r.map(|r| r.min), r.map(|r| r.min_at), r.map(|r| r.max), r.map(|r| r.max_at)]
                };
                let turn =
                    c.bifurcations.iter().flat_map(|f| &f.from_parent).find(|a| a.branch == i).map(|a| a.degrees);
                let mut row = vec![
                    file.clone(),
                    units.length().to_owned(),
                    i.to_string(),
                    node(b.start),
                    node(b.stop),
                    b.parent.map(|p| p.to_string()).unwrap_or_default(),
                    cell(Some(b.length)),
                    cell(Some(b.tortuosity)),
                    cell(turn),
                    cell(b.over.map(|o| o.from)),
                    cell(b.over.map(|o| o.to)),
                ];
                row.extend(range(b.inscribed_radius).map(cell));
                row.extend(range(b.equivalent_radius).map(cell));
                row.push(cell(b.from_source.first().copied()));
                row.push(cell(b.from_source.last().copied()));
                w.write_record(&row)?;
            }
        }
        w.flush().with_context(|| format!("{}: cannot write", path.display()))?;
        let mut w = csv::Writer::from_path(&forks).with_context(|| format!("{}: cannot write", forks.display()))?;
        w.write_record(BIFURCATION_COLUMNS)?;
        for (file, units, c) in &self.trees {
            for (i, f) in c.bifurcations.iter().enumerate() {
                let [x, y, z] = f.position;
                let daughters: Vec<String> = f.daughters.iter().map(ToString::to_string).collect();
                let angles: Vec<String> =
                    f.between_daughters.iter().map(|a| format!("{}-{}:{}", a.a, a.b, a.degrees)).collect();
                w.write_record([
                    file.clone(),
                    units.length().to_owned(),
                    i.to_string(),
                    cell(Some(x)),
                    cell(Some(y)),
                    cell(Some(z)),
                    cell(Some(f.radius)),
                    f.parent.map(|p| p.to_string()).unwrap_or_default(),
                    daughters.join(";"),
                    angles.join(";"),
                ])?;
            }
        }
        w.flush().with_context(|| format!("{}: cannot write", forks.display()))?;
        Ok((path.to_owned(), forks))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bifurcation_table_goes_beside_the_branch_table() {
        assert_eq!(bifurcations_path(Path::new("out/study.csv")), Path::new("out/study-bifurcations.csv"));
        assert_eq!(bifurcations_path(Path::new("t")), Path::new("t-bifurcations"));
        assert_eq!(cell(Some(f32::NAN)), "");
        assert_eq!(cell(Some(1.5)), "1.5");
    }
}

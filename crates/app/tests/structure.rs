//! The viewer crate's modules form no cycle: each module names only modules below it, so a
//! feature can be read (and changed) without the whole app (issue 26, part 3).

use std::collections::{BTreeMap, BTreeSet};

/// The modules each module of src/ names (`crate::x` in code, `use crate::{x, y}`), comments left out.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    let names: BTreeSet<String> = files.iter().map(|p| p.file_stem().unwrap().to_string_lossy().into_owned()).collect();
    let mut graph = BTreeMap::new();
    for path in &files {
        let me = path.file_stem().unwrap().to_string_lossy().into_owned();
        let code: String = std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        let mut named = BTreeSet::new();
        for (at, _) in code.match_indices("crate::") {
            let rest = &code[at + "crate::".len()..];
            let group = rest.strip_prefix('{').map(|g| &g[..g.find('}').unwrap_or(g.len())]);
            let words: Vec<&str> = match group {
                Some(g) => g.split(',').map(|w| w.trim().split("::").next().unwrap_or("")).collect(),
                None => vec![rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap_or("")],
            };
            named.extend(words.into_iter().filter(|w| names.contains(*w) && *w != me).map(str::to_owned));
        }
        graph.insert(me, named);
    }
    graph
}

#[test]
fn no_module_of_the_viewer_reaches_itself_through_others() {
    let graph = imports();
    assert!(graph.len() > 20 && graph["app"].contains("features"), "the modules were read: {graph:?}");
    // Depth-first search for a path back to where it started.
    fn back(graph: &BTreeMap<String, BTreeSet<String>>, path: &mut Vec<String>, seen: &mut BTreeSet<String>) -> bool {
        let last = path.last().unwrap().clone();
        for next in &graph[&last] {
            if *next == path[0] {
                path.push(next.clone());
                return true;
            }
            if seen.insert(next.clone()) {
                path.push(next.clone());
                if back(graph, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    for start in graph.keys() {
        let mut path = vec![start.clone()];
        assert!(!back(&graph, &mut path, &mut BTreeSet::new()), "modules import each other: {}", path.join(" → "));
    }
}

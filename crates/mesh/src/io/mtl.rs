//! Material libraries (`.mtl`), read only for each material's diffuse colour (`Kd`), which colours
//! its group. A missing or unreadable library is a warning: the geometry is what matters.

use std::collections::HashMap;
use std::path::Path;

use crate::warning::Warnings;

/// Larger files are not material libraries; refusing them keeps a bad `mtllib` line from stalling a load.
const MAX_MTL_SIZE: u64 = 16 << 20;

pub(crate) fn load_libraries(obj: &Path, libraries: &[String], warnings: &mut Warnings) -> HashMap<String, [f32; 3]> {
    let mut colours = HashMap::new();
    let dir = obj.parent().unwrap_or(Path::new("."));
    for lib in libraries {
        for name in split_names(lib) {
            let path = dir.join(name);
            let text = match std::fs::metadata(&path) {
                Ok(m) if m.is_file() && m.len() <= MAX_MTL_SIZE => std::fs::read(&path).ok(),
                _ => None,
            };
            match text {
                Some(text) => parse(&text, &mut colours),
                None => warnings.add("missing-mtl", None, || {
                    format!("material library '{name}' was not found next to the file; groups keep the default colour")
                }),
            }
        }
    }
    colours
}

/// `mtllib a.mtl b.mtl` names several libraries; a single name with spaces is kept whole if it exists.
fn split_names(lib: &str) -> Vec<&str> {
    if lib.ends_with(".mtl") && lib.matches(".mtl").count() == 1 { vec![lib] } else { lib.split_whitespace().collect() }
}

fn parse(text: &[u8], colours: &mut HashMap<String, [f32; 3]>) {
    let text = String::from_utf8_lossy(text);
    let mut current: Option<String> = None;
    for line in text.lines() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix("newmtl") {
            current = Some(name.trim().to_owned());
        } else if let Some(rest) = line.strip_prefix("Kd") {
            let v: Vec<f32> = rest.split_whitespace().filter_map(|x| x.parse().ok()).collect();
            if let (Some(name), [r, g, b, ..]) = (&current, v.as_slice())
                && [r, g, b].iter().all(|c| c.is_finite())
            {
                colours.insert(name.clone(), [r.clamp(0.0, 1.0), g.clamp(0.0, 1.0), b.clamp(0.0, 1.0)]);
            }
        }
    }
}

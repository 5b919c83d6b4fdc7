//! 3D Slicer's markups JSON (`.mrk.json`, markups-schema-v1.0.x): landmarks as the control points
//! of a `Fiducial` markup, straight distances as `Line` markups with a `length` measurement.
//! Points are written in the model file's own coordinate system (LPS for Slicer's own files), so
//! a landmark made in Vena lands on the same spot of the same model in Slicer; points read in
//! the other system are converted.

use serde_json::{Value, json};

use crate::space::Space;
use crate::{Landmark, Measurement, MeasurementKind};

pub const SCHEMA: &str = "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#";

/// The most a markups file may hold before it is refused as hostile.
pub const MAX_BYTES: u64 = 64 << 20;

fn control_point(k: usize, label: &str, description: &str, p: [f64; 3]) -> Value {
    json!({
        "id": (k + 1).to_string(),
        "label": label,
        "description": description,
        "associatedNodeID": "",
        "position": p,
        "orientation": [-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0],
        "selected": true,
        "locked": false,
        "visibility": true,
        "positionStatus": "defined"
    })
}

/// A markups file with the landmarks as one point list, in `space`.
pub fn landmarks_json(landmarks: &[Landmark], space: Space) -> Value {
    let points: Vec<Value> =
        landmarks.iter().enumerate().map(|(k, l)| control_point(k, &l.label, &l.comment, l.position)).collect();
    json!({
        "@schema": SCHEMA,
        "markups": [{
            "type": "Fiducial",
            "coordinateSystem": space.name(),
            "coordinateUnits": "mm",
            "locked": false,
            "fixedNumberOfControlPoints": false,
            "labelFormat": "%N-%d",
            "lastUsedControlPointNumber": landmarks.len(),
            "controlPoints": points,
            "measurements": []
        }]
    })
}

/// A markups file with each straight distance as a line, each in the coordinate system of the
/// model it was measured on.
pub fn lines_json(lines: &[(&Measurement, Space)]) -> Value {
    let markups: Vec<Value> = lines
        .iter()
        .map(|&(m, space)| {
            let points: Vec<Value> = m
                .points
                .iter()
                .take(2)
                .enumerate()
                .map(|(k, &p)| control_point(k, &format!("{}-{}", m.label, k + 1), &m.comment, p))
                .collect();
            json!({
                "type": "Line",
                "name": m.label,
                "coordinateSystem": space.name(),
                "coordinateUnits": "mm",
                "locked": false,
                "fixedNumberOfControlPoints": false,
                "labelFormat": "%N-%d",
                "controlPoints": points,
                "measurements": [{
                    "name": "length", "enabled": true, "value": m.value, "units": "mm", "printFormat": "%-#4.4g%s"
                }]
            })
        })
        .collect();
    json!({ "@schema": SCHEMA, "markups": markups })
}

/// What a markups file holds, in `into`'s coordinates.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Imported {
    pub landmarks: Vec<Landmark>,
    pub lines: Vec<Measurement>,
    /// Markups of other types, and points not placed, that were left out.
    pub skipped: Vec<String>,
}

/// Reads a markups file (refusing one over [`MAX_BYTES`]); messages name the file.
pub fn read(path: &std::path::Path, into: Space) -> Result<Imported, String> {
    let name = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("{name}: {e}"))?;
    if !meta.is_file() {
        // A device (/dev/zero) or FIFO has no size to check and would be read until memory ends.
        return Err(format!("{name}: not a regular file"));
    }
    let size = meta.len();
    if size > MAX_BYTES {
        return Err(format!("{name}: {size} bytes is more than a markups file may hold"));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
    parse(&text, into).map_err(|e| format!("{name}: {e}"))
}

/// Reads a markups file's text; points go into `into` (the model's coordinate system).
pub fn parse(text: &str, into: Space) -> Result<Imported, String> {
    // Windows editors start UTF-8 files with a byte-order mark, which JSON does not allow.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let markups = v.get("markups").and_then(Value::as_array).ok_or("no \"markups\" list: not a Slicer markups file")?;
    let mut out = Imported::default();
    for (m, markup) in markups.iter().enumerate() {
        let kind = markup.get("type").and_then(Value::as_str).unwrap_or("");
        let space = match markup.get("coordinateSystem").and_then(Value::as_str) {
            None => Space::Lps,
            Some(s) => {
                Space::parse(s).ok_or_else(|| format!("markup {m}: coordinate system '{s}' is neither LPS nor RAS"))?
            }
        };
        let scale = match markup.get("coordinateUnits").and_then(Value::as_str).unwrap_or("mm") {
            "mm" => 1.0,
            "um" => 1e-3,
            other => return Err(format!("markup {m}: units '{other}' are not mm")),
        };
        let empty = vec![];
        let points = match markup.get("controlPoints") {
            None | Some(Value::Null) => &empty,
            Some(Value::Array(points)) => points,
            Some(_) => return Err(format!("markup {m}: \"controlPoints\" is not a list")),
        };
        let mut placed = Vec::new();
        for (k, p) in points.iter().enumerate() {
            let status = p.get("positionStatus").and_then(Value::as_str).unwrap_or("defined");
            let label = p.get("label").and_then(Value::as_str).unwrap_or("").to_owned();
            if status != "defined" {
                out.skipped.push(format!("markup {m} point {} ('{label}') is {status}", k + 1));
                continue;
            }
            let pos = p
                .get("position")
                .and_then(Value::as_array)
                .filter(|a| a.len() == 3)
                .and_then(|a| {
                    let v: Vec<f64> = a.iter().filter_map(Value::as_f64).filter(|x| x.is_finite()).collect();
                    (v.len() == 3).then(|| [v[0] * scale, v[1] * scale, v[2] * scale])
                })
                .ok_or_else(|| format!("markup {m} point {}: \"position\" is not three numbers", k + 1))?;
            let description = p.get("description").and_then(Value::as_str).unwrap_or("").to_owned();
            placed.push((label, description, space.to(into, pos)));
        }
        match kind {
            "Fiducial" => {
                for (label, comment, position) in placed {
                    let label = if label.is_empty() { format!("F-{}", out.landmarks.len() + 1) } else { label };
                    out.landmarks.push(Landmark { label, comment, position, file: 0 });
                }
            }
            "Line" if placed.len() == 2 => {
                let (a, b) = (placed[0].2, placed[1].2);
                let length = distance(a, b);
                if !length.is_finite() {
                    return Err(format!("markup {m}: the line's length is not a finite number"));
                }
                let name = markup.get("name").and_then(Value::as_str).unwrap_or("").to_owned();
                out.lines.push(Measurement {
                    kind: MeasurementKind::Distance,
                    label: if name.is_empty() { format!("L-{}", out.lines.len() + 1) } else { name },
                    comment: placed[0].1.clone(),
                    points: vec![a, b],
                    value: length,
                    unit: "mm".to_owned(),
                    file: 0,
                });
            }
            other => out.skipped.push(format!("markup {m}: a {other} with {} points is not read", placed.len())),
        }
    }
    Ok(out)
}

/// The distance between two points, scaled first so that far-apart points (1e200 mm) do not
/// overflow their squares into an infinite length.
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let m = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * d.iter().map(|x| (x / m).powi(2)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ours_round_trip_through_json() {
        let landmarks = vec![
            Landmark {
                label: "neck".into(),
                comment: "aneurysm neck, 4 mm".into(),
                position: [1.5, -2.0, 30.25],
                file: 0,
            },
            Landmark { label: "F-2".into(), comment: String::new(), position: [0.0, 0.0, 0.0], file: 0 },
        ];
        let text = serde_json::to_string_pretty(&landmarks_json(&landmarks, Space::Lps)).unwrap();
        let back = parse(&text, Space::Lps).unwrap();
        assert_eq!(back.landmarks, landmarks);
        // Read into a RAS model, x and y change sign.
        let ras = parse(&text, Space::Ras).unwrap();
        assert_eq!(ras.landmarks[0].position, [-1.5, 2.0, 30.25]);
        let line = Measurement {
            kind: MeasurementKind::Distance,
            label: "d1".into(),
            comment: "".into(),
            points: vec![[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]],
            value: 5.0,
            unit: "mm".into(),
            file: 0,
        };
        let text = serde_json::to_string(&lines_json(&[(&line, Space::Lps)])).unwrap();
        assert_eq!(parse(&text, Space::Lps).unwrap().lines, vec![line]);
    }

    /// Written by hand from markups-schema-v1.0.3, as Slicer 5 saves a point list in RAS.
    const SLICER: &str = r#"{
    "@schema": "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#",
    "markups": [
        {
            "type": "Fiducial",
            "coordinateSystem": "RAS",
            "coordinateUnits": "mm",
            "locked": false,
            "fixedNumberOfControlPoints": false,
            "labelFormat": "%N-%d",
            "lastUsedControlPointNumber": 3,
            "controlPoints": [
                { "id": "1", "label": "F-1", "description": "left ICA origin", "associatedNodeID": "vtkMRMLModelNode4",
                  "position": [-12.5, 40.0, -7.25], "orientation": [-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0],
                  "selected": true, "locked": false, "visibility": true, "positionStatus": "defined" },
                { "id": "2", "label": "F-2", "description": "", "associatedNodeID": "",
                  "position": [0.0, 0.0, 0.0], "orientation": [-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0],
                  "selected": true, "locked": false, "visibility": true, "positionStatus": "undefined" },
                { "id": "3", "label": "F-3", "description": "", "associatedNodeID": "",
                  "position": [3.0, -4.0, 5.0], "orientation": [-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0],
                  "selected": false, "locked": true, "visibility": true, "positionStatus": "preview" }
            ],
            "measurements": [],
            "display": { "visibility": true, "opacity": 1.0, "color": [0.4, 1.0, 1.0], "glyphType": "Sphere3D", "glyphScale": 3.0 }
        },
        { "type": "Curve", "coordinateSystem": "LPS", "controlPoints": [] }
    ]
}"#;

    #[test]
    fn a_file_slicer_wrote_imports() {
        let got = parse(SLICER, Space::Lps).unwrap();
        assert_eq!(got.landmarks.len(), 1);
        assert_eq!(got.landmarks[0].label, "F-1");
        assert_eq!(got.landmarks[0].comment, "left ICA origin");
        assert_eq!(got.landmarks[0].position, [12.5, -40.0, -7.25]);
        assert_eq!(got.skipped.len(), 3, "{:?}", got.skipped);
    }

    #[test]
    fn broken_files_say_why() {
        assert!(parse("{", Space::Lps).unwrap_err().contains("not JSON"));
        assert!(parse("{}", Space::Lps).unwrap_err().contains("markups"));
        let bad = r#"{"markups":[{"type":"Fiducial","controlPoints":[{"position":[1,"x",3]}]}]}"#;
        assert!(parse(bad, Space::Lps).unwrap_err().contains("three numbers"));
        let units = r#"{"markups":[{"type":"Fiducial","coordinateUnits":"inch","controlPoints":[]}]}"#;
        assert!(parse(units, Space::Lps).unwrap_err().contains("not mm"));
        let object = r#"{"markups":[{"type":"Fiducial","controlPoints":{"position":[1,2,3]}}]}"#;
        assert!(parse(object, Space::Lps).unwrap_err().contains("\"controlPoints\" is not a list"));
        assert!(read(std::path::Path::new("/dev/zero"), Space::Lps).unwrap_err().contains("not a regular file"));
    }

    #[test]
    fn a_bom_is_skipped_and_far_lines_keep_a_finite_length() {
        let one = r#"{"markups":[{"type":"Fiducial","controlPoints":[{"position":[1,2,3]}]}]}"#;
        assert_eq!(parse(&format!("\u{feff}{one}"), Space::Lps).unwrap().landmarks.len(), 1);
        let far =
            r#"{"markups":[{"type":"Line","controlPoints":[{"position":[1e200,0,0]},{"position":[-1e200,0,0]}]}]}"#;
        let line = &parse(far, Space::Lps).unwrap().lines[0];
        assert!((line.value / 2e200 - 1.0).abs() < 1e-12, "{}", line.value);
    }
}

//! VTK ImageData (`.vti`): the point data's scalars (the array named by `Scalars`, else the first),
//! ascii, inline base64 or appended (raw or base64), uncompressed or zlib, decoded by vena-mesh's
//! VTK XML arrays. Placed by `Origin`, `Spacing` and `Direction` (row-major, so column a is axis
//! a's direction), as VTK 9 places it; VTK names no space, and Vena takes it as LPS, as Slicer does.

use glam::{DMat4, DVec3};
use quick_xml::events::{BytesStart, Event};
use vena_mesh::io::vtp::{XmlArray, decode_xml_array};

use crate::error::{ErrorKind, header};
use crate::samples::ScalarType;
use crate::{Format, Input, MAX_VOXELS, Volume, check_dims};

fn attr(e: &BytesStart<'_>, name: &str) -> Option<String> {
    e.attributes().flatten().find(|a| a.key.as_ref() == name).map(|a| a.value.into_owned())
}

fn floats(s: &str, n: usize, what: &str) -> Result<Vec<f64>, ErrorKind> {
    let v: Vec<f64> = s
        .split_whitespace()
        .map(|t| t.parse().map_err(|_| header(format!("{what}: '{t}' is not a number"))))
        .collect::<Result<_, _>>()?;
    if v.len() != n {
        return Err(header(format!("{what} has {} numbers, not {n}", v.len())));
    }
    Ok(v)
}

pub(crate) fn read(input: &Input<'_>) -> Result<Volume, ErrorKind> {
    let bytes = input.bytes()?;
    let xml_end = memchr::memmem::find(&bytes, b"<AppendedData").unwrap_or(bytes.len());
    let xml = std::str::from_utf8(&bytes[..xml_end]).map_err(|_| header("the XML part is not valid UTF-8"))?;
    let mut reader = quick_xml::Reader::from_str(xml);
    reader.config_mut().check_end_names = false;
    let (mut big, mut header_u64, mut compressed) = (false, false, false);
    let mut extent: Option<Vec<f64>> = None;
    let (mut origin, mut spacing, mut direction) = (vec![0.0; 3], vec![1.0; 3], None);
    let mut in_point_data = false;
    let mut scalars_name: Option<String> = None;
    let mut arrays: Vec<XmlArray> = Vec::new();
    let mut reading: Option<XmlArray> = None;
    let mut saw_root = false;
    loop {
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(_) if xml_end < bytes.len() => break,
            Err(e) => return Err(header(format!("malformed XML: {e}"))),
        };
        match event {
            Event::Start(e) | Event::Empty(e) => {
                match e.name().as_ref() {
                    "VTKFile" => {
                        saw_root = true;
                        if let Some(t) = attr(&e, "type").filter(|t| t != "ImageData") {
                            return Err(ErrorKind::Unsupported(format!("VTK XML type '{t}': a .vti holds ImageData")));
                        }
                        big = attr(&e, "byte_order").is_some_and(|b| b == "BigEndian");
                        header_u64 = attr(&e, "header_type").is_some_and(|h| h == "UInt64");
                        match attr(&e, "compressor").as_deref() {
                            None | Some("") => {}
                            Some("vtkZLibDataCompressor") => compressed = true,
                            Some(c) => {
                                return Err(ErrorKind::Unsupported(format!("compressor '{c}' (Vena reads zlib)")));
                            }
                        }
                    }
                    "ImageData" => {
                        let whole = attr(&e, "WholeExtent").ok_or_else(|| header("ImageData without WholeExtent"))?;
                        extent = Some(floats(&whole, 6, "WholeExtent")?);
                        if let Some(o) = attr(&e, "Origin") {
                            origin = floats(&o, 3, "Origin")?;
                        }
                        if let Some(s) = attr(&e, "Spacing") {
                            spacing = floats(&s, 3, "Spacing")?;
                        }
                        if let Some(d) = attr(&e, "Direction") {
                            direction = Some(floats(&d, 9, "Direction")?);
                        }
                    }
                    "Piece" if !arrays.is_empty() => break, // One piece is read.
                    "PointData" => {
                        in_point_data = true;
                        scalars_name = attr(&e, "Scalars");
                    }
                    "CellData" | "FieldData" => in_point_data = false,
                    "DataArray" if in_point_data => {
                        let a = XmlArray {
                            name: attr(&e, "Name").unwrap_or_default(),
                            ty: attr(&e, "type").unwrap_or_default(),
                            format: attr(&e, "format").unwrap_or_default(),
                            offset: attr(&e, "offset").and_then(|o| o.trim().parse().ok()).unwrap_or(0),
                            text: String::new(),
                        };
                        if attr(&e, "NumberOfComponents").is_some_and(|c| c.trim() != "1") {
                            if scalars_name.as_deref() == Some(a.name.as_str()) || scalars_name.is_none() {
                                return Err(ErrorKind::Unsupported(format!(
                                    "point array '{}' has several components: Vena reads one value per voxel",
                                    a.name
                                )));
                            }
                            continue;
                        }
                        reading = Some(a);
                    }
                    _ => {}
                }
            }
            Event::Text(t) => {
                if let Some(a) = reading.as_mut() {
                    a.text.push_str(&t);
                }
            }
            Event::End(e) if e.name().as_ref() == "DataArray" => {
                if let Some(a) = reading.take() {
                    arrays.push(a);
                }
            }
            Event::End(e) if e.name().as_ref() == "PointData" => in_point_data = false,
            Event::Eof => break,
            _ => {}
        }
        if let Some(a) = reading.take_if(|a| a.format == "appended") {
            arrays.push(a);
        }
    }
    if !saw_root {
        return Err(header("not a VTK XML file (no <VTKFile>)"));
    }
    let extent = extent.ok_or_else(|| header("no <ImageData>"))?;
    let sizes: Vec<i64> = (0..3).map(|a| (extent[2 * a + 1] - extent[2 * a]) as i64 + 1).collect();
    let dims = check_dims(&sizes)?;
    let array = match &scalars_name {
        Some(n) => arrays.iter().find(|a| &a.name == n),
        None => arrays.first(),
    }
    .ok_or_else(|| header("no point data to read as the volume's values"))?;
    let scalar = scalar_type(&array.ty)?;
    let count = dims.iter().product::<usize>();
    // The extent says how many bytes there are: a block table that claims more is refused before
    // anything is inflated (4 MB of zlib can claim 4 GiB, 32 GiB once widened).
    let needed = (count as u64).saturating_mul(scalar.size() as u64);
    let values = decode_xml_array(&bytes, array, big, header_u64, compressed, needed).map_err(header)?;
    if (values.len() as u64) < count as u64 {
        return Err(ErrorKind::Truncated {
            got: (values.len() * scalar.size()) as u64,
            expected: (count * scalar.size()) as u64,
        });
    }
    debug_assert!(count as u64 <= MAX_VOXELS);
    let d = direction.clone().unwrap_or_else(|| vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let axis = |a: usize| DVec3::new(d[a], d[3 + a], d[6 + a]) * spacing[a];
    // The grid starts at the extent's first index.
    let o = DVec3::from_slice(&origin);
    let start = DVec3::new(extent[0], extent[2], extent[4]);
    let (x, y, z) = (axis(0), axis(1), axis(2));
    let first = o + x * start.x + y * start.y + z * start.z;
    let m = DMat4::from_cols(x.extend(0.0), y.extend(0.0), z.extend(0.0), first.extend(1.0));
    if !m.is_finite() || m.determinant().abs() < 1e-12 {
        return Err(header("Spacing and Direction do not span 3-D space"));
    }
    Ok(Volume {
        dims,
        values: values.into_iter().take(count).map(|v| v as f32).collect(),
        ijk_to_lps: m,
        scalar,
        segments: Vec::new(),
        placement: format!(
            "VTI Origin, Spacing{} (taken as LPS)",
            if direction.is_some() { " and Direction" } else { "" }
        ),
        format: Format::Vti,
    })
}

fn scalar_type(t: &str) -> Result<ScalarType, ErrorKind> {
    Ok(match t {
        "Int8" | "Char" => ScalarType::I8,
        "UInt8" | "UnsignedChar" => ScalarType::U8,
        "Int16" | "Short" => ScalarType::I16,
        "UInt16" | "UnsignedShort" => ScalarType::U16,
        "Int32" | "Int" => ScalarType::I32,
        "UInt32" | "UnsignedInt" => ScalarType::U32,
        "Int64" | "Long" | "LongLong" | "IdType" => ScalarType::I64,
        "UInt64" | "UnsignedLong" | "UnsignedLongLong" => ScalarType::U64,
        "Float32" | "Float" => ScalarType::F32,
        "Float64" | "Double" => ScalarType::F64,
        t => return Err(ErrorKind::Unsupported(format!("DataArray type '{t}'"))),
    })
}

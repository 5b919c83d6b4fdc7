//! VTK ImageData (`.vti`): the point data's scalars (the array named by `Scalars`, else the first),
//! ascii, inline base64 or appended (raw or base64), uncompressed or zlib, decoded by vena-mesh's
//! VTK XML arrays. Placed by `Origin`, `Spacing` and `Direction` (row-major, so column a is axis
//! a's direction), as VTK 9 places it; VTK names no space, and Vena takes it as LPS, as Slicer does.

use glam::{DMat4, DVec3};
use quick_xml::events::{BytesStart, Event};
use vena_mesh::io::vtp::{XmlArray, decode_xml_array};

use crate::error::{ErrorKind, header};
use crate::samples::ScalarType;
use crate::{Format, Input, MAX_VOXELS, Samples, Volume, check_dims};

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

/// An extent: six whole numbers (first and last index along each axis), the first of each pair
/// not above the second.
fn extent_of(s: &str, what: &str) -> Result<[i64; 6], ErrorKind> {
    let v: Vec<i64> = s
        .split_whitespace()
        .map(|t| t.parse().map_err(|_| header(format!("{what}: '{t}' is not a whole number"))))
        .collect::<Result<_, _>>()?;
    let e: [i64; 6] = v.try_into().map_err(|v: Vec<i64>| header(format!("{what} has {} numbers, not 6", v.len())))?;
    for a in 0..3 {
        let size = e[2 * a + 1].checked_sub(e[2 * a]).and_then(|d| d.checked_add(1));
        if size.is_none_or(|n| n < 1 || n > i64::from(u32::MAX)) {
            return Err(header(format!("{what}: {} to {} along axis {} is no range", e[2 * a], e[2 * a + 1], a + 1)));
        }
    }
    Ok(e)
}

/// One `<Piece>`: its extent and its point arrays.
struct Piece {
    extent: Option<[i64; 6]>,
    arrays: Vec<XmlArray>,
}

pub(crate) fn read(input: &Input<'_>) -> Result<Volume, ErrorKind> {
    let bytes = input.bytes()?;
    let xml_end = memchr::memmem::find(&bytes, b"<AppendedData").unwrap_or(bytes.len());
    let xml = std::str::from_utf8(&bytes[..xml_end]).map_err(|_| header("the XML part is not valid UTF-8"))?;
    let mut reader = quick_xml::Reader::from_str(xml);
    reader.config_mut().check_end_names = false;
    let (mut big, mut header_u64, mut compressed) = (false, false, false);
    let mut extent: Option<[i64; 6]> = None;
    let (mut origin, mut spacing, mut direction) = (vec![0.0; 3], vec![1.0; 3], None);
    let mut in_point_data = false;
    let mut scalars_name: Option<String> = None;
    let mut pieces: Vec<Piece> = Vec::new();
    let mut reading: Option<XmlArray> = None;
    let mut saw_root = false;
    loop {
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(_) if xml_end < bytes.len() => break,
            Err(e) => return Err(header(format!("malformed XML: {e}"))),
        };
        match event {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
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
                    extent = Some(extent_of(&whole, "WholeExtent")?);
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
                "Piece" => {
                    let piece_extent = attr(&e, "Extent").map(|x| extent_of(&x, "Piece Extent")).transpose()?;
                    pieces.push(Piece { extent: piece_extent, arrays: Vec::new() });
                }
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
                        offset: match attr(&e, "offset") {
                            None => 0,
                            Some(o) => o
                                .trim()
                                .parse()
                                .map_err(|_| header(format!("DataArray offset '{}' is not a byte count", o.trim())))?,
                        },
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
            },
            Event::Text(t) => {
                if let Some(a) = reading.as_mut() {
                    a.text.push_str(&t);
                }
            }
            Event::End(e) if e.name().as_ref() == "DataArray" => {
                if let Some(a) = reading.take() {
                    piece_arrays(&mut pieces).push(a);
                }
            }
            Event::End(e) if e.name().as_ref() == "PointData" => in_point_data = false,
            Event::Eof => break,
            _ => {}
        }
        if let Some(a) = reading.take_if(|a| a.format == "appended") {
            piece_arrays(&mut pieces).push(a);
        }
    }
    if !saw_root {
        return Err(header("not a VTK XML file (no <VTKFile>)"));
    }
    let extent = extent.ok_or_else(|| header("no <ImageData>"))?;
    let sizes: Vec<i64> = (0..3).map(|a| extent[2 * a + 1] - extent[2 * a] + 1).collect();
    let dims = check_dims(&sizes)?;
    let count = dims.iter().product::<usize>();
    debug_assert!(count as u64 <= MAX_VOXELS);
    // Each piece's values go to their place in the whole extent (VTK writes large images in
    // several pieces).
    let mut values = vec![0f32; count];
    let mut covered = 0u64;
    let mut scalar = None;
    for (k, piece) in pieces.iter().enumerate() {
        if piece.arrays.is_empty() {
            continue;
        }
        let e = piece.extent.unwrap_or(extent);
        if (0..3).any(|a| e[2 * a] < extent[2 * a] || e[2 * a + 1] > extent[2 * a + 1]) {
            return Err(header(format!("piece {} reaches outside the WholeExtent", k + 1)));
        }
        let array = match &scalars_name {
            Some(n) => piece.arrays.iter().find(|a| &a.name == n),
            None => piece.arrays.first(),
        }
        .ok_or_else(|| header(format!("piece {} has no point data to read as the volume's values", k + 1)))?;
        let ty = scalar_type(&array.ty)?;
        if scalar.is_some_and(|s| s != ty) {
            return Err(header("the pieces' values are of different types"));
        }
        scalar = Some(ty);
        let n = [e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1].map(|v| v as usize);
        let piece_count = n[0] * n[1] * n[2];
        // The extent says how many bytes there are: a block table that claims more is refused
        // before anything is inflated (4 MB of zlib can claim 4 GiB, 32 GiB once widened).
        let needed = (piece_count as u64).saturating_mul(ty.size() as u64);
        let got = decode_xml_array(&bytes, array, big, header_u64, compressed, needed).map_err(header)?;
        if (got.len() as u64) < piece_count as u64 {
            return Err(ErrorKind::Truncated {
                got: (got.len() * ty.size()) as u64,
                expected: (piece_count * ty.size()) as u64,
            });
        }
        let [x0, y0, z0] = [e[0] - extent[0], e[2] - extent[2], e[4] - extent[4]].map(|v| v as usize);
        for kz in 0..n[2] {
            for jy in 0..n[1] {
                let from = n[0] * (jy + n[1] * kz);
                let to = x0 + dims[0] * ((y0 + jy) + dims[1] * (z0 + kz));
                for (o, &v) in values[to..to + n[0]].iter_mut().zip(&got[from..from + n[0]]) {
                    *o = v as f32;
                }
            }
        }
        covered += piece_count as u64;
    }
    let scalar = scalar.ok_or_else(|| header("no point data to read as the volume's values"))?;
    if covered < count as u64 {
        return Err(ErrorKind::Truncated {
            got: covered * scalar.size() as u64,
            expected: count as u64 * scalar.size() as u64,
        });
    }
    let d = direction.clone().unwrap_or_else(|| vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let axis = |a: usize| DVec3::new(d[a], d[3 + a], d[6 + a]) * spacing[a];
    // The grid starts at the extent's first index.
    let o = DVec3::from_slice(&origin);
    let start = DVec3::new(extent[0] as f64, extent[2] as f64, extent[4] as f64);
    let (x, y, z) = (axis(0), axis(1), axis(2));
    let first = o + x * start.x + y * start.y + z * start.z;
    let m = DMat4::from_cols(x.extend(0.0), y.extend(0.0), z.extend(0.0), first.extend(1.0));
    if !crate::spans_space(m) {
        return Err(header("Spacing and Direction do not span 3-D space"));
    }
    Ok(Volume {
        dims,
        values: Samples::from(values).in_rows(dims[0]),
        ijk_to_lps: m,
        scalar,
        segments: Vec::new(),
        says_labels: None,
        warnings: Vec::new(),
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

/// The arrays of the piece being read (a file without `<Piece>` has one, the whole extent).
fn piece_arrays(pieces: &mut Vec<Piece>) -> &mut Vec<XmlArray> {
    if pieces.is_empty() {
        pieces.push(Piece { extent: None, arrays: Vec::new() });
    }
    &mut pieces.last_mut().expect("a piece").arrays
}

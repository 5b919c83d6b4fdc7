//! VTK XML polydata (`.vtp`), as VTK and 3D Slicer write it: data arrays inline as text (`ascii`),
//! inline base64 (`binary`), or in the `<AppendedData>` block (`raw` or `base64`), optionally
//! zlib-compressed (`vtkZLibDataCompressor`), with 32- or 64-bit block headers. Several pieces are
//! concatenated. Polys and strips become triangles; verts and lines are skipped.

use std::io::Read;

use base64::Engine;
use quick_xml::events::{BytesStart, Event};

use super::build::{Faces, RawMesh};
use super::values::{Endian, Scalar, whole};
use super::{Ctx, Locate, NormalsSource, ReadResult};
use crate::error::{ErrorKind, ParseError, ParseResult};
use crate::warning::Warnings;

pub(crate) fn read<'s>(bytes: &'s [u8], ctx: &Ctx<'_>) -> ReadResult<'s> {
    read_vtp(bytes, ctx).map(|r| (r, Locate::Bytes)).map_err(|e| (e, Locate::Bytes))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Section {
    Points,
    Polys,
    Strips,
    Verts,
    Lines,
    PointData,
    CellData,
    Other,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ArrayFormat {
    Ascii,
    Binary,
    Appended,
}

#[derive(Debug, Clone)]
struct Array {
    section: Section,
    name: String,
    ty: Scalar,
    components: usize,
    format: ArrayFormat,
    offset: usize,
    /// Inline text (numbers or base64) for ascii and binary arrays.
    text: String,
    at: usize,
}

#[derive(Debug, Default)]
struct Piece {
    points: usize,
    arrays: Vec<Array>,
    normals_name: Option<String>,
    at: usize,
}

/// File-level settings from `<VTKFile>`.
#[derive(Debug, Clone, Copy)]
struct Layout {
    endian: Endian,
    header: Scalar,
    compressed: bool,
    /// The most bytes an array may hold (a volume's extent says how many it needs), checked
    /// before anything is inflated or widened: a few MB of zlib can claim gigabytes.
    max_bytes: u64,
}

fn attr(e: &BytesStart<'_>, name: &str) -> Option<String> {
    e.attributes().flatten().find(|a| a.key.as_ref() == name).map(|a| a.value.into_owned())
}

fn syntax(at: usize, msg: impl Into<String>) -> ParseError {
    ParseError::at(at, ErrorKind::syntax(msg))
}

/// One DataArray of a VTK XML file of another type (ImageData, for vena-volume): its attributes
/// and inline text, decoded by [`decode_xml_array`] as this reader decodes its own.
#[derive(Debug, Clone, Default)]
pub struct XmlArray {
    pub name: String,
    /// VTK's type name: UInt8, Int16, Float32, ….
    pub ty: String,
    /// ascii, binary or appended.
    pub format: String,
    pub offset: usize,
    pub text: String,
}

/// Where the appended data of the `<AppendedData` tag at `tag` starts (after its '_'), and
/// whether it is base64.
fn appended_start(bytes: &[u8], tag: usize) -> ParseResult<(usize, bool)> {
    let close = memchr::memchr(b'>', &bytes[tag..])
        .map(|p| tag + p + 1)
        .ok_or_else(|| syntax(tag, "unterminated <AppendedData> tag"))?;
    let base64 = String::from_utf8_lossy(&bytes[tag..close]).contains("\"base64\"");
    let underscore = memchr::memchr(b'_', &bytes[close..])
        .map(|p| close + p + 1)
        .ok_or_else(|| syntax(close, "appended data must start with '_'"))?;
    Ok((underscore, base64))
}

/// The values of `array` of the VTK XML file `bytes` (the file's byte order, header type and
/// zlib compression as its root element says). An array that says it holds more than
/// `max_bytes` is refused before it is inflated or converted.
pub fn decode_xml_array(
    bytes: &[u8],
    array: &XmlArray,
    big_endian: bool,
    header_u64: bool,
    compressed: bool,
    max_bytes: u64,
) -> Result<Vec<f64>, String> {
    let ty = Scalar::from_vtk(array.ty.as_bytes()).ok_or_else(|| format!("unknown DataArray type '{}'", array.ty))?;
    let format = match array.format.as_str() {
        "ascii" => ArrayFormat::Ascii,
        "binary" => ArrayFormat::Binary,
        "appended" => ArrayFormat::Appended,
        f => return Err(format!("unknown DataArray format '{f}'")),
    };
    let a = Array {
        section: Section::Other,
        name: array.name.clone(),
        ty,
        components: 1,
        format,
        offset: array.offset,
        text: array.text.clone(),
        at: 0,
    };
    let layout = Layout {
        endian: if big_endian { Endian::Big } else { Endian::Little },
        header: if header_u64 { Scalar::U64 } else { Scalar::U32 },
        compressed,
        max_bytes,
    };
    let appended = memchr::memmem::find(bytes, b"<AppendedData").map(|tag| appended_start(bytes, tag)).transpose();
    appended.and_then(|appended| decode(&a, bytes, appended, layout)).map_err(|e| e.kind.to_string())
}

fn read_vtp(bytes: &[u8], ctx: &Ctx<'_>) -> ParseResult<RawMesh> {
    // Raw appended data is binary, so the XML parser only sees what comes before it.
    let appended_tag = memchr::memmem::find(bytes, b"<AppendedData");
    let xml_end = appended_tag.unwrap_or(bytes.len());
    let xml = std::str::from_utf8(&bytes[..xml_end])
        .map_err(|e| syntax(e.valid_up_to(), "the XML part of the file is not valid UTF-8"))?;
    let appended = appended_tag.map(|tag| appended_start(bytes, tag)).transpose()?;

    let mut layout = Layout { endian: Endian::Little, header: Scalar::U32, compressed: false, max_bytes: u64::MAX };
    let mut pieces: Vec<Piece> = Vec::new();
    let mut section = Section::Other;
    let mut current: Option<Array> = None;
    // Elements open inside the current DataArray (e.g. <InformationKey>): their text is not data.
    let mut nested = 0usize;
    let mut saw_root = false;
    let mut reader = quick_xml::Reader::from_str(xml);
    reader.config_mut().check_end_names = false;
    loop {
        let at = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(e) => e,
            // The XML was cut before <AppendedData>, so unclosed elements at its end are expected.
            Err(_) if appended_tag.is_some() && reader.buffer_position() as usize >= xml.len() => {
                break;
            }
            Err(e) => {
                return Err(syntax(reader.error_position() as usize, format!("malformed XML: {e}")));
            }
        };
        let empty = matches!(event, Event::Empty(_));
        match event {
            Event::Start(_) if current.is_some() => nested += 1,
            Event::End(_) if current.is_some() && nested > 0 => nested -= 1,
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                "VTKFile" => {
                    saw_root = true;
                    if attr(&e, "type").is_some_and(|t| t != "PolyData") {
                        let t = attr(&e, "type").unwrap_or_default();
                        return Err(ParseError::at(
                            at,
                            ErrorKind::Unsupported(format!(
                                "VTK XML type '{t}' is not supported: Vena reads surface models (PolyData, .vtp)"
                            )),
                        ));
                    }
                    if attr(&e, "byte_order").is_some_and(|b| b == "BigEndian") {
                        layout.endian = Endian::Big;
                    }
                    if attr(&e, "header_type").is_some_and(|h| h == "UInt64") {
                        layout.header = Scalar::U64;
                    }
                    match attr(&e, "compressor").as_deref() {
                        None | Some("") => {}
                        Some("vtkZLibDataCompressor") => layout.compressed = true,
                        Some(other) => {
                            return Err(ParseError::at(
                                at,
                                ErrorKind::Unsupported(format!(
                                    "compressor '{other}' is not supported (Vena reads uncompressed and zlib-compressed files)"
                                )),
                            ));
                        }
                    }
                }
                "Piece" => {
                    let points = attr(&e, "NumberOfPoints").and_then(|n| n.trim().parse().ok()).unwrap_or(0);
                    pieces.push(Piece { points, at, ..Piece::default() });
                }
                "Points" => section = Section::Points,
                "Polys" => section = Section::Polys,
                "Strips" => section = Section::Strips,
                "Verts" => section = Section::Verts,
                "Lines" => section = Section::Lines,
                "PointData" => {
                    section = Section::PointData;
                    if let Some(p) = pieces.last_mut() {
                        p.normals_name = attr(&e, "Normals");
                    }
                }
                "CellData" => section = Section::CellData,
                "FieldData" => section = Section::Other,
                "DataArray" => {
                    let ty = attr(&e, "type").unwrap_or_default();
                    let ty = Scalar::from_vtk(ty.as_bytes())
                        .ok_or_else(|| syntax(at, format!("unknown DataArray type '{ty}'")))?;
                    let format = match attr(&e, "format").as_deref() {
                        Some("ascii") => ArrayFormat::Ascii,
                        Some("binary") => ArrayFormat::Binary,
                        Some("appended") => ArrayFormat::Appended,
                        other => {
                            return Err(syntax(at, format!("unknown DataArray format '{}'", other.unwrap_or(""))));
                        }
                    };
                    let components = attr(&e, "NumberOfComponents")
                        .and_then(|n| n.trim().parse().ok())
                        .unwrap_or(1usize)
                        .clamp(1, 64);
                    let offset = attr(&e, "offset").and_then(|n| n.trim().parse().ok()).unwrap_or(0usize);
                    let array = Array {
                        section,
                        name: attr(&e, "Name").unwrap_or_default(),
                        ty,
                        components,
                        format,
                        offset,
                        text: String::new(),
                        at,
                    };
                    if empty {
                        push_array(&mut pieces, array, at)?;
                    } else {
                        current = Some(array);
                    }
                }
                _ => {}
            },
            Event::Text(t) if nested == 0 => {
                if let Some(a) = current.as_mut() {
                    a.text.push_str(&t);
                }
            }
            Event::CData(t) if nested == 0 => {
                if let Some(a) = current.as_mut() {
                    a.text.push_str(&t);
                }
            }
            Event::End(e) => match e.name().as_ref() {
                "DataArray" => {
                    if let Some(a) = current.take() {
                        push_array(&mut pieces, a, at)?;
                    }
                }
                "Points" | "Polys" | "Strips" | "Verts" | "Lines" | "PointData" | "CellData" | "FieldData" => {
                    section = Section::Other
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    if !saw_root {
        return Err(syntax(0, "not a VTK XML file: no <VTKFile> element"));
    }
    ctx.advance(xml_end);

    let keep_normals = ctx.options().normals == NormalsSource::File;
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut normals: Vec<[f32; 3]> = Vec::new();
    let mut faces = Faces::default();
    let mut warnings = Warnings::default();
    let mut normals_ok = keep_normals;
    // Arrays every piece has (same name and components), concatenated piece after piece.
    let mut point_data: Vec<crate::mesh::PointArray> = Vec::new();
    // Cell data, a tuple per triangle made (a polygon's for each of its triangles), and the cell
    // each triangle of this piece came from.
    let mut cell_data: Vec<crate::mesh::PointArray> = Vec::new();
    for (k, piece) in pieces.iter().enumerate() {
        // Each triangle's cell (its section, 0 verts, 1 lines, 2 polygons, 3 strips, and its place
        // there) and the cells of each section.
        let mut cell_of: Vec<(u8, u32)> = Vec::new();
        let mut per_section = [0usize; 4];
        ctx.check()?;
        let base = positions.len() as u64;
        let find = |s: Section, name: Option<&str>| {
            piece.arrays.iter().find(|a| a.section == s && name.is_none_or(|n| a.name == n))
        };
        let points = find(Section::Points, None).ok_or_else(|| syntax(piece.at, "a Piece has no Points array"))?;
        let values = decode(points, bytes, appended, layout)?;
        if points.components != 3 || values.len() != piece.points * 3 {
            return Err(syntax(
                points.at,
                format!("Points has {} values, expected 3 × {} points", values.len(), piece.points),
            ));
        }
        positions.extend(values.chunks_exact(3).map(|c| [c[0] as f32, c[1] as f32, c[2] as f32]));
        if positions.len() > u32::MAX as usize {
            return Err(ErrorKind::TooLarge("more than 4 billion points".to_owned()).into());
        }
        let mut here = Vec::new();
        for a in piece.arrays.iter().filter(|a| a.section == Section::PointData) {
            if Some(a.name.as_str()) == piece.normals_name.as_deref() || a.components == 0 {
                continue;
            }
            let v = decode(a, bytes, appended, layout)?;
            if v.len() != piece.points * a.components {
                warnings.add("skipped-array", None, || {
                    format!("point data '{}' has {} values, not {} per point: skipped", a.name, v.len(), a.components)
                });
                continue;
            }
            here.push(crate::mesh::PointArray {
                name: a.name.clone(),
                components: a.components,
                values: v.iter().map(|&x| x as f32).collect(),
            });
        }
        join_piece(&mut point_data, here, k == 0);
        if normals_ok {
            let name = piece.normals_name.as_deref();
            match name.and_then(|n| find(Section::PointData, Some(n))) {
                Some(a) if a.components == 3 => {
                    let v = decode(a, bytes, appended, layout)?;
                    if v.len() == piece.points * 3 {
                        normals.extend(v.chunks_exact(3).map(|c| [c[0] as f32, c[1] as f32, c[2] as f32]));
                    } else {
                        normals_ok = false;
                    }
                }
                _ => normals_ok = false,
            }
        }
        for (s, strips) in
            [(Section::Polys, false), (Section::Strips, true), (Section::Verts, false), (Section::Lines, false)]
        {
            let (Some(conn), Some(offs)) = (find(s, Some("connectivity")), find(s, Some("offsets"))) else {
                continue;
            };
            let conn = ints(conn, bytes, appended, layout)?;
            let offs = ints(offs, bytes, appended, layout)?;
            let section: u8 = match s {
                Section::Verts => 0,
                Section::Lines => 1,
                Section::Polys => 2,
                _ => 3,
            };
            per_section[section as usize] = offs.len();
            if matches!(s, Section::Verts | Section::Lines) {
                if !offs.is_empty() {
                    let what = if s == Section::Verts { "vertex" } else { "line" };
                    warnings.add("skipped-cells", None, || format!("{what} cells are not surfaces and were skipped"));
                }
                continue;
            }
            let mut start = 0usize;
            let mut face: Vec<u32> = Vec::new();
            for (cell, &end) in offs.iter().enumerate() {
                let before = faces.triangles.len();
                if end < start as i64 || end as usize > conn.len() {
                    return Err(syntax(piece.at, "cell offsets are not increasing or run past the connectivity"));
                }
                face.clear();
                for &id in &conn[start..end as usize] {
                    if id < 0 || id as u64 >= piece.points as u64 {
                        let kind = ErrorKind::IndexOutOfRange { what: "point", index: id, count: piece.points as u64 };
                        return Err(ParseError::at(piece.at, kind));
                    }
                    face.push((base + id as u64) as u32);
                }
                start = end as usize;
                if strips {
                    faces.push_strip(&face);
                } else {
                    faces.push(&face).map_err(|k| ParseError::at(piece.at, k))?;
                }
                cell_of.resize(cell_of.len() + faces.triangles.len() - before, (section, cell as u32));
            }
        }
        let mut here = Vec::new();
        for a in piece.arrays.iter().filter(|a| a.section == Section::CellData) {
            if a.components == 0 {
                continue;
            }
            let v = decode(a, bytes, appended, layout)?;
            let per_cell = crate::mesh::PointArray {
                name: a.name.clone(),
                components: a.components,
                values: v.iter().map(|&x| x as f32).collect(),
            };
            match super::build::cell_array_per_triangle(&per_cell, &cell_of, per_section) {
                Some(per_triangle) => here.push(per_triangle),
                None => warnings.add("skipped-array", None, || {
                    format!("cell data '{}' has {} values, not {} per cell: skipped", a.name, v.len(), a.components)
                }),
            }
        }
        join_piece(&mut cell_data, here, k == 0);
    }
    let triangles = faces.into_triangles(&positions);
    let normals = (normals_ok && normals.len() == positions.len()).then_some(normals);
    Ok(RawMesh { positions, triangles, colours: None, normals, runs: Vec::new(), warnings, point_data, cell_data })
}

fn push_array(pieces: &mut [Piece], array: Array, at: usize) -> ParseResult<()> {
    match pieces.last_mut() {
        Some(p) => {
            p.arrays.push(array);
            Ok(())
        }
        None => Err(syntax(at, "a DataArray outside any <Piece>")),
    }
}

fn ints(a: &Array, bytes: &[u8], appended: Option<(usize, bool)>, layout: Layout) -> ParseResult<Vec<i64>> {
    decode(a, bytes, appended, layout)?
        .into_iter()
        .map(|x| {
            whole(x).ok_or_else(|| syntax(a.at, format!("array '{}' holds a value that is not a whole number", a.name)))
        })
        .collect()
}

/// An array's values, whatever its format and compression.
fn decode(a: &Array, bytes: &[u8], appended: Option<(usize, bool)>, layout: Layout) -> ParseResult<Vec<f64>> {
    let raw: Vec<u8> = match a.format {
        ArrayFormat::Ascii => {
            let mut v = Vec::new();
            let most = layout.max_bytes / a.ty.size() as u64;
            for t in a.text.split_ascii_whitespace() {
                if v.len() as u64 >= most {
                    return Err(too_many(a.at, "values", v.len() as u64 + 1, most));
                }
                v.push(fast_float2::parse::<f64, _>(t).map_err(|_| super::values::bad(t.as_bytes(), a.at))?);
            }
            return Ok(v);
        }
        ArrayFormat::Binary => {
            let text: Vec<u8> = a.text.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
            unpack_base64(&text, layout, a.at)?
        }
        ArrayFormat::Appended => {
            let (start, base64) =
                appended.ok_or_else(|| syntax(a.at, "format=\"appended\" but the file has no <AppendedData>"))?;
            let from = start
                .checked_add(a.offset)
                .filter(|&f| f <= bytes.len())
                .ok_or_else(|| syntax(a.at, "appended offset past the end of the file"))?;
            let data = &bytes[from..];
            if base64 {
                let end = data.iter().position(|b| *b == b'<' || b.is_ascii_whitespace()).unwrap_or(data.len());
                unpack_base64(&data[..end], layout, a.at)?
            } else {
                unpack(data, layout, a.at)?.0
            }
        }
    };
    let size = a.ty.size();
    if !raw.len().is_multiple_of(size) {
        return Err(syntax(
            a.at,
            format!("array '{}' has {} bytes, not a multiple of its {size}-byte type", a.name, raw.len()),
        ));
    }
    Ok(raw.chunks_exact(size).map(|b| a.ty.read_f64(b, layout.endian)).collect())
}

/// An array that claims more than the file's own sizes leave room for.
fn too_many(at: usize, what: &'static str, claimed: u64, room: u64) -> ParseError {
    ParseError::at(at, ErrorKind::ImpossibleCount { what, claimed, room })
}

fn header_word(bytes: &[u8], layout: Layout, index: usize) -> Option<u64> {
    let size = layout.header.size();
    let b = bytes.get(index * size..(index + 1) * size)?;
    layout.header.read_i64(b, layout.endian).and_then(|v| u64::try_from(v).ok())
}

/// Header + data (uncompressed: one length word; compressed: block table then zlib blocks).
/// Returns the data and how many input bytes were used.
fn unpack(bytes: &[u8], layout: Layout, at: usize) -> ParseResult<(Vec<u8>, usize)> {
    let hs = layout.header.size();
    let truncated = || ParseError::at(at, ErrorKind::Truncated("a data array ends early".to_owned()));
    if !layout.compressed {
        let n = header_word(bytes, layout, 0).ok_or_else(truncated)? as usize;
        if n as u64 > layout.max_bytes {
            return Err(too_many(at, "bytes in a data array", n as u64, layout.max_bytes));
        }
        let data = bytes.get(hs..hs.checked_add(n).ok_or_else(truncated)?).ok_or_else(truncated)?;
        return Ok((data.to_vec(), hs + n));
    }
    let blocks = header_word(bytes, layout, 0).ok_or_else(truncated)? as usize;
    let block_size = header_word(bytes, layout, 1).ok_or_else(truncated)? as usize;
    let last_size = header_word(bytes, layout, 2).ok_or_else(truncated)? as usize;
    if blocks > bytes.len() / hs {
        let kind = ErrorKind::ImpossibleCount {
            what: "compressed blocks",
            claimed: blocks as u64,
            room: (bytes.len() / hs) as u64,
        };
        return Err(ParseError::at(at, kind));
    }
    let sizes: Vec<usize> = (0..blocks)
        .map(|k| header_word(bytes, layout, 3 + k).map(|s| s as usize))
        .collect::<Option<_>>()
        .ok_or_else(truncated)?;
    let mut pos = (3 + blocks) * hs;
    let total_in = sizes.iter().try_fold(0usize, |a, s| a.checked_add(*s)).ok_or_else(truncated)?;
    if pos.checked_add(total_in).is_none_or(|end| end > bytes.len()) {
        return Err(truncated());
    }
    // zlib cannot expand more than about 1032:1, which bounds what a header may claim.
    let total_out = block_size.saturating_mul(blocks.saturating_sub(1)).saturating_add(if last_size == 0 {
        block_size
    } else {
        last_size
    });
    if blocks == 0 {
        return Ok((Vec::new(), pos));
    }
    if total_out as u64 > layout.max_bytes {
        return Err(too_many(at, "uncompressed bytes", total_out as u64, layout.max_bytes));
    }
    if total_out > total_in.saturating_mul(1100).saturating_add(1 << 20) {
        return Err(ParseError::at(
            at,
            ErrorKind::ImpossibleCount {
                what: "uncompressed bytes",
                claimed: total_out as u64,
                room: total_in as u64 * 1100,
            },
        ));
    }
    let mut out = Vec::with_capacity(total_out);
    for (k, &size) in sizes.iter().enumerate() {
        let block = bytes.get(pos..pos.checked_add(size).ok_or_else(truncated)?).ok_or_else(truncated)?;
        pos += size;
        let expect = if k + 1 == blocks && last_size != 0 { last_size } else { block_size };
        let before = out.len();
        flate2::read::ZlibDecoder::new(block)
            .take(expect as u64)
            .read_to_end(&mut out)
            .map_err(|e| ParseError::at(at, ErrorKind::syntax(format!("a compressed block is corrupt: {e}"))))?;
        if out.len() - before != expect {
            return Err(ParseError::at(
                at,
                ErrorKind::Truncated("a compressed block decompresses to fewer bytes than its header says".to_owned()),
            ));
        }
    }
    Ok((out, pos))
}

/// Base64 data, which may be followed by other arrays' text (appended data is one run of base64).
/// VTK encodes header and data as one stream when uncompressed and as two (header, then the
/// compressed blocks) when compressed; the header says how much text each takes.
fn unpack_base64(text: &[u8], layout: Layout, at: usize) -> ParseResult<Vec<u8>> {
    let engine = base64::engine::general_purpose::STANDARD;
    let bad = |what: &str| ParseError::at(at, ErrorKind::syntax(format!("invalid base64 in a data array ({what})")));
    let chars = |bytes: usize| bytes.div_ceil(3).saturating_mul(4);
    let decode = |from: usize, len: usize, what: &str| -> ParseResult<Vec<u8>> {
        let end = from.checked_add(len).filter(|&e| e <= text.len()).ok_or_else(|| bad(what))?;
        engine.decode(&text[from..end]).map_err(|_| bad(what))
    };
    let hs = layout.header.size();
    let first = decode(0, chars(hs), "header")?;
    let word0 = header_word(&first, layout, 0).ok_or_else(|| bad("header"))? as usize;
    if !layout.compressed {
        let n = word0;
        if n as u64 > layout.max_bytes {
            return Err(too_many(at, "bytes in a data array", n as u64, layout.max_bytes));
        }
        if n > text.len() {
            return Err(ParseError::at(
                at,
                ErrorKind::ImpossibleCount { what: "bytes", claimed: n as u64, room: text.len() as u64 },
            ));
        }
        if let Ok(all) = decode(0, chars(hs + n), "data")
            && all.len() >= hs + n
        {
            return Ok(all[hs..hs + n].to_vec());
        }
        let data = decode(chars(hs), chars(n), "data")?;
        return data.get(..n).map(<[u8]>::to_vec).ok_or_else(|| bad("data"));
    }
    let blocks = word0;
    if blocks > text.len() / hs {
        let kind = ErrorKind::ImpossibleCount {
            what: "compressed blocks",
            claimed: blocks as u64,
            room: (text.len() / hs) as u64,
        };
        return Err(ParseError::at(at, kind));
    }
    let header_len = (3 + blocks) * hs;
    let header = decode(0, chars(header_len), "header")?;
    let compressed: usize = (0..blocks)
        .map(|k| header_word(&header, layout, 3 + k).map(|s| s as usize))
        .try_fold(0usize, |sum, s| s.and_then(|s| sum.checked_add(s)))
        .ok_or_else(|| bad("header"))?;
    let data = decode(chars(header_len), chars(compressed), "data")?;
    let mut joined = header.get(..header_len).ok_or_else(|| bad("header"))?.to_vec();
    joined.extend_from_slice(data.get(..compressed).ok_or_else(|| bad("data"))?);
    Ok(unpack(&joined, layout, at)?.0)
}

/// Adds a piece's arrays to the arrays of the pieces before it: only arrays that every piece has
/// (same name and components) are kept, their values piece after piece.
fn join_piece(all: &mut Vec<crate::mesh::PointArray>, here: Vec<crate::mesh::PointArray>, first: bool) {
    if first {
        *all = here;
        return;
    }
    all.retain_mut(|p| match here.iter().find(|h| h.name == p.name && h.components == p.components) {
        Some(h) => {
            p.values.extend_from_slice(&h.values);
            true
        }
        None => false,
    });
}

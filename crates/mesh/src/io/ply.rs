//! PLY, ASCII and binary in either byte order (SPEC §1.2). Vertices give positions and, when present,
//! normals (`nx ny nz`) and colours (`red green blue`); faces give polygons (`vertex_indices` or
//! `vertex_index`); other elements are read past. Every count in the header is checked against the
//! bytes that follow before anything is allocated.

use rayon::prelude::*;

use super::build::{Faces, RawMesh};
use super::source::decode_text;
use super::values::{Endian, Scalar, Tokens, bad};
use super::{Ctx, Locate, NormalsSource, ReadResult};
use crate::error::{ErrorKind, ParseError, ParseResult};
use crate::warning::Warnings;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary(Endian),
}

#[derive(Debug, Clone)]
enum Property {
    Scalar { ty: Scalar, name: Vec<u8> },
    List { count: Scalar, item: Scalar, name: Vec<u8> },
}

impl Property {
    fn name(&self) -> &[u8] {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
}

#[derive(Debug, Clone)]
struct Element {
    name: Vec<u8>,
    count: u64,
    properties: Vec<Property>,
    at: usize,
}

impl Element {
    fn find(&self, names: &[&[u8]]) -> Option<usize> {
        names.iter().find_map(|n| self.properties.iter().position(|p| p.name() == *n))
    }

    /// Bytes each element needs at the least, to reject impossible counts before allocating.
    fn min_size(&self, encoding: Encoding) -> usize {
        match encoding {
            Encoding::Ascii => self.properties.len().max(1),
            Encoding::Binary(_) => self
                .properties
                .iter()
                .map(|p| match p {
                    Property::Scalar { ty, .. } => ty.size(),
                    Property::List { count, .. } => count.size(),
                })
                .sum::<usize>()
                .max(1),
        }
    }

    /// The fixed size of one element when it has no lists.
    fn fixed_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p {
                Property::Scalar { ty, .. } => Some(ty.size()),
                Property::List { .. } => None,
            })
            .sum()
    }
}

pub(crate) fn read<'s>(bytes: &'s [u8], ctx: &Ctx<'_>) -> ReadResult<'s> {
    let header_end = match find_end_header(bytes) {
        Ok(e) => e,
        Err(e) => return Err((e, Locate::Lines(std::borrow::Cow::Borrowed(bytes)))),
    };
    let header = match parse_header(&bytes[..header_end]) {
        Ok(h) => h,
        Err(e) => return Err((e, Locate::Lines(std::borrow::Cow::Borrowed(bytes)))),
    };
    match header.0 {
        Encoding::Ascii => {
            let text = decode_text(bytes);
            let result = read_body(&text, header_end, &header.0, &header.1, ctx);
            let locate = Locate::Lines(text);
            match result {
                Ok(raw) => Ok((raw, locate)),
                Err(e) => Err((e, locate)),
            }
        }
        Encoding::Binary(_) => read_body(bytes, header_end, &header.0, &header.1, ctx)
            .map(|r| (r, Locate::Bytes))
            .map_err(|e| (e, Locate::Bytes)),
    }
}

/// The offset just past `end_header` and its line end.
fn find_end_header(bytes: &[u8]) -> ParseResult<usize> {
    let limit = bytes.len().min(1 << 20);
    let head = &bytes[..limit];
    let at = memchr::memmem::find(head, b"end_header").ok_or_else(|| {
        ParseError::whole(ErrorKind::syntax("the PLY header has no 'end_header' line (in its first MiB)"))
    })?;
    let mut end = at + b"end_header".len();
    while end < bytes.len() && (bytes[end] == b' ' || bytes[end] == b'\t' || bytes[end] == b'\r') {
        end += 1;
    }
    if end < bytes.len() && bytes[end] == b'\n' {
        end += 1;
    }
    Ok(end)
}

fn parse_header(header: &[u8]) -> ParseResult<(Encoding, Vec<Element>)> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut offset = 0;
    for (n, raw_line) in header.split(|&b| b == b'\n').enumerate() {
        let line_at = offset;
        offset += raw_line.len() + 1;
        let line = raw_line.trim_ascii();
        let mut words = line.split(|b| b.is_ascii_whitespace()).filter(|w| !w.is_empty());
        let Some(keyword) = words.next() else {
            continue;
        };
        let err = |msg: &str| ParseError::at(line_at, ErrorKind::syntax(msg.to_owned()));
        if n == 0 {
            if keyword != b"ply" {
                return Err(err("not a PLY file: the first line must be 'ply'"));
            }
            continue;
        }
        match keyword {
            b"format" => {
                encoding = Some(match words.next() {
                    Some(b"ascii") => Encoding::Ascii,
                    Some(b"binary_little_endian") => Encoding::Binary(Endian::Little),
                    Some(b"binary_big_endian") => Encoding::Binary(Endian::Big),
                    _ => {
                        return Err(err(
                            "unknown PLY format (expected ascii, binary_little_endian or binary_big_endian)",
                        ));
                    }
                });
            }
            b"element" => {
                let name = words.next().ok_or_else(|| err("an element needs a name and a count"))?.to_vec();
                let count = words
                    .next()
                    .and_then(|c| std::str::from_utf8(c).ok()?.parse::<u64>().ok())
                    .ok_or_else(|| err("an element count must be a whole number"))?;
                elements.push(Element { name, count, properties: Vec::new(), at: line_at });
            }
            b"property" => {
                let element = elements.last_mut().ok_or_else(|| err("a property before any element"))?;
                let ty = words.next().ok_or_else(|| err("a property needs a type"))?;
                let property = if ty == b"list" {
                    let count =
                        words.next().and_then(Scalar::from_ply).ok_or_else(|| err("unknown list count type"))?;
                    let item = words.next().and_then(Scalar::from_ply).ok_or_else(|| err("unknown list item type"))?;
                    if count.is_float() {
                        return Err(err("a list count cannot be a floating-point type"));
                    }
                    let name = words.next().ok_or_else(|| err("a property needs a name"))?.to_vec();
                    Property::List { count, item, name }
                } else {
                    let ty = Scalar::from_ply(ty).ok_or_else(|| err("unknown property type"))?;
                    let name = words.next().ok_or_else(|| err("a property needs a name"))?.to_vec();
                    Property::Scalar { ty, name }
                };
                element.properties.push(property);
            }
            b"comment" | b"obj_info" | b"end_header" => {}
            _ => return Err(err("unknown line in the PLY header")),
        }
    }
    let encoding =
        encoding.ok_or_else(|| ParseError::whole(ErrorKind::syntax("the PLY header has no 'format' line")))?;
    Ok((encoding, elements))
}

/// What the vertex element's properties mean.
struct VertexLayout {
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    colour: Option<([usize; 3], f32)>,
    /// Every other scalar property (quality, radius, a label, a simulation result): one point-data
    /// array each, named as the property.
    extra: Vec<usize>,
}

fn vertex_layout(e: &Element) -> ParseResult<VertexLayout> {
    let find = |n: &[&[u8]]| e.find(n);
    let (Some(x), Some(y), Some(z)) = (find(&[b"x"]), find(&[b"y"]), find(&[b"z"])) else {
        return Err(ParseError::at(e.at, ErrorKind::syntax("the vertex element has no x, y and z properties")));
    };
    for &i in &[x, y, z] {
        if matches!(e.properties[i], Property::List { .. }) {
            return Err(ParseError::at(e.at, ErrorKind::syntax("vertex coordinates cannot be lists")));
        }
    }
    let normal = match (find(&[b"nx"]), find(&[b"ny"]), find(&[b"nz"])) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let colour = match (
        find(&[b"red", b"diffuse_red", b"r"]),
        find(&[b"green", b"diffuse_green", b"g"]),
        find(&[b"blue", b"diffuse_blue", b"b"]),
    ) {
        (Some(r), Some(g), Some(b)) => {
            let scale = match &e.properties[r] {
                Property::Scalar { ty, .. } if ty.is_float() => 1.0,
                Property::Scalar { ty: Scalar::U16, .. } => 1.0 / 65535.0,
                _ => 1.0 / 255.0,
            };
            Some(([r, g, b], scale))
        }
        _ => None,
    };
    let scalar = |o: &Option<[usize; 3]>| {
        o.is_none_or(|ix| ix.iter().all(|&i| matches!(e.properties[i], Property::Scalar { .. })))
    };
    let normal = normal.filter(|_| scalar(&normal));
    let colour = colour.filter(|c| scalar(&Some(c.0)));
    let used: Vec<usize> =
        [x, y, z].into_iter().chain(normal.into_iter().flatten()).chain(colour.iter().flat_map(|c| c.0)).collect();
    let extra = (0..e.properties.len())
        .filter(|i| !used.contains(i))
        .filter(|&i| matches!(&e.properties[i], Property::Scalar { name, .. } if !is_alpha(name)))
        .collect();
    Ok(VertexLayout { xyz: [x, y, z], normal, colour, extra })
}

/// The colour's opacity goes with the colour, not into an array of its own.
fn is_alpha(name: &[u8]) -> bool {
    matches!(name, b"alpha" | b"diffuse_alpha" | b"a")
}

fn read_body(
    data: &[u8],
    start: usize,
    encoding: &Encoding,
    elements: &[Element],
    ctx: &Ctx<'_>,
) -> ParseResult<RawMesh> {
    let keep_normals = ctx.options().normals == NormalsSource::File;
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut normals: Option<Vec<[f32; 3]>> = None;
    let mut colours: Option<Vec<[f32; 3]>> = None;
    let mut faces = Faces::default();
    let mut max_index: (i64, usize) = (-1, 0);
    let mut warnings = Warnings::default();
    let mut pos = start;
    let mut tokens = Tokens::new(data, start);
    let mut values: Vec<f64> = Vec::new();
    let mut face: Vec<u32> = Vec::new();
    let mut point_data = Vec::new();
    let mut cell_data = Vec::new();
    for element in elements {
        let remaining = data.len().saturating_sub(if *encoding == Encoding::Ascii { tokens.pos } else { pos });
        let room = (remaining / element.min_size(*encoding)) as u64;
        if element.count > room {
            let kind = ErrorKind::ImpossibleCount { what: "elements", claimed: element.count, room };
            let kind = match kind {
                ErrorKind::ImpossibleCount { claimed, room, .. } if element.name == b"vertex" => {
                    ErrorKind::ImpossibleCount { what: "vertices", claimed, room }
                }
                ErrorKind::ImpossibleCount { claimed, room, .. } if element.name == b"face" => {
                    ErrorKind::ImpossibleCount { what: "faces", claimed, room }
                }
                k => k,
            };
            return Err(ParseError::at(element.at, kind));
        }
        let n = element.count as usize;
        let is_vertex = element.name == b"vertex";
        let is_face = element.name == b"face";
        if is_vertex && !positions.is_empty() {
            warnings.add("second-vertex-element", Some(element.at as u64), || {
                "a second vertex element was skipped".to_owned()
            });
        }
        if is_vertex && positions.is_empty() {
            let layout = vertex_layout(element)?;
            if n > u32::MAX as usize {
                return Err(ErrorKind::TooLarge(format!("{n} vertices is more than Vena can index")).into());
            }
            let mut extra: Vec<Vec<f32>> = vec![Vec::new(); layout.extra.len()];
            let read_vertex = |vals: &[f64],
                               positions: &mut Vec<[f32; 3]>,
                               normals: &mut Vec<[f32; 3]>,
                               colours: &mut Vec<[f32; 3]>,
                               extra: &mut [Vec<f32>]| {
                positions.push(layout.xyz.map(|i| vals[i] as f32));
                for (values, &i) in extra.iter_mut().zip(&layout.extra) {
                    values.push(vals[i] as f32);
                }
                if let Some(ix) = layout.normal {
                    normals.push(ix.map(|i| vals[i] as f32));
                }
                if let Some((ix, scale)) = layout.colour {
                    colours.push(ix.map(|i| vals[i] as f32 * scale));
                }
            };
            let mut ns = Vec::new();
            let mut cs = Vec::new();
            positions.reserve(n);
            match encoding {
                Encoding::Binary(endian) if element.fixed_size().is_some() => {
                    let size = element.fixed_size().unwrap_or(1);
                    let block = &data[pos..pos + n * size];
                    let props: Vec<(Scalar, usize)> = element
                        .properties
                        .iter()
                        .scan(0usize, |off, p| {
                            let Property::Scalar { ty, .. } = p else {
                                return None;
                            };
                            let at = *off;
                            *off += ty.size();
                            Some((*ty, at))
                        })
                        .collect();
                    // Straight into the arrays, in parallel (no row of every property as f64 first).
                    let get = |r: &[u8], i: usize| {
                        let (ty, at) = props[i];
                        ty.read_f64(&r[at..], *endian)
                    };
                    let rows = block.par_chunks_exact(size).with_min_len(1 << 14);
                    positions = rows.clone().map(|r| layout.xyz.map(|i| get(r, i) as f32)).collect();
                    if let (Some(ix), true) = (layout.normal, keep_normals) {
                        ns = rows.clone().map(|r| ix.map(|i| get(r, i) as f32)).collect();
                    }
                    if let Some((ix, scale)) = layout.colour {
                        cs = rows.clone().map(|r| ix.map(|i| get(r, i) as f32 * scale)).collect();
                    }
                    for (values, &i) in extra.iter_mut().zip(&layout.extra) {
                        *values = rows.clone().map(|r| get(r, i) as f32).collect();
                    }
                    pos += n * size;
                }
                _ => {
                    for _ in 0..n {
                        read_element(data, encoding, element, &mut pos, &mut tokens, &mut values, None)?;
                        read_vertex(&values, &mut positions, &mut ns, &mut cs, &mut extra);
                    }
                }
            }
            if layout.normal.is_some() && keep_normals {
                normals = Some(ns);
            }
            if layout.colour.is_some() {
                colours = Some(cs);
            }
            for (values, &i) in extra.into_iter().zip(&layout.extra) {
                let name = String::from_utf8_lossy(element.properties[i].name()).into_owned();
                point_data.push(crate::mesh::PointArray { name, components: 1, values });
            }
        } else if is_face {
            let list = element
                .find(&[b"vertex_indices", b"vertex_index"])
                .or_else(|| element.properties.iter().position(|p| matches!(p, Property::List { .. })))
                .filter(|&i| matches!(element.properties[i], Property::List { .. }))
                .ok_or_else(|| {
                    ParseError::at(element.at, ErrorKind::syntax("the face element has no vertex_indices list"))
                })?;
            let fast = match encoding {
                Encoding::Binary(e) if faces.triangles.is_empty() => {
                    binary_triangles(data, pos, *e, element, n, positions.len())
                }
                _ => None,
            };
            if let Some((triangles, bytes)) = fast {
                faces.triangles = triangles;
                pos += bytes;
            } else {
                faces.triangles.reserve(n.min(remaining / 4));
                // The face's other scalar properties (a face id, a region, a result): cell data,
                // each triangle of a face taking the face's value.
                let extra: Vec<usize> = (0..element.properties.len())
                    .filter(|&i| i != list && matches!(element.properties[i], Property::Scalar { .. }))
                    .collect();
                let mut per_triangle: Vec<Vec<f32>> = vec![Vec::new(); extra.len()];
                for _ in 0..n {
                    let at = if *encoding == Encoding::Ascii { tokens.skip_space() } else { pos };
                    read_element(data, encoding, element, &mut pos, &mut tokens, &mut values, Some((list, &mut face)))?;
                    for &v in face.iter() {
                        if i64::from(v) > max_index.0 {
                            max_index = (i64::from(v), at);
                        }
                    }
                    let before = faces.triangles.len();
                    faces.push(&face).map_err(|k| ParseError::at(at, k))?;
                    let made = faces.triangles.len() - before;
                    for (out, &i) in per_triangle.iter_mut().zip(&extra) {
                        out.resize(out.len() + made, values[i] as f32);
                    }
                }
                if faces.triangles.len() == per_triangle.first().map_or(0, Vec::len) {
                    for (values, &i) in per_triangle.into_iter().zip(&extra) {
                        let name = String::from_utf8_lossy(element.properties[i].name()).into_owned();
                        cell_data.push(crate::mesh::PointArray { name, components: 1, values });
                    }
                }
            }
        } else {
            if !element.properties.is_empty() && element.count > 0 {
                let name = String::from_utf8_lossy(&element.name).into_owned();
                warnings.add("skipped-element", Some(element.at as u64), || {
                    format!("element '{name}' is not used and was skipped")
                });
            }
            for _ in 0..n {
                read_element(data, encoding, element, &mut pos, &mut tokens, &mut values, None)?;
            }
        }
        ctx.advance(0);
        ctx.check()?;
    }
    if max_index.0 >= positions.len() as i64 {
        let kind = ErrorKind::IndexOutOfRange { what: "vertex", index: max_index.0, count: positions.len() as u64 };
        return Err(ParseError::at(max_index.1, kind));
    }
    let triangles = faces.into_triangles(&positions);
    Ok(RawMesh { positions, triangles, colours, normals, runs: Vec::new(), warnings, point_data, cell_data })
}

/// Faces that are all triangles with nothing but the index list (what most writers, Vena
/// included, write), checked and read in parallel: the triangles and the bytes they took. `None`
/// leaves anything else, and any face that needs an error, to the general reader, which names
/// the place.
fn binary_triangles(
    data: &[u8],
    pos: usize,
    endian: Endian,
    element: &Element,
    n: usize,
    vertices: usize,
) -> Option<(Vec<[u32; 3]>, usize)> {
    let [Property::List { count, item, .. }] = element.properties.as_slice() else {
        return None;
    };
    if count.is_float() || item.is_float() {
        return None;
    }
    let (cs, is) = (count.size(), item.size());
    let stride = cs + 3 * is;
    let bytes = n.checked_mul(stride)?;
    let block = data.get(pos..pos.checked_add(bytes)?)?;
    let limit = vertices as i64;
    let read = |r: &[u8]| -> Option<[u32; 3]> {
        if count.read_i64(r, endian)? != 3 {
            return None;
        }
        let v = |k: usize| item.read_i64(&r[cs + k * is..], endian).filter(|v| (0..limit).contains(v));
        Some([v(0)? as u32, v(1)? as u32, v(2)? as u32])
    };
    let mut triangles = vec![[0u32; 3]; n];
    let all = triangles
        .par_iter_mut()
        .zip(block.par_chunks_exact(stride))
        .with_min_len(1 << 14)
        .all(|(t, r)| read(r).map(|v| *t = v).is_some());
    all.then_some((triangles, bytes))
}

/// Reads one element: its scalars into `values` (by property), and the chosen list into `list.1`.
fn read_element(
    data: &[u8],
    encoding: &Encoding,
    element: &Element,
    pos: &mut usize,
    tokens: &mut Tokens<'_>,
    values: &mut Vec<f64>,
    mut list: Option<(usize, &mut Vec<u32>)>,
) -> ParseResult<()> {
    values.clear();
    if let Some((_, out)) = list.as_mut() {
        out.clear();
    }
    for (k, p) in element.properties.iter().enumerate() {
        let wanted = list.as_ref().is_some_and(|(i, _)| *i == k);
        match (p, encoding) {
            (Property::Scalar { .. }, Encoding::Ascii) => values.push(tokens.f64("a number")?),
            (Property::Scalar { ty, .. }, Encoding::Binary(e)) => {
                let b = take(data, pos, ty.size())?;
                values.push(ty.read_f64(b, *e));
            }
            (Property::List { item, .. }, Encoding::Ascii) => {
                let count = tokens.i64("a list count")?;
                check_count(count, data.len() - tokens.pos, 2, tokens.pos)?;
                for _ in 0..count {
                    let (t, at) = tokens.expect("a list item")?;
                    if wanted {
                        let v = super::values::parse_i64(t).ok_or_else(|| bad(t, at))?;
                        push_index(&mut list, v, at)?;
                    } else if fast_float2::parse::<f64, _>(t).is_err() {
                        return Err(bad(t, at));
                    }
                }
                values.push(0.0);
                let _ = item;
            }
            (Property::List { count, item, .. }, Encoding::Binary(e)) => {
                let at = *pos;
                let c = count.read_i64(take(data, pos, count.size())?, *e).unwrap_or(-1);
                check_count(c, data.len() - *pos, item.size(), at)?;
                let bytes = take(data, pos, c as usize * item.size())?;
                if wanted {
                    for b in bytes.chunks_exact(item.size()) {
                        let v = item.read_i64(b, *e).ok_or_else(|| {
                            ParseError::at(at, ErrorKind::syntax("a face index is not a whole number"))
                        })?;
                        push_index(&mut list, v, at)?;
                    }
                }
                values.push(0.0);
            }
        }
    }
    Ok(())
}

fn check_count(count: i64, remaining: usize, item_size: usize, at: usize) -> ParseResult<()> {
    if count < 0 {
        return Err(ParseError::at(at, ErrorKind::syntax(format!("a list cannot have {count} items"))));
    }
    let room = (remaining / item_size.max(1)) as u64;
    if count as u64 > room {
        return Err(ParseError::at(at, ErrorKind::ImpossibleCount { what: "list items", claimed: count as u64, room }));
    }
    Ok(())
}

fn push_index(list: &mut Option<(usize, &mut Vec<u32>)>, v: i64, at: usize) -> ParseResult<()> {
    if v < 0 || v > i64::from(u32::MAX) {
        return Err(ParseError::at(at, ErrorKind::IndexOutOfRange { what: "vertex", index: v, count: 0 }));
    }
    if let Some((_, out)) = list.as_mut() {
        out.push(v as u32);
    }
    Ok(())
}

fn take<'a>(data: &'a [u8], pos: &mut usize, n: usize) -> ParseResult<&'a [u8]> {
    if data.len() - *pos < n {
        return Err(ParseError::at(
            *pos,
            ErrorKind::Truncated(format!("{n} more bytes needed, {} left", data.len() - *pos)),
        ));
    }
    let b = &data[*pos..*pos + n];
    *pos += n;
    Ok(b)
}

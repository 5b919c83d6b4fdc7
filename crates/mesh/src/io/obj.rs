//! Wavefront OBJ (SPEC §1.1), parsed in parallel over line-aligned chunks of a memory-mapped file.
//!
//! Each chunk is parsed on its own into vertices, triangles and polygons. Absolute indices need no
//! knowledge of other chunks; a chunk that uses relative (negative) indices is parsed again once the
//! vertex counts before it are known. Polygons are triangulated after all vertices are known, in
//! the polygon's plane (convex: a fan, like other readers; concave: ear clipping).

use std::path::Path;

use rayon::prelude::*;

use super::build::{RawMesh, Run};
use super::source::{chunk_size, continues, line_chunks};
use super::{Ctx, NormalsSource, mtl};
use crate::error::{ErrorKind, ParseError, ParseResult};
use crate::triangulate::{Split, triangulate_polygon};
use crate::warning::Warnings;

/// Vertex, texture and normal counts before a chunk: what relative indices count back from.
#[derive(Debug, Clone, Copy, Default)]
struct Bases {
    v: u32,
    vt: u32,
    vn: u32,
}

/// A group statement, at the triangle count where it takes effect.
#[derive(Debug, Clone)]
enum Event {
    Object(String),
    Group(String),
    Material(String),
    Library(String),
}

#[derive(Debug, Clone, Copy)]
struct Polygon {
    /// First of the `len - 2` triangle slots reserved for it.
    slot: u32,
    corners: u32,
    len: u32,
}

/// Everything one chunk contributes.
#[derive(Debug, Default)]
struct ChunkOut {
    positions: Vec<[f32; 3]>,
    /// Empty, or one per position once a coloured vertex is seen.
    colours: Vec<[f32; 3]>,
    file_normals: Vec<[f32; 3]>,
    normal_lines: u32,
    texcoord_lines: u32,
    triangles: Vec<[u32; 3]>,
    /// Normal index per triangle corner, only when the file's normals are wanted.
    corner_normals: Vec<[u32; 3]>,
    polygons: Vec<Polygon>,
    poly_corners: Vec<u32>,
    poly_normals: Vec<u32>,
    events: Vec<(u32, Event)>,
    /// The largest absolute vertex, texture and normal index used (1-based), and where.
    max_v: (u32, u64),
    max_vt: (u32, u64),
    max_vn: (u32, u64),
    /// A relative index was met before the bases were known: parse again with them.
    needs_bases: bool,
    nonfinite: (u64, u64),
    warnings: Warnings,
}

const NO_INDEX: u32 = u32::MAX;

/// Reads OBJ text (already decoded to UTF-8-compatible bytes with `\n` line ends).
pub(crate) fn read(
    data: &[u8],
    path: &Path,
    ctx: &Ctx<'_>,
    release: &(dyn Fn(std::ops::Range<usize>) + Sync),
) -> ParseResult<RawMesh> {
    let keep_normals = ctx.options().normals == NormalsSource::File;
    let ranges = line_chunks(data, chunk_size(data.len()));
    let mut chunks: Vec<ChunkOut> = ranges
        .par_iter()
        .enumerate()
        .map(|(i, r)| {
            ctx.check()?;
            let bases = (i == 0).then_some(Bases::default());
            let out = parse_chunk(&data[r.clone()], r.start, bases, keep_normals);
            ctx.advance(r.len());
            if i > 0 {
                release(r.clone());
            }
            out
        })
        .collect::<ParseResult<_>>()?;
    ctx.check()?;
    ctx.mark("parse chunks");

    // Bases from the counts, then a second parse of chunks that needed them.
    let mut bases = Vec::with_capacity(chunks.len());
    let mut running = Bases::default();
    for c in &chunks {
        bases.push(running);
        running.v = checked_add(running.v, c.positions.len(), "vertices")?;
        running.vt = checked_add(running.vt, c.texcoord_lines as usize, "texture coordinates")?;
        running.vn = checked_add(running.vn, c.normal_lines as usize, "normals")?;
    }
    let totals = running;
    let reparse: Vec<usize> = (0..chunks.len()).filter(|&i| chunks[i].needs_bases).collect();
    let redone: Vec<(usize, ChunkOut)> = reparse
        .par_iter()
        .map(|&i| {
            let r = ranges[i].clone();
            parse_chunk(&data[r.clone()], r.start, Some(bases[i]), keep_normals).map(|c| (i, c))
        })
        .collect::<ParseResult<_>>()?;
    for (i, c) in redone {
        chunks[i] = c;
    }

    let mut warnings = Warnings::default();
    for c in &mut chunks {
        if c.max_v.0 > totals.v {
            let kind =
                ErrorKind::IndexOutOfRange { what: "vertex", index: i64::from(c.max_v.0), count: totals.v.into() };
            return Err(ParseError { offset: Some(c.max_v.1), kind });
        }
        warnings.merge(std::mem::take(&mut c.warnings));
    }
    let bad_vt = chunks.iter().filter(|c| c.max_vt.0 > totals.vt).map(|c| c.max_vt).next();
    if let Some((index, at)) = bad_vt {
        warnings.add("texcoord-index", Some(at), || {
            format!("texture index {index} is out of range ({} vt lines); texture coordinates are not used", totals.vt)
        });
    }
    let bad_vn = chunks.iter().filter(|c| c.max_vn.0 > totals.vn).map(|c| c.max_vn).next();
    if let Some((index, at)) = bad_vn {
        warnings.add("normal-index", Some(at), || {
            format!("normal index {index} is out of range ({} vn lines); the file's normals are ignored", totals.vn)
        });
    }
    if let Some(c) = chunks.iter().find(|c| c.nonfinite.0 > 0) {
        let count = chunks.iter().map(|c| c.nonfinite.0).sum();
        warnings.add_many("non-finite-vertex", Some(c.nonfinite.1), count, || {
            "vertex with a non-finite coordinate (nan or inf); faces that use it are dropped".to_owned()
        });
    }

    // Positions (and colours, normals) in file order.
    let any_colour = chunks.iter().any(|c| !c.colours.is_empty());
    let mut positions = Vec::with_capacity(totals.v as usize);
    let mut colours = any_colour.then(|| Vec::with_capacity(totals.v as usize));
    let mut file_normals = keep_normals.then(|| Vec::with_capacity(totals.vn as usize));
    for c in &mut chunks {
        if let Some(colours) = colours.as_mut() {
            if c.colours.is_empty() {
                colours.resize(colours.len() + c.positions.len(), [1.0; 3]);
            } else {
                colours.append(&mut c.colours);
            }
        }
        positions.append(&mut c.positions);
        c.positions = Vec::new();
        if let Some(n) = file_normals.as_mut() {
            n.append(&mut c.file_normals);
        }
    }
    if let Some(colours) = colours.as_mut() {
        normalise_colours(colours);
    }

    // Polygons into their reserved slots, each chunk in parallel.
    let degenerate = std::sync::atomic::AtomicU64::new(0);
    chunks.par_iter_mut().for_each(|c| {
        for p in &c.polygons {
            let corners = &c.poly_corners[p.corners as usize..(p.corners + p.len) as usize];
            let slots = &mut c.triangles[p.slot as usize..(p.slot + p.len - 2) as usize];
            if triangulate_polygon(&positions, corners, slots) == Split::Degenerate {
                degenerate.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            if keep_normals {
                let normals = &c.poly_normals[p.corners as usize..(p.corners + p.len) as usize];
                let out = &mut c.corner_normals[p.slot as usize..(p.slot + p.len - 2) as usize];
                map_corner_normals(corners, normals, slots, out);
            }
        }
    });
    warnings.add_many("degenerate-polygon", None, degenerate.into_inner(), || {
        "polygon that revisits its own corners was split as a fan".to_owned()
    });

    ctx.mark("merge vertices, polygons");
    // Triangles and group runs in file order.
    let total_tris: usize = chunks.iter().map(|c| c.triangles.len()).sum();
    super::build::check_triangle_count(total_tris)?;
    let mut triangles = Vec::with_capacity(total_tris);
    let mut corner_normals = keep_normals.then(|| Vec::with_capacity(total_tris));
    let mut runs = Vec::new();
    let mut libraries = Vec::new();
    let mut state = GroupState::default();
    for c in &mut chunks {
        let base = triangles.len() as u32;
        for (at, e) in c.events.drain(..) {
            if let Event::Library(l) = e {
                libraries.push(l);
            } else {
                state.apply(e);
                runs.push(state.run(base + at));
            }
        }
        triangles.append(&mut c.triangles);
        c.triangles = Vec::new();
        if let Some(n) = corner_normals.as_mut() {
            n.append(&mut c.corner_normals);
        }
    }
    drop(chunks);

    let materials = mtl::load_libraries(path, &libraries, &mut warnings);
    for run in &mut runs {
        run.colour = run.material.as_ref().and_then(|m| materials.get(m).copied());
    }
    let normals = match (file_normals, corner_normals) {
        (Some(n), Some(c)) if !n.is_empty() && bad_vn.is_none() => {
            per_vertex_normals(&n, &c, &triangles, positions.len(), &mut warnings)
        }
        _ => None,
    };
    Ok(RawMesh { positions, triangles, colours, normals, runs, warnings, point_data: Vec::new(), ..RawMesh::default() })
}

fn checked_add(a: u32, b: usize, what: &str) -> ParseResult<u32> {
    u32::try_from(a as usize + b)
        .map_err(|_| ErrorKind::TooLarge(format!("more than 4 billion {what} is more than Vena can index")).into())
}

/// The current `o`, `g` and `usemtl`, which together name the group of the faces that follow.
#[derive(Debug, Default)]
struct GroupState {
    object: Option<String>,
    group: Option<String>,
    material: Option<String>,
}

impl GroupState {
    fn apply(&mut self, e: Event) {
        match e {
            Event::Object(name) => {
                self.object = Some(name);
                self.group = None;
            }
            Event::Group(name) => self.group = Some(name),
            Event::Material(name) => self.material = Some(name),
            Event::Library(_) => {}
        }
    }

    fn run(&self, start: u32) -> Run {
        let name = self.group.clone().or_else(|| self.object.clone()).unwrap_or_else(|| "default".to_owned());
        Run { start, name, material: self.material.clone(), colour: None }
    }
}

/// Colours written as 0–255 are scaled to 0–1; unreadable ones become white later, in the
/// shared clean-up (`sanitise_colours`).
fn normalise_colours(colours: &mut [[f32; 3]]) {
    let max = colours.iter().flatten().filter(|x| x.is_finite()).fold(0.0f32, |m, x| m.max(*x));
    if max > 1.0 {
        let scale = if max <= 255.0 { 1.0 / 255.0 } else { 1.0 / max };
        colours.iter_mut().flatten().for_each(|x| *x *= scale);
    }
}

/// The normal index of each polygon triangle's corners, looked up by vertex.
fn map_corner_normals(corners: &[u32], normals: &[u32], slots: &[[u32; 3]], out: &mut [[u32; 3]]) {
    for (t, o) in slots.iter().zip(out) {
        for k in 0..3 {
            let at = corners.iter().position(|&c| c == t[k]).unwrap_or(0);
            o[k] = normals[at];
        }
    }
}

/// The file's normals as one per vertex, if every vertex is always used with the same normal.
fn per_vertex_normals(
    normals: &[[f32; 3]],
    corners: &[[u32; 3]],
    triangles: &[[u32; 3]],
    vertex_count: usize,
    warnings: &mut Warnings,
) -> Option<Vec<[f32; 3]>> {
    let mut map = vec![NO_INDEX; vertex_count];
    for (t, n) in triangles.iter().zip(corners) {
        for k in 0..3 {
            let slot = &mut map[t[k] as usize];
            if n[k] == NO_INDEX || (*slot != NO_INDEX && *slot != n[k]) {
                warnings.add("normals-per-corner", None, || {
                    "the file's normals are not one per vertex (or missing on some corners); normals were computed"
                        .to_owned()
                });
                return None;
            }
            *slot = n[k];
        }
    }
    Some(
        map.iter()
            .map(|&i| {
                let n = if i == NO_INDEX { [0.0; 3] } else { normals[i as usize] };
                crate::normals::normalize_or_zero(glam::Vec3::from(n)).to_array()
            })
            .collect(),
    )
}

#[inline]
fn is_space(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r' || b == 0x0B || b == 0x0C
}

#[inline]
fn skip_space(line: &[u8], mut i: usize) -> usize {
    while i < line.len() && is_space(line[i]) {
        i += 1;
    }
    i
}

/// The whitespace-delimited token at `i`, for error messages.
fn token_at(line: &[u8], i: usize) -> String {
    let end = line[i..].iter().position(|&b| is_space(b)).map_or(line.len(), |p| i + p);
    let t = String::from_utf8_lossy(&line[i..end]);
    if t.len() > 40 { format!("{}…", t.chars().take(40).collect::<String>()) } else { t.into_owned() }
}

/// Text after a keyword, trimmed, as a name (invalid UTF-8 replaced rather than rejected).
fn name_after(line: &[u8], keyword_len: usize) -> String {
    let rest = &line[keyword_len.min(line.len())..];
    let rest = match memchr::memchr(b'#', rest) {
        Some(p) if p > 0 && is_space(rest[p - 1]) => &rest[..p],
        _ => rest,
    };
    String::from_utf8_lossy(rest.trim_ascii()).into_owned()
}

fn parse_chunk(data: &[u8], start: usize, bases: Option<Bases>, keep_normals: bool) -> ParseResult<ChunkOut> {
    let mut p = ChunkParser {
        out: ChunkOut {
            positions: Vec::with_capacity(data.len() / 128),
            triangles: Vec::with_capacity(data.len() / 128),
            ..ChunkOut::default()
        },
        bases,
        keep_normals,
        corners: Vec::with_capacity(16),
        joined: Vec::new(),
    };
    let mut pos = 0;
    while pos < data.len() {
        let line_start = pos;
        // Fast paths for the plain forms that make up big files; anything unusual falls through to
        // the general line parser, which reads the line again from its start.
        let fast = match (data[pos], data.get(pos + 1).copied()) {
            (b'f', Some(b' ')) => p.fast_face(data, pos + 2, (start + pos) as u64),
            (b'v', Some(b' ')) => p.fast_vertex(data, pos + 2),
            (b'v', Some(b'n' | b't'))
                if data.get(pos + 2) == Some(&b' ') && !(keep_normals && data[pos + 1] == b'n') =>
            {
                skip_counted_line(data, pos, &mut p.out)
            }
            _ => None,
        };
        if let Some(next) = fast {
            pos = next;
            continue;
        }
        let (line, next) = match memchr::memchr(b'\n', &data[pos..]) {
            Some(n) => (&data[pos..pos + n], pos + n + 1),
            None => (&data[pos..], data.len()),
        };
        pos = next;
        if continues(line) {
            // Join continued lines: the `\` and its line end become a space.
            let mut joined = std::mem::take(&mut p.joined);
            joined.clear();
            let mut current = line;
            loop {
                let t = current.trim_ascii_end();
                if continues(current) && pos <= data.len() {
                    joined.extend_from_slice(&t[..t.len() - 1]);
                    joined.push(b' ');
                    if pos >= data.len() {
                        break;
                    }
                    let (l, n) = match memchr::memchr(b'\n', &data[pos..]) {
                        Some(n) => (&data[pos..pos + n], pos + n + 1),
                        None => (&data[pos..], data.len()),
                    };
                    current = l;
                    pos = n;
                } else {
                    joined.extend_from_slice(current);
                    break;
                }
            }
            p.line(&joined, (start + line_start) as u64)?;
            p.joined = joined;
        } else {
            p.line(line, (start + line_start) as u64)?;
        }
    }
    Ok(p.out)
}

/// Skips a `vn`/`vt` line whose values are not needed, counting it; `None` if it is continued.
#[inline]
fn skip_counted_line(data: &[u8], pos: usize, out: &mut ChunkOut) -> Option<usize> {
    let end = memchr::memchr(b'\n', &data[pos..]).map_or(data.len(), |n| pos + n);
    if continues(&data[pos..end]) {
        return None;
    }
    if data[pos + 1] == b'n' {
        out.normal_lines += 1;
    } else {
        out.texcoord_lines += 1;
    }
    Some((end + 1).min(data.len()))
}

/// Reads the digits at `*i` as a positive index (1-based, at most 10 digits); `None` otherwise.
#[inline]
fn fast_digits(data: &[u8], i: &mut usize) -> Option<u32> {
    let start = *i;
    let mut v: u64 = 0;
    while let Some(&b) = data.get(*i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        v = v * 10 + u64::from(d);
        *i += 1;
        if *i - start > 10 {
            return None;
        }
    }
    let n = *i - start;
    if n == 0 || n > 10 || v == 0 || v > u64::from(u32::MAX) {
        return None;
    }
    Some(v as u32)
}

/// After the last value: optional spaces and `\r`, then the line end. Returns the next line's start.
#[inline]
fn fast_line_end(data: &[u8], mut i: usize) -> Option<usize> {
    while let Some(&b) = data.get(i) {
        match b {
            b' ' | b'\t' | b'\r' => i += 1,
            b'\n' => return Some(i + 1),
            _ => return None,
        }
    }
    Some(i)
}

struct ChunkParser {
    out: ChunkOut,
    bases: Option<Bases>,
    keep_normals: bool,
    /// Vertex and normal index of each corner of the face being read.
    corners: Vec<(u32, u32)>,
    joined: Vec<u8>,
}

impl ChunkParser {
    /// `f` with up to 8 corners of positive indices (`v`, `v/t`, `v//n`, `v/t/n`), from just after `f `.
    #[inline]
    fn fast_face(&mut self, data: &[u8], mut i: usize, offset: u64) -> Option<usize> {
        let mut v = [0u32; 8];
        let mut n = [NO_INDEX; 8];
        let mut k = 0;
        loop {
            while data.get(i) == Some(&b' ') {
                i += 1;
            }
            match data.get(i) {
                Some(b'0'..=b'9') => {}
                _ => break,
            }
            if k == 8 {
                return None;
            }
            v[k] = fast_digits(data, &mut i)?;
            if data.get(i) == Some(&b'/') {
                i += 1;
                if data.get(i) != Some(&b'/') {
                    let t = fast_digits(data, &mut i)?;
                    if t > self.out.max_vt.0 {
                        self.out.max_vt = (t, offset);
                    }
                }
                if data.get(i) == Some(&b'/') {
                    i += 1;
                    n[k] = fast_digits(data, &mut i)?;
                    if n[k] > self.out.max_vn.0 {
                        self.out.max_vn = (n[k], offset);
                    }
                    n[k] -= 1;
                }
            }
            if v[k] > self.out.max_v.0 {
                self.out.max_v = (v[k], offset);
            }
            v[k] -= 1;
            k += 1;
        }
        let next = fast_line_end(data, i)?;
        if k == 3 {
            self.out.triangles.push([v[0], v[1], v[2]]);
            if self.keep_normals {
                self.out.corner_normals.push([n[0], n[1], n[2]]);
            }
            return Some(next);
        }
        if k < 3 {
            return None;
        }
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        corners.extend((0..k).map(|j| (v[j], n[j])));
        let ok = self.push_face(&corners, offset).is_ok();
        self.corners = corners;
        ok.then_some(next)
    }

    /// `v x y z` with three plain decimals, from just after `v `.
    #[inline]
    fn fast_vertex(&mut self, data: &[u8], mut i: usize) -> Option<usize> {
        let mut p = [0.0f32; 3];
        for c in &mut p {
            while data.get(i) == Some(&b' ') {
                i += 1;
            }
            let (value, used) = super::number::fast_path(&data[i.min(data.len())..])?;
            *c = value;
            i += used;
            match data.get(i) {
                None | Some(b' ' | b'\t' | b'\r' | b'\n') => {}
                _ => return None,
            }
        }
        let next = fast_line_end(data, i)?;
        if !self.out.colours.is_empty() {
            self.out.colours.push([1.0; 3]);
        }
        self.out.positions.push(p);
        Some(next)
    }

    #[inline]
    fn line(&mut self, line: &[u8], offset: u64) -> ParseResult<()> {
        let i = skip_space(line, 0);
        let l = &line[i..];
        let Some(&first) = l.first() else {
            return Ok(());
        };
        let second = l.get(1).copied();
        let spaced = |k: usize| l.get(k).is_none_or(|&b| is_space(b));
        match first {
            b'v' if spaced(1) => self.vertex(l, offset),
            b'f' if spaced(1) => self.face(l, offset),
            b'v' if second == Some(b'n') && spaced(2) => {
                self.out.normal_lines += 1;
                if self.keep_normals {
                    let mut n = [0.0f32; 3];
                    let count = self.numbers(l, 2, &mut n, offset)?;
                    if count < 3 {
                        return Err(ParseError {
                            offset: Some(offset),
                            kind: ErrorKind::syntax("a normal (vn) needs 3 numbers"),
                        });
                    }
                    self.out.file_normals.push(n);
                }
                Ok(())
            }
            b'v' if second == Some(b't') && spaced(2) => {
                self.out.texcoord_lines += 1;
                Ok(())
            }
            b'#' => Ok(()),
            _ => self.statement(l, offset),
        }
    }

    /// Less frequent statements: groups, materials, smoothing, and everything unknown.
    fn statement(&mut self, l: &[u8], offset: u64) -> ParseResult<()> {
        let end = l.iter().position(|&b| is_space(b)).unwrap_or(l.len());
        let keyword = &l[..end];
        let at = self.out.triangles.len() as u32;
        match keyword {
            b"g" => {
                let name = name_after(l, 1);
                let name = if name.is_empty() { "default".to_owned() } else { name };
                self.out.events.push((at, Event::Group(name)));
            }
            b"o" => {
                let name = name_after(l, 1);
                let name = if name.is_empty() { "default".to_owned() } else { name };
                self.out.events.push((at, Event::Object(name)));
            }
            b"usemtl" => self.out.events.push((at, Event::Material(name_after(l, 6)))),
            b"mtllib" => self.out.events.push((at, Event::Library(name_after(l, 6)))),
            b"s" => {}
            b"l" | b"p" => {
                let what = if keyword == b"l" { "line (l)" } else { "point (p)" };
                self.out.warnings.add(
                    if keyword == b"l" { "line-element" } else { "point-element" },
                    Some(offset),
                    || format!("{what} elements are not surfaces and were skipped"),
                );
            }
            _ => {
                let k = String::from_utf8_lossy(keyword).chars().take(24).collect::<String>();
                self.out.warnings.add("unknown-statement", Some(offset), || format!("unknown statement '{k}' skipped"));
            }
        }
        Ok(())
    }

    /// Parses up to `out.len()` numbers after the keyword; returns how many there were (more are counted, not kept).
    #[inline]
    fn numbers(&mut self, l: &[u8], keyword_len: usize, out: &mut [f32], offset: u64) -> ParseResult<usize> {
        let mut i = keyword_len;
        let mut count = 0;
        loop {
            i = skip_space(l, i);
            if i >= l.len() || l[i] == b'#' {
                return Ok(count);
            }
            let Some((value, used)) = super::number::parse_f32(&l[i..]) else {
                return Err(bad_number(l, i, offset));
            };
            if used == 0 || (i + used < l.len() && !is_space(l[i + used]) && l[i + used] != b'#') {
                return Err(bad_number(l, i, offset));
            }
            if count < out.len() {
                out[count] = value;
            }
            count += 1;
            i += used;
        }
    }

    #[inline]
    fn vertex(&mut self, l: &[u8], offset: u64) -> ParseResult<()> {
        let mut v = [0.0f32; 7];
        let count = self.numbers(l, 1, &mut v, offset)?;
        if count < 3 {
            return Err(ParseError {
                offset: Some(offset),
                kind: ErrorKind::syntax(format!("a vertex (v) needs 3 coordinates, this one has {count}")),
            });
        }
        let p = [v[0], v[1], v[2]];
        if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
            if self.out.nonfinite.0 == 0 {
                self.out.nonfinite.1 = offset;
            }
            self.out.nonfinite.0 += 1;
        }
        let colour = match count {
            3 | 4 => None,
            6 => Some([v[3], v[4], v[5]]),
            7 => Some([v[4], v[5], v[6]]),
            _ => {
                self.out.warnings.add("vertex-values", Some(offset), || {
                    format!("a vertex with {count} values: expected 3 (x y z), 4 (x y z w), 6 or 7 (with r g b); extra values ignored")
                });
                None
            }
        };
        let out = &mut self.out;
        match colour {
            Some(c) => {
                if out.colours.len() < out.positions.len() {
                    out.colours.resize(out.positions.len(), [1.0; 3]);
                }
                out.colours.push(c);
            }
            None if !out.colours.is_empty() => out.colours.push([1.0; 3]),
            None => {}
        }
        out.positions.push(p);
        Ok(())
    }

    /// Parses an index; relative ones resolve against `count` (the number of elements so far).
    #[inline]
    fn index(
        &mut self,
        l: &[u8],
        i: &mut usize,
        count: usize,
        base: Option<u32>,
        what: &'static str,
        offset: u64,
    ) -> ParseResult<Option<u32>> {
        let start = *i;
        let negative = l.get(*i) == Some(&b'-');
        if negative || l.get(*i) == Some(&b'+') {
            *i += 1;
        }
        let digits_start = *i;
        let mut value: u64 = 0;
        while let Some(&b) = l.get(*i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            value = value * 10 + u64::from(d);
            *i += 1;
            if *i - digits_start > 10 {
                break;
            }
        }
        if value > u64::from(u32::MAX) || l.get(*i).is_some_and(u8::is_ascii_digit) {
            let msg = format!("{what} index {} is too large (Vena indexes up to 4 billion)", token_at(l, start));
            return Err(ParseError { offset: Some(offset), kind: ErrorKind::syntax(msg) });
        }
        if *i == digits_start {
            if *i == start {
                return Ok(None); // empty slot, as in `1//3`
            }
            return Err(bad_number(l, start, offset));
        }
        if value == 0 {
            return Err(ParseError { offset: Some(offset), kind: ErrorKind::ZeroIndex { what } });
        }
        let value = value as u32;
        if !negative {
            return Ok(Some(value - 1));
        }
        let Some(base) = base else {
            self.out.needs_bases = true;
            return Ok(Some(0));
        };
        let available = u64::from(base) + count as u64;
        if u64::from(value) > available {
            return Err(ParseError {
                offset: Some(offset),
                kind: ErrorKind::IndexOutOfRange { what, index: -i64::from(value), count: available },
            });
        }
        Ok(Some((available - u64::from(value)) as u32))
    }

    fn face(&mut self, l: &[u8], offset: u64) -> ParseResult<()> {
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        let mut i = 1;
        let (nv, nvt, nvn) =
            (self.out.positions.len(), self.out.texcoord_lines as usize, self.out.normal_lines as usize);
        let bases = self.bases;
        loop {
            i = skip_space(l, i);
            if i >= l.len() || l[i] == b'#' {
                break;
            }
            let Some(v) = self.index(l, &mut i, nv, bases.map(|b| b.v), "vertex", offset)? else {
                return Err(bad_number(l, i, offset));
            };
            let mut n = NO_INDEX;
            if l.get(i) == Some(&b'/') {
                i += 1;
                if let Some(t) = self.index(l, &mut i, nvt, bases.map(|b| b.vt), "texture", offset)? {
                    note_max(&mut self.out.max_vt, t, offset);
                }
                if l.get(i) == Some(&b'/') {
                    i += 1;
                    if let Some(k) = self.index(l, &mut i, nvn, bases.map(|b| b.vn), "normal", offset)? {
                        note_max(&mut self.out.max_vn, k, offset);
                        n = k;
                    }
                }
            }
            if i < l.len() && !is_space(l[i]) && l[i] != b'#' {
                let s = l[..i].iter().rposition(|&b| is_space(b)).map_or(0, |p| p + 1);
                return Err(bad_number(l, s, offset));
            }
            note_max(&mut self.out.max_v, v, offset);
            corners.push((v, n));
        }
        let result = self.push_face(&corners, offset);
        self.corners = corners;
        result
    }

    fn push_face(&mut self, corners: &[(u32, u32)], offset: u64) -> ParseResult<()> {
        let out = &mut self.out;
        match corners.len() {
            0..=2 => Err(ParseError { offset: Some(offset), kind: ErrorKind::FaceTooSmall { corners: corners.len() } }),
            3 => {
                out.triangles.push([corners[0].0, corners[1].0, corners[2].0]);
                if self.keep_normals {
                    out.corner_normals.push([corners[0].1, corners[1].1, corners[2].1]);
                }
                Ok(())
            }
            n => {
                super::build::check_triangle_count(out.triangles.len() + n)?;
                out.polygons.push(Polygon {
                    slot: out.triangles.len() as u32,
                    corners: out.poly_corners.len() as u32,
                    len: n as u32,
                });
                out.poly_corners.extend(corners.iter().map(|c| c.0));
                out.triangles.resize(out.triangles.len() + n - 2, [0; 3]);
                if self.keep_normals {
                    out.poly_normals.extend(corners.iter().map(|c| c.1));
                    out.corner_normals.resize(out.triangles.len(), [NO_INDEX; 3]);
                }
                Ok(())
            }
        }
    }
}

/// Records the largest 1-based index seen (from a 0-based one) with where it was.
#[inline]
fn note_max(max: &mut (u32, u64), zero_based: u32, offset: u64) {
    let one_based = zero_based.saturating_add(1);
    if one_based > max.0 {
        *max = (one_based, offset);
    }
}

fn bad_number(l: &[u8], i: usize, offset: u64) -> ParseError {
    ParseError { offset: Some(offset), kind: ErrorKind::BadNumber { token: token_at(l, i) } }
}

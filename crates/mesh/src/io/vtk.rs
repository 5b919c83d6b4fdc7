//! VTK legacy files (`.vtk`) with `DATASET POLYDATA`, ASCII or BINARY (big-endian), in both the
//! classic cell layout (`POLYGONS n size` then count-prefixed cells) and the 5.1 layout (`OFFSETS`
//! and `CONNECTIVITY` arrays) that current VTK and 3D Slicer write. Polygons and triangle strips
//! become triangles; vertices and lines are skipped with a warning.

use super::build::{Faces, RawMesh};
use super::source::decode_text;
use super::values::{Endian, Scalar, Tokens};
use super::{Ctx, Locate, NormalsSource, ReadResult};
use crate::error::{ErrorKind, ParseError, ParseResult};
use crate::warning::Warnings;

pub(crate) fn read<'s>(bytes: &'s [u8], ctx: &Ctx<'_>) -> ReadResult<'s> {
    // Binary files hold text keywords between binary blocks; offsets are named as bytes then.
    let binary = is_binary(bytes);
    if binary {
        return Reader::new(bytes, true, ctx).run().map(|r| (r, Locate::Bytes)).map_err(|e| (e, Locate::Bytes));
    }
    let text = decode_text(bytes);
    let result = Reader::new(&text, false, ctx).run();
    let locate = Locate::Lines(text);
    match result {
        Ok(raw) => Ok((raw, locate)),
        Err(e) => Err((e, locate)),
    }
}

fn is_binary(bytes: &[u8]) -> bool {
    bytes.split(|&b| b == b'\n').nth(2).is_some_and(|l| l.trim_ascii().eq_ignore_ascii_case(b"BINARY"))
}

struct Reader<'a, 'c> {
    t: Tokens<'a>,
    binary: bool,
    ctx: &'a Ctx<'c>,
    warnings: Warnings,
}

/// Cells of one section, as offsets into a connectivity array.
struct Cells {
    offsets: Vec<i64>,
    connectivity: Vec<i64>,
}

impl<'a, 'c> Reader<'a, 'c> {
    fn new(data: &'a [u8], binary: bool, ctx: &'a Ctx<'c>) -> Self {
        Reader { t: Tokens::new(data, 0), binary, ctx, warnings: Warnings::default() }
    }

    fn err(&self, at: usize, msg: impl Into<String>) -> ParseError {
        ParseError::at(at, ErrorKind::syntax(msg))
    }

    fn run(mut self) -> ParseResult<RawMesh> {
        let first = self.t.rest_of_line();
        if !first.starts_with(b"# vtk DataFile") {
            return Err(self.err(0, "not a VTK legacy file: the first line must be '# vtk DataFile Version …'"));
        }
        let _title = self.t.rest_of_line();
        let (enc, at) = self.t.expect("ASCII or BINARY")?;
        if !enc.eq_ignore_ascii_case(b"ASCII") && !enc.eq_ignore_ascii_case(b"BINARY") {
            return Err(self.err(at, "the third line must be ASCII or BINARY"));
        }
        let (kw, at) = self.t.expect("DATASET")?;
        if !kw.eq_ignore_ascii_case(b"DATASET") {
            return Err(self.err(at, "expected 'DATASET POLYDATA'"));
        }
        let (kind, at) = self.t.expect("a dataset type")?;
        if !kind.eq_ignore_ascii_case(b"POLYDATA") {
            let k = String::from_utf8_lossy(kind).into_owned();
            return Err(ParseError::at(
                at,
                ErrorKind::Unsupported(format!("DATASET {k} is not supported: Vena reads surface models (POLYDATA)")),
            ));
        }
        let mut positions: Vec<[f32; 3]> = Vec::new();
        let mut faces = Faces::default();
        let mut normals = None;
        let mut colours = None;
        let mut max_index = (-1i64, 0usize);
        let mut point_data = false;
        // The point data's SCALARS, VECTORS and FIELD arrays, kept as the mesh's arrays; the cell
        // data's, per cell, and for each triangle its section (0 verts, 1 lines, 2 polygons,
        // 3 strips) and cell there: VTK numbers cells verts, lines, polygons, strips.
        let mut arrays: Vec<crate::mesh::PointArray> = Vec::new();
        let mut cell_arrays: Vec<crate::mesh::PointArray> = Vec::new();
        let mut source: Vec<(u8, u32)> = Vec::new();
        let mut section_cells = [0usize; 4];
        // Attribute arrays have one tuple per point (POINT_DATA n) or per cell (CELL_DATA n).
        let mut data_count = 0usize;
        while let Some((kw, at)) = self.t.next_token() {
            self.ctx.check()?;
            let upper = kw.to_ascii_uppercase();
            match upper.as_slice() {
                b"POINTS" => {
                    let n = self.count("a point count")?;
                    let ty = self.scalar_type()?;
                    let values =
                        self.values(n.checked_mul(3).ok_or_else(|| self.err(at, "absurd point count"))?, ty, at)?;
                    if n > u32::MAX as usize {
                        return Err(ErrorKind::TooLarge(format!("{n} points is more than Vena can index")).into());
                    }
                    positions = values.chunks_exact(3).map(|c| [c[0] as f32, c[1] as f32, c[2] as f32]).collect();
                }
                b"POLYGONS" | b"TRIANGLE_STRIPS" | b"VERTICES" | b"LINES" => {
                    let cells = self.cells(at)?;
                    let what = upper.clone();
                    let kind: u8 = match what.as_slice() {
                        b"VERTICES" => 0,
                        b"LINES" => 1,
                        b"POLYGONS" => 2,
                        _ => 3,
                    };
                    section_cells[kind as usize] = cells.offsets.len().saturating_sub(1);
                    let mut face = Vec::new();
                    for c in 0..cells.offsets.len().saturating_sub(1) {
                        let before = faces.triangles.len();
                        let (s, e) = (cells.offsets[c], cells.offsets[c + 1]);
                        if s < 0 || e < s || e as usize > cells.connectivity.len() {
                            return Err(self.err(at, "cell offsets are not increasing or run past the connectivity"));
                        }
                        let ids = &cells.connectivity[s as usize..e as usize];
                        for &id in ids {
                            if id < 0 || id > i64::from(u32::MAX) {
                                return Err(ParseError::at(
                                    at,
                                    ErrorKind::IndexOutOfRange {
                                        what: "point",
                                        index: id,
                                        count: positions.len() as u64,
                                    },
                                ));
                            }
                            if id > max_index.0 {
                                max_index = (id, at);
                            }
                        }
                        face.clear();
                        face.extend(ids.iter().map(|&i| i as u32));
                        match what.as_slice() {
                            b"POLYGONS" => faces.push(&face).map_err(|k| ParseError::at(at, k))?,
                            b"TRIANGLE_STRIPS" => faces.push_strip(&face),
                            _ => {}
                        }
                        source.resize(source.len() + faces.triangles.len() - before, (kind, c as u32));
                    }
                    if matches!(what.as_slice(), b"VERTICES" | b"LINES") && cells.offsets.len() > 1 {
                        let w = String::from_utf8_lossy(&what).to_lowercase();
                        self.warnings.add("skipped-cells", Some(at as u64), || {
                            format!("{w} cells are not surfaces and were skipped")
                        });
                    }
                }
                b"POINT_DATA" => {
                    data_count = self.count("a point count")?;
                    point_data = true;
                }
                b"CELL_DATA" => {
                    data_count = self.count("a cell count")?;
                    point_data = false;
                }
                b"NORMALS" => {
                    let _name = self.t.expect("a name")?;
                    let ty = self.scalar_type()?;
                    let n = data_count;
                    let v = self.values(n * 3, ty, at)?;
                    if point_data && n == positions.len() && self.ctx.options().normals == NormalsSource::File {
                        normals = Some(
                            v.chunks_exact(3).map(|c| [c[0] as f32, c[1] as f32, c[2] as f32]).collect::<Vec<_>>(),
                        );
                    }
                }
                b"COLOR_SCALARS" => {
                    let _name = self.t.expect("a name")?;
                    let comps = self.count("a component count")?;
                    let n = data_count;
                    let total = n.checked_mul(comps).ok_or_else(|| self.err(at, "absurd component count"))?;
                    let (ty, scale) = if self.binary { (Scalar::U8, 1.0 / 255.0) } else { (Scalar::F32, 1.0) };
                    let v = self.values(total, ty, at)?;
                    if point_data && n == positions.len() && comps >= 3 {
                        colours = Some(
                            v.chunks_exact(comps).map(|c| [0, 1, 2].map(|k| (c[k] * scale) as f32)).collect::<Vec<_>>(),
                        );
                    }
                }
                b"SCALARS" => {
                    let name = String::from_utf8_lossy(self.t.expect("a name")?.0).into_owned();
                    let ty = self.scalar_type()?;
                    // Optional component count, then LOOKUP_TABLE.
                    let save = self.t.pos;
                    let mut comps = 1;
                    if let Some((tok, _)) = self.t.next_token() {
                        if let Some(c) = super::values::parse_i64(tok) {
                            comps = c.clamp(1, 4) as usize;
                        } else {
                            self.t.pos = save;
                        }
                    }
                    let (lt, lat) = self.t.expect("LOOKUP_TABLE")?;
                    if !lt.eq_ignore_ascii_case(b"LOOKUP_TABLE") {
                        return Err(self.err(lat, "SCALARS must be followed by LOOKUP_TABLE"));
                    }
                    self.t.expect("a table name")?;
                    let n = data_count;
                    let v = self.values(n * comps, ty, at)?;
                    if point_data {
                        arrays.push(array(name, comps, &v));
                    } else {
                        cell_arrays.push(array(name, comps, &v));
                    }
                }
                b"VECTORS" | b"TENSORS" | b"TEXTURE_COORDINATES" => {
                    let name = String::from_utf8_lossy(self.t.expect("a name")?.0).into_owned();
                    let per = match upper.as_slice() {
                        b"VECTORS" => 3,
                        b"TENSORS" => 9,
                        _ => self.count("a dimension")?.clamp(1, 3),
                    };
                    let ty = self.scalar_type()?;
                    let n = data_count;
                    let v = self.values(n * per, ty, at)?;
                    if upper.as_slice() == b"VECTORS" {
                        if point_data { &mut arrays } else { &mut cell_arrays }.push(array(name, per, &v));
                    }
                }
                b"LOOKUP_TABLE" => {
                    self.t.expect("a table name")?;
                    let n = self.count("a table size")?;
                    let ty = if self.binary { Scalar::U8 } else { Scalar::F32 };
                    self.values(n * 4, ty, at)?;
                }
                b"FIELD" => {
                    self.t.expect("a field name")?;
                    let count = self.count("an array count")?;
                    for _ in 0..count {
                        let (name, aat) = self.t.expect("an array name")?;
                        let name = String::from_utf8_lossy(name).into_owned();
                        let comps = self.count("a component count")?;
                        let tuples = self.count("a tuple count")?;
                        let ty = self.scalar_type()?;
                        let total = comps.checked_mul(tuples).ok_or_else(|| self.err(aat, "absurd field size"))?;
                        let v = self.values(total, ty, aat)?;
                        if tuples == data_count && comps >= 1 {
                            if point_data { &mut arrays } else { &mut cell_arrays }.push(array(name, comps, &v));
                        }
                    }
                }
                b"METADATA" => self.skip_metadata(),
                _ => {
                    let k = String::from_utf8_lossy(kw).chars().take(24).collect::<String>();
                    return Err(self.err(at, format!("unknown keyword '{k}'")));
                }
            }
        }
        if max_index.0 >= positions.len() as i64 {
            let kind = ErrorKind::IndexOutOfRange { what: "point", index: max_index.0, count: positions.len() as u64 };
            return Err(ParseError::at(max_index.1, kind));
        }
        let triangles = faces.into_triangles(&positions);
        let positions_len = positions.len();
        if normals.as_ref().is_some_and(|n: &Vec<[f32; 3]>| n.len() != positions.len()) {
            normals = None;
        }
        Ok(RawMesh {
            positions,
            triangles,
            colours,
            normals,
            runs: Vec::new(),
            warnings: self.warnings,
            // Arrays of another length than the points' belong to no point.
            point_data: arrays.into_iter().filter(|a| a.values.len() == positions_len * a.components).collect(),
            cell_data: cell_arrays
                .iter()
                .filter_map(|a| super::build::cell_array_per_triangle(a, &source, section_cells))
                .collect(),
        })
    }

    fn count(&mut self, what: &str) -> ParseResult<usize> {
        let (t, at) = self.t.expect(what)?;
        let v = super::values::parse_i64(t).ok_or_else(|| super::values::bad(t, at))?;
        usize::try_from(v).map_err(|_| self.err(at, format!("{what} cannot be {v}")))
    }

    fn scalar_type(&mut self) -> ParseResult<Scalar> {
        let (t, at) = self.t.expect("a data type")?;
        Scalar::from_vtk(t).ok_or_else(|| self.err(at, format!("unknown data type '{}'", String::from_utf8_lossy(t))))
    }

    /// Reads `n` values of type `ty`: text tokens, or big-endian binary after the keyword's line.
    fn values(&mut self, n: usize, ty: Scalar, at: usize) -> ParseResult<Vec<f64>> {
        let remaining = self.t.data.len().saturating_sub(self.t.pos);
        let min = if self.binary { ty.size() } else { 2 };
        if n > remaining / min + 1 {
            let kind = ErrorKind::ImpossibleCount { what: "values", claimed: n as u64, room: (remaining / min) as u64 };
            return Err(ParseError::at(at, kind));
        }
        if self.binary {
            self.t.skip_line();
            let size = ty.size();
            let start = self.t.pos;
            if self.t.data.len() - start < n * size {
                return Err(ParseError::at(
                    start,
                    ErrorKind::Truncated(format!("{n} values of {size} bytes expected")),
                ));
            }
            let v =
                self.t.data[start..start + n * size].chunks_exact(size).map(|b| ty.read_f64(b, Endian::Big)).collect();
            self.t.pos = start + n * size;
            self.ctx.advance(n * size);
            Ok(v)
        } else {
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                v.push(self.t.f64("a number")?);
            }
            self.ctx.advance(n * 4);
            Ok(v)
        }
    }

    fn ints(&mut self, n: usize, ty: Scalar, at: usize) -> ParseResult<Vec<i64>> {
        let v = self.values(n, ty, at)?;
        v.into_iter()
            .map(|x| super::values::whole(x).ok_or_else(|| self.err(at, "a cell index is not a whole number")))
            .collect()
    }

    /// A cell section in either layout, as offsets + connectivity.
    fn cells(&mut self, at: usize) -> ParseResult<Cells> {
        let a = self.count("a cell count")?;
        let b = self.count("a size")?;
        // 5.1 layout: the next keyword is OFFSETS.
        let save = self.t.pos;
        if let Some((kw, _)) = self.t.next_token()
            && kw.eq_ignore_ascii_case(b"OFFSETS")
        {
            let ty = self.scalar_type()?;
            let offsets = self.ints(a, ty, at)?;
            let (kw, cat) = self.t.expect("CONNECTIVITY")?;
            if !kw.eq_ignore_ascii_case(b"CONNECTIVITY") {
                return Err(self.err(cat, "expected CONNECTIVITY after OFFSETS"));
            }
            let ty = self.scalar_type()?;
            let connectivity = self.ints(b, ty, cat)?;
            return Ok(Cells { offsets, connectivity });
        }
        self.t.pos = save;
        // Classic layout: `b` integers, each cell a count followed by its point ids.
        let ty = Scalar::I32;
        let raw = self.ints(b, ty, at)?;
        // Every cell takes at least its count: more cells than integers is impossible.
        if a > raw.len() {
            let kind = ErrorKind::ImpossibleCount { what: "cells", claimed: a as u64, room: raw.len() as u64 };
            return Err(ParseError::at(at, kind));
        }
        let mut offsets = Vec::with_capacity(a + 1);
        let mut connectivity = Vec::with_capacity(b.saturating_sub(a));
        let mut i = 0;
        offsets.push(0);
        for _ in 0..a {
            let Some(&count) = raw.get(i) else {
                return Err(self.err(at, "fewer cell entries than the cell count says"));
            };
            if count < 0 || i + 1 + count as usize > raw.len() {
                return Err(self.err(at, "a cell's point count runs past the section size"));
            }
            connectivity.extend_from_slice(&raw[i + 1..i + 1 + count as usize]);
            offsets.push(connectivity.len() as i64);
            i += 1 + count as usize;
        }
        Ok(Cells { offsets, connectivity })
    }

    /// `METADATA` blocks (5.x) end at a blank line.
    fn skip_metadata(&mut self) {
        self.t.skip_line();
        loop {
            if self.t.pos >= self.t.data.len() {
                return;
            }
            let line = self.t.rest_of_line();
            if line.is_empty() {
                return;
            }
        }
    }
}

/// A point-data array of the file, its values as f32 (VTK's `-nan`/`inf` included).
fn array(name: String, components: usize, values: &[f64]) -> crate::mesh::PointArray {
    crate::mesh::PointArray { name, components, values: values.iter().map(|&v| v as f32).collect() }
}

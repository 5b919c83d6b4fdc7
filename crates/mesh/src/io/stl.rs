//! STL, ASCII and binary (SPEC §1.2). Binary is recognised by its size (84 + 50 × count bytes), so a
//! binary file whose 80-byte header happens to start with `solid` is still read as binary. Corners
//! are welded into shared vertices; each `solid` of an ASCII file becomes a group.

use rayon::prelude::*;

use super::build::{RawMesh, Run};
use super::source::decode_text;
use super::weld::weld;
use super::{Ctx, Locate, ReadResult};
use crate::error::{ErrorKind, ParseError, ParseResult};
use crate::warning::Warnings;

const HEADER: usize = 84;
const RECORD: usize = 50;

/// Whether the bytes have exactly the size a binary STL with their triangle count must have.
pub(crate) fn looks_binary(bytes: &[u8]) -> bool {
    bytes.len() >= HEADER && HEADER as u64 + RECORD as u64 * u64::from(count(bytes)) == bytes.len() as u64
}

fn count(bytes: &[u8]) -> u32 {
    u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]])
}

pub(crate) fn read<'s>(bytes: &'s [u8], ctx: &Ctx<'_>) -> ReadResult<'s> {
    // A binary header may start with `solid`; text has no NUL bytes, binary records nearly always do.
    let has_nul = memchr::memchr(0, &bytes[..bytes.len().min(4096)]).is_some();
    let starts_solid = bytes.trim_ascii_start().starts_with(b"solid") && !has_nul;
    if looks_binary(bytes) || (!starts_solid && bytes.len() >= HEADER) {
        return read_binary(bytes, ctx).map(|r| (r, Locate::Bytes)).map_err(|e| (e, Locate::Bytes));
    }
    if !starts_solid {
        let kind = ErrorKind::Truncated(format!(
            "{} bytes is shorter than a binary STL header (84 bytes), and the file is not ASCII STL",
            bytes.len()
        ));
        return Err((ParseError::whole(kind), Locate::Bytes));
    }
    let text = decode_text(bytes);
    let result = read_ascii(&text, ctx);
    let locate = Locate::Lines(text);
    match result {
        Ok(raw) => Ok((raw, locate)),
        Err(e) => Err((e, locate)),
    }
}

fn read_binary(bytes: &[u8], ctx: &Ctx<'_>) -> ParseResult<RawMesh> {
    let claimed = count(bytes) as u64;
    let room = ((bytes.len() - HEADER) / RECORD) as u64;
    let mut warnings = Warnings::default();
    if claimed > room {
        if room == 0 || claimed > room + room / 2 + 1 {
            let kind = ErrorKind::ImpossibleCount { what: "triangles", claimed, room };
            return Err(ParseError { offset: Some(80), kind });
        }
        let kind = ErrorKind::Truncated(format!("the header says {claimed} triangles but only {room} are complete"));
        return Err(ParseError { offset: Some((HEADER + room as usize * RECORD) as u64), kind });
    }
    let n = claimed as usize;
    let extra = bytes.len() - HEADER - n * RECORD;
    if extra > 0 {
        warnings.add("trailing-bytes", Some((HEADER + n * RECORD) as u64), || {
            format!("{extra} bytes after the last of the {n} triangles were ignored")
        });
    }
    let records = &bytes[HEADER..HEADER + n * RECORD];
    let corners: Vec<[f32; 3]> = records
        .par_chunks(RECORD * 65536)
        .flat_map_iter(|block| {
            ctx.advance(block.len());
            block.chunks_exact(RECORD).flat_map(|r| {
                let f = |k: usize| f32::from_le_bytes([r[k], r[k + 1], r[k + 2], r[k + 3]]);
                // Bytes 0..12 are the facet normal, which the corners' order already implies.
                (0..3).map(move |c| [f(12 + 12 * c), f(16 + 12 * c), f(20 + 12 * c)])
            })
        })
        .collect();
    ctx.check()?;
    Ok(welded(&corners, vec![], warnings))
}

fn welded(corners: &[[f32; 3]], runs: Vec<Run>, warnings: Warnings) -> RawMesh {
    let (positions, indices) = weld(corners);
    let triangles = indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    RawMesh { positions, triangles, runs, warnings, ..RawMesh::default() }
}

fn read_ascii(text: &[u8], ctx: &Ctx<'_>) -> ParseResult<RawMesh> {
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(text.len() / 80);
    let mut runs = Vec::new();
    let mut warnings = Warnings::default();
    let mut facet: Vec<[f32; 3]> = Vec::with_capacity(3);
    let mut facet_at = 0usize;
    let mut in_facet = false;
    let mut pos = 0;
    let mut since_report = 0;
    while pos < text.len() {
        let start = pos;
        let end = memchr::memchr(b'\n', &text[pos..]).map_or(text.len(), |p| pos + p);
        pos = end + 1;
        since_report += end - start;
        if since_report > 1 << 20 {
            ctx.advance(since_report);
            ctx.check()?;
            since_report = 0;
        }
        let line = text[start..end].trim_ascii();
        let mut words = line.split(|b| b.is_ascii_whitespace()).filter(|w| !w.is_empty());
        let Some(keyword) = words.next() else {
            continue;
        };
        let err = |msg: String| ParseError::at(start, ErrorKind::syntax(msg));
        match keyword {
            b"solid" => {
                let name = String::from_utf8_lossy(line[5..].trim_ascii()).trim_matches('"').to_owned();
                let name = if name.is_empty() { "solid".to_owned() } else { name };
                runs.push(Run { start: (corners.len() / 3) as u32, name, material: None, colour: None });
            }
            b"facet" => {
                if in_facet {
                    return Err(err("'facet' before the previous facet's 'endfacet'".to_owned()));
                }
                in_facet = true;
                facet.clear();
                facet_at = start;
            }
            b"vertex" => {
                if !in_facet {
                    return Err(err("'vertex' outside a facet".to_owned()));
                }
                let mut v = [0.0f32; 3];
                for c in &mut v {
                    let w = words.next().ok_or_else(|| err("a vertex needs 3 coordinates".to_owned()))?;
                    *c = fast_float2::parse(w).map_err(|_| {
                        ParseError::at(start, ErrorKind::BadNumber { token: String::from_utf8_lossy(w).into_owned() })
                    })?;
                }
                facet.push(v);
            }
            b"endfacet" => {
                if !in_facet {
                    return Err(err("'endfacet' without 'facet'".to_owned()));
                }
                in_facet = false;
                match facet.len() {
                    0..=2 => {
                        let kind = ErrorKind::FaceTooSmall { corners: facet.len() };
                        return Err(ParseError::at(facet_at, kind));
                    }
                    3 => corners.extend_from_slice(&facet),
                    n => {
                        // Not standard, but some writers put polygons in a loop: fan them.
                        warnings.add("stl-polygon", Some(facet_at as u64), || {
                            format!("a facet with {n} vertices was split into triangles")
                        });
                        for k in 1..n - 1 {
                            corners.extend_from_slice(&[facet[0], facet[k], facet[k + 1]]);
                        }
                    }
                }
            }
            b"outer" | b"endloop" | b"endsolid" => {}
            _ => {
                let k = String::from_utf8_lossy(keyword).chars().take(24).collect::<String>();
                warnings.add("unknown-statement", Some(start as u64), || format!("unknown STL keyword '{k}' skipped"));
            }
        }
    }
    if in_facet {
        let kind = ErrorKind::Truncated("the last facet has no 'endfacet'".to_owned());
        return Err(ParseError::at(facet_at, kind));
    }
    if corners.len() / 3 > u32::MAX as usize {
        return Err(ErrorKind::TooLarge("more than 4 billion triangles".to_owned()).into());
    }
    Ok(welded(&corners, runs, warnings))
}

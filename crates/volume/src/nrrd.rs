//! NRRD (`.nrrd` with its data attached, `.nhdr` with a `data file`), raw, gzip or ASCII data,
//! placed by `space directions` and `space origin` in any of NRRD's spaces (or by `spacings`),
//! and Slicer's `.seg.nrrd` segment names, colours and label values.

use std::io::{BufRead, BufReader, Read};

use glam::{DMat4, DVec3, DVec4};

use crate::error::{ErrorKind, header};
use crate::samples::{ScalarType, read_decoded};
use crate::{Format, Input, Segment, Volume, check_dims};

/// The most header text read before the blank line that ends it.
const MAX_HEADER: u64 = 1 << 20;

pub(crate) fn read(input: &Input<'_>) -> Result<Volume, ErrorKind> {
    let path = input.path();
    let mut reader = input.open()?;
    let mut fields: Vec<(String, String)> = Vec::new();
    let mut pairs: Vec<(String, String)> = Vec::new();
    let mut line = String::new();
    let mut read = 0u64;
    let mut first = true;
    loop {
        line.clear();
        let n = (&mut reader).take(MAX_HEADER - read).read_line(&mut line).map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => header("binary data inside the header: it must end with a blank line"),
            _ => ErrorKind::Io(e),
        })?;
        read += n as u64;
        if n == 0 {
            if read >= MAX_HEADER {
                return Err(header("the header is over 1 MiB long"));
            }
            break; // A detached header may end without a blank line.
        }
        let text = line.trim_end_matches(['\n', '\r']);
        if first {
            if !text.starts_with("NRRD000") {
                return Err(header("not a NRRD file (no 'NRRD000' magic)"));
            }
            first = false;
            continue;
        }
        if text.is_empty() {
            break;
        }
        if text.starts_with('#') {
            continue;
        }
        if let Some((k, v)) = text.split_once(":=") {
            pairs.push((k.to_owned(), v.to_owned()));
        } else if let Some((k, v)) = text.split_once(": ") {
            fields.push((k.trim().to_ascii_lowercase(), v.trim().to_owned()));
        } else {
            return Err(header(format!("'{text}' is neither a field ('key: value') nor a key/value ('key:=value')")));
        }
    }
    let field = |k: &str| fields.iter().find(|(f, _)| f == k).map(|(_, v)| v.as_str());
    let need = |k: &str| field(k).ok_or_else(|| header(format!("no '{k}' field")));
    let scalar = scalar_type(need("type")?)?;
    let dimension: usize = need("dimension")?
        .parse()
        .map_err(|_| header(format!("dimension '{}' is not a number", need("dimension").unwrap_or(""))))?;
    let sizes: Vec<i64> = numbers(need("sizes")?)?;
    if sizes.len() != dimension {
        return Err(header(format!("{} sizes for dimension {dimension}", sizes.len())));
    }
    // A leading non-spatial axis of size 1 (Slicer's single-layer segmentations) is dropped.
    let directions = field("space directions").map(vectors).transpose()?;
    let kinds: Vec<String> =
        field("kinds").map(|k| k.split_whitespace().map(str::to_owned).collect()).unwrap_or_default();
    let mut spatial: Vec<usize> = (0..dimension).collect();
    if let Some(d) = &directions {
        spatial.retain(|&a| d.get(a).is_some_and(Option::is_some));
    } else {
        spatial.retain(|&a| kinds.get(a).is_none_or(|k| k == "domain" || k == "space"));
    }
    for a in 0..dimension {
        if !spatial.contains(&a) && sizes[a] != 1 {
            return Err(ErrorKind::Unsupported(format!(
                "axis {} is not spatial and has {} samples (a multi-layer segmentation or a vector image): Vena opens one 3-D volume",
                a + 1,
                sizes[a]
            )));
        }
    }
    let dims = check_dims(&spatial.iter().map(|&a| sizes[a]).collect::<Vec<_>>())?;
    let space = field("space").map(str::to_ascii_lowercase);
    let (to_lps, space_name) = match space.as_deref() {
        None => (DVec3::ONE, "no space given, taken as LPS"),
        Some("left-posterior-superior" | "lps" | "scanner-xyz") => (DVec3::ONE, "LPS"),
        Some("right-anterior-superior" | "ras") => (DVec3::new(-1.0, -1.0, 1.0), "RAS turned to LPS"),
        Some("left-anterior-superior" | "las") => (DVec3::new(1.0, -1.0, 1.0), "LAS turned to LPS"),
        Some(s) => return Err(ErrorKind::Unsupported(format!("space '{s}': Vena places LPS, RAS and LAS volumes"))),
    };
    let mut axes = [DVec3::X, DVec3::Y, DVec3::Z];
    let mut placement;
    if let Some(d) = &directions {
        for (k, &a) in spatial.iter().enumerate() {
            let v = d[a].clone().unwrap_or_default();
            if v.len() != 3 {
                return Err(header(format!("space direction {} has {} components, not 3", a + 1, v.len())));
            }
            axes[k] = DVec3::new(v[0], v[1], v[2]);
        }
        placement = format!("NRRD space directions, {space_name}");
    } else if let Some(s) = field("spacings") {
        let s: Vec<f64> = numbers_f(s)?;
        let mut unknown = Vec::new();
        for (k, &a) in spatial.iter().enumerate() {
            // NaN is NRRD's "not known": said in the placement. Anything else must be a size.
            let v = match s.get(a).copied() {
                None => f64::NAN,
                Some(v) if v.is_nan() => v,
                Some(v) if v.is_finite() && v > 0.0 => v,
                Some(v) => return Err(header(format!("spacing {v} along axis {}: not a positive size", a + 1))),
            };
            if v.is_nan() {
                unknown.push((a + 1).to_string());
            }
            axes[k] *= if v.is_nan() { 1.0 } else { v };
        }
        placement = format!("NRRD spacings (no directions), {space_name}");
        if !unknown.is_empty() {
            placement.push_str(&format!("; spacing not known along axis {}: taken as 1 mm", unknown.join(", ")));
        }
    } else {
        placement = "no spacing in the header: 1 mm voxels".to_owned();
    }
    // A 2-D image (one slice) in any plane: its third axis is the slice's normal, one pixel deep.
    if spatial.len() == 2 {
        let normal = axes[0].cross(axes[1]);
        if normal.length() > 0.0 {
            axes[2] = normal.normalize() * axes[0].length().min(axes[1].length());
        }
    }
    let origin = match field("space origin") {
        Some(o) => {
            let v = vectors(o)?.into_iter().next().flatten().unwrap_or_default();
            if v.len() != 3 {
                return Err(header(format!("space origin '{o}' is not three numbers")));
            }
            DVec3::new(v[0], v[1], v[2])
        }
        None => DVec3::ZERO,
    };
    let m = DMat4::from_cols(
        (axes[0] * to_lps).extend(0.0),
        (axes[1] * to_lps).extend(0.0),
        (axes[2] * to_lps).extend(0.0),
        DVec4::from(((origin * to_lps), 1.0)),
    );
    if !crate::spans_space(m) {
        return Err(header("the space directions do not span 3-D space"));
    }
    let big = field("endian").is_some_and(|e| e.eq_ignore_ascii_case("big"));
    let encoding = field("encoding").unwrap_or("raw").to_ascii_lowercase();
    let count = dims.iter().product::<usize>() as u64;
    let line_skip: u64 =
        field("line skip").map_or(Ok(0), |s| s.parse().map_err(|_| header(format!("line skip '{s}'"))))?;
    let byte_skip: i64 =
        field("byte skip").map_or(Ok(0), |s| s.parse().map_err(|_| header(format!("byte skip '{s}'"))))?;
    let mut warnings = Vec::new();
    let mut data: Box<dyn BufRead> = match field("data file").or(field("datafile")) {
        None => Box::new(reader),
        Some(name) if name.starts_with("LIST") || name.contains('%') => {
            return Err(ErrorKind::Unsupported("data split over several files: Vena reads one data file".into()));
        }
        Some(name) => Box::new(BufReader::new(crate::open_data_file(path, name, &mut warnings)?)),
    };
    if byte_skip < -1 {
        return Err(header(format!("byte skip {byte_skip}: only -1 (data at the end) or a count of bytes")));
    }
    for skipped_lines in 0..line_skip {
        let mut skipped = Vec::new();
        if data.read_until(b'\n', &mut skipped)? == 0 {
            return Err(header(format!(
                "line skip {line_skip} passes the end of the data after {skipped_lines} lines"
            )));
        }
    }
    let values = match encoding.as_str() {
        "raw" => {
            if byte_skip == -1 {
                return Err(ErrorKind::Unsupported("byte skip -1 (data at the end of the file) is not read".into()));
            }
            std::io::copy(&mut (&mut data).take(byte_skip.max(0) as u64), &mut std::io::sink())?;
            read_decoded(&mut data, count, dims[0], scalar, big)?
        }
        "gzip" | "gz" => {
            let mut gz = flate2::read::MultiGzDecoder::new(data);
            std::io::copy(&mut (&mut gz).take(byte_skip.max(0) as u64), &mut std::io::sink())?;
            let values = read_decoded(&mut gz, count, dims[0], scalar, big)?;
            crate::samples::finish_gzip(&mut gz)?;
            values
        }
        "ascii" | "text" | "txt" => crate::Samples::from(read_ascii(&mut data, count, scalar)?).in_rows(dims[0]),
        e => return Err(ErrorKind::Unsupported(format!("encoding '{e}': Vena reads raw, gzip and ascii NRRD data"))),
    };
    let segments = segments(&pairs);
    let says_labels = (!segments.is_empty()).then(|| format!("it names {} segment(s)", segments.len()));
    Ok(Volume { dims, values, ijk_to_lps: m, scalar, segments, says_labels, warnings, placement, format: Format::Nrrd })
}

/// Slicer's segments: `SegmentN_Name`, `SegmentN_Color` (r g b, 0–1), `SegmentN_LabelValue`.
fn segments(pairs: &[(String, String)]) -> Vec<Segment> {
    let get = |n: usize, what: &str| {
        let key = format!("Segment{n}_{what}");
        pairs.iter().find(|(k, _)| *k == key).map(|(_, v)| v.trim())
    };
    let mut out = Vec::new();
    for n in 0.. {
        let Some(name) = get(n, "Name") else { break };
        let value = get(n, "LabelValue").and_then(|v| v.parse().ok()).unwrap_or(n as u32 + 1);
        let colour = get(n, "Color").and_then(|c| {
            let v: Vec<f32> = c.split_whitespace().filter_map(|t| t.parse().ok()).collect();
            (v.len() == 3).then(|| [v[0], v[1], v[2]])
        });
        out.push(Segment { value, name: name.to_owned(), colour });
    }
    out
}

fn scalar_type(t: &str) -> Result<ScalarType, ErrorKind> {
    Ok(match t.trim() {
        "signed char" | "int8" | "int8_t" => ScalarType::I8,
        "uchar" | "unsigned char" | "uint8" | "uint8_t" => ScalarType::U8,
        "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => ScalarType::I16,
        "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => ScalarType::U16,
        "int" | "signed int" | "int32" | "int32_t" => ScalarType::I32,
        "uint" | "unsigned int" | "uint32" | "uint32_t" => ScalarType::U32,
        "longlong"
        | "long long"
        | "long long int"
        | "signed long long"
        | "signed long long int"
        | "int64"
        | "int64_t" => ScalarType::I64,
        "ulonglong" | "unsigned long long" | "unsigned long long int" | "uint64" | "uint64_t" => ScalarType::U64,
        "float" => ScalarType::F32,
        "double" => ScalarType::F64,
        t => return Err(ErrorKind::Unsupported(format!("type '{t}' (Vena reads integer, float and double samples)"))),
    })
}

fn numbers(s: &str) -> Result<Vec<i64>, ErrorKind> {
    s.split_whitespace().map(|t| t.parse().map_err(|_| header(format!("'{t}' is not a whole number")))).collect()
}

fn numbers_f(s: &str) -> Result<Vec<f64>, ErrorKind> {
    s.split_whitespace()
        .map(|t| {
            if t.eq_ignore_ascii_case("nan") {
                Ok(f64::NAN)
            } else {
                t.parse().map_err(|_| header(format!("'{t}' is not a number")))
            }
        })
        .collect()
}

/// `(a,b,c) none (d,e,f)`: vectors, or `None` for `none`.
fn vectors(s: &str) -> Result<Vec<Option<Vec<f64>>>, ErrorKind> {
    let mut out = Vec::new();
    let mut rest = s.trim();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("none") {
            out.push(None);
            rest = r.trim_start();
        } else if let Some(r) = rest.strip_prefix('(') {
            let (inside, after) =
                r.split_once(')').ok_or_else(|| header(format!("'{s}': a vector without its ')'")))?;
            let v = inside
                .split(',')
                .map(|t| {
                    t.trim().parse::<f64>().map_err(|_| header(format!("'{}' in '{s}' is not a number", t.trim())))
                })
                .collect::<Result<Vec<_>, _>>()?;
            out.push(Some(v));
            rest = after.trim_start();
        } else {
            return Err(header(format!("'{s}' is not a list of vectors '(x,y,z)'")));
        }
    }
    Ok(out)
}

/// The longest number the ASCII data may hold.
const MAX_TOKEN: usize = 64;

/// `count` numbers separated by any amount of white space, read as a stream (bounded by the
/// file, never by a guess of bytes per value).
fn read_ascii(data: &mut dyn BufRead, count: u64, scalar: ScalarType) -> Result<Vec<f32>, ErrorKind> {
    let mut values = Vec::with_capacity(count.min(1 << 26) as usize);
    let mut token: Vec<u8> = Vec::with_capacity(MAX_TOKEN);
    let push = |token: &mut Vec<u8>, values: &mut Vec<f32>| -> Result<(), ErrorKind> {
        if token.is_empty() {
            return Ok(());
        }
        let text = std::str::from_utf8(token).map_err(|_| header("ASCII data: a value is not text"))?;
        let v = text.parse::<f32>().map_err(|e| header(format!("ASCII data: '{text}': {e}")))?;
        values.push(v);
        token.clear();
        Ok(())
    };
    'read: loop {
        let buf = data.fill_buf()?;
        if buf.is_empty() {
            break;
        }
        let n = buf.len();
        for &b in buf {
            if b.is_ascii_whitespace() {
                push(&mut token, &mut values)?;
                if values.len() as u64 == count {
                    break 'read;
                }
            } else if token.len() == MAX_TOKEN {
                return Err(header(format!("ASCII data: a value of more than {MAX_TOKEN} characters")));
            } else {
                token.push(b);
            }
        }
        data.consume(n);
    }
    if (values.len() as u64) < count {
        push(&mut token, &mut values)?;
    }
    if (values.len() as u64) < count {
        return Err(ErrorKind::Truncated {
            got: values.len() as u64 * scalar.size() as u64,
            expected: count * scalar.size() as u64,
        });
    }
    values.truncate(count as usize);
    Ok(values)
}

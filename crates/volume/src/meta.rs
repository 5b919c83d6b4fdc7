//! MetaImage (`.mha` with its data attached, `.mhd` with an `ElementDataFile`), raw or zlib
//! (`CompressedData = True`), placed by `Offset` (or `Position`/`Origin`), `ElementSpacing` and
//! `TransformMatrix` (or `Rotation`/`Orientation`), whose first three numbers are the direction of
//! the first axis, as ITK writes them. MetaImage is ITK's: its coordinates are LPS already.

use std::io::{BufRead, BufReader, Read};

use glam::{DMat4, DVec3};

use crate::error::{ErrorKind, header};
use crate::samples::{ScalarType, read_decoded};
use crate::{Format, Input, Volume, check_dims};

const MAX_HEADER: u64 = 1 << 20;

pub(crate) fn read(input: &Input<'_>) -> Result<Volume, ErrorKind> {
    let path = input.path();
    let mut reader = input.open()?;
    let mut fields: Vec<(String, String)> = Vec::new();
    let mut line = String::new();
    let mut read = 0u64;
    loop {
        line.clear();
        let n = (&mut reader).take(MAX_HEADER - read).read_line(&mut line)?;
        read += n as u64;
        if n == 0 {
            break;
        }
        let text = line.trim();
        if text.is_empty() {
            continue;
        }
        let Some((k, v)) = text.split_once('=') else {
            return Err(header(format!("'{text}' is not 'Key = Value'")));
        };
        let (k, v) = (k.trim().to_owned(), v.trim().to_owned());
        let last = k.eq_ignore_ascii_case("ElementDataFile");
        fields.push((k, v));
        if last {
            break; // The data follows this line in an .mha.
        }
        if read >= MAX_HEADER {
            return Err(header("the header is over 1 MiB long"));
        }
    }
    let field = |k: &str| fields.iter().find(|(f, _)| f.eq_ignore_ascii_case(k)).map(|(_, v)| v.as_str());
    let need = |k: &str| field(k).ok_or_else(|| header(format!("no '{k}' field")));
    if fields.is_empty() {
        return Err(header("not a MetaImage file (no header)"));
    }
    if let Some(t) = field("ObjectType")
        && !t.eq_ignore_ascii_case("Image")
    {
        return Err(ErrorKind::Unsupported(format!("ObjectType {t}: Vena reads images")));
    }
    let ndims: usize = need("NDims")?.parse().map_err(|_| header("NDims is not a number"))?;
    let sizes: Vec<i64> = need("DimSize")?
        .split_whitespace()
        .map(|t| t.parse().map_err(|_| header(format!("DimSize '{t}' is not a whole number"))))
        .collect::<Result<_, _>>()?;
    if sizes.len() != ndims {
        return Err(header(format!("{} sizes for NDims {ndims}", sizes.len())));
    }
    let dims = check_dims(&sizes)?;
    if let Some(c) = field("ElementNumberOfChannels")
        && c.trim() != "1"
    {
        return Err(ErrorKind::Unsupported(format!("{c} channels per voxel: Vena reads one value per voxel")));
    }
    let scalar = scalar_type(need("ElementType")?)?;
    let floats = |k: &str, n: usize| -> Result<Option<Vec<f64>>, ErrorKind> {
        let Some(v) = field(k) else { return Ok(None) };
        let v: Vec<f64> = v
            .split_whitespace()
            .map(|t| t.parse().map_err(|_| header(format!("{k}: '{t}' is not a number"))))
            .collect::<Result<_, _>>()?;
        if v.len() < n {
            return Err(header(format!("{k} has {} numbers, not {n}", v.len())));
        }
        Ok(Some(v))
    };
    let spacing = floats("ElementSpacing", ndims)?.or(floats("ElementSize", ndims)?).unwrap_or(vec![1.0; ndims]);
    let offset = floats("Offset", ndims)?
        .or(floats("Position", ndims)?)
        .or(floats("Origin", ndims)?)
        .unwrap_or(vec![0.0; ndims]);
    let n2 = ndims * ndims;
    let matrix = floats("TransformMatrix", n2)?.or(floats("Rotation", n2)?).or(floats("Orientation", n2)?);
    let mut axes = [DVec3::X, DVec3::Y, DVec3::Z];
    if let Some(m) = &matrix {
        for a in 0..ndims {
            for c in 0..ndims {
                axes[a][c] = m[a * ndims + c];
            }
        }
    }
    let mut origin = DVec3::ZERO;
    for a in 0..ndims {
        axes[a] *= spacing[a];
        origin[a] = offset[a];
    }
    let m = DMat4::from_cols(axes[0].extend(0.0), axes[1].extend(0.0), axes[2].extend(0.0), origin.extend(1.0));
    if !crate::spans_space(m) {
        return Err(header("the spacing and transform matrix do not span 3-D space"));
    }
    let big = ["BinaryDataByteOrderMSB", "ElementByteOrderMSB"]
        .iter()
        .any(|k| field(k).is_some_and(|v| v.eq_ignore_ascii_case("true")));
    let compressed = field("CompressedData").is_some_and(|v| v.eq_ignore_ascii_case("true"));
    let bytes = dims.iter().product::<usize>() as u64 * scalar.size() as u64;
    let file = need("ElementDataFile")?;
    // HeaderSize: bytes to skip before the data (a raw file with a header of its own); -1 means
    // the data is the last bytes of the file, as ITK reads it.
    let header_size: i64 = match field("HeaderSize") {
        None => 0,
        Some(v) => v
            .trim()
            .parse()
            .ok()
            .filter(|&n: &i64| n >= -1)
            .ok_or_else(|| header(format!("HeaderSize '{v}' is not -1 or a byte count")))?,
    };
    if header_size == -1 && compressed {
        return Err(header("HeaderSize -1 (the data at the end of the file) with compressed data has no meaning"));
    }
    let mut warnings = Vec::new();
    let (mut data, available): (Box<dyn Read>, u64) = if file.eq_ignore_ascii_case("LOCAL") {
        let total = input.len()?;
        (Box::new(reader), total.saturating_sub(read))
    } else if file.eq_ignore_ascii_case("LIST") || file.contains('%') {
        return Err(ErrorKind::Unsupported("data split over several files: Vena reads one data file".into()));
    } else {
        let f = crate::open_data_file(path, file, &mut warnings)?;
        let len = f.metadata()?.len();
        (Box::new(BufReader::new(f)), len)
    };
    let skip = match header_size {
        -1 => available.checked_sub(bytes).ok_or(ErrorKind::Truncated { got: available, expected: bytes })?,
        n => n as u64,
    };
    if skip > available {
        return Err(header(format!("HeaderSize {skip} is more than the {available} bytes of the data file")));
    }
    let skipped = std::io::copy(&mut (&mut data).take(skip), &mut std::io::sink())?;
    if skipped < skip {
        return Err(ErrorKind::Truncated { got: skipped, expected: skip });
    }
    let count = dims.iter().product::<usize>() as u64;
    let values = if compressed {
        read_decoded(&mut flate2::read::ZlibDecoder::new(data), count, dims[0], scalar, big)?
    } else {
        read_decoded(&mut data, count, dims[0], scalar, big)?
    };
    let orientation =
        field("AnatomicalOrientation").map(|o| format!(", AnatomicalOrientation {o}")).unwrap_or_default();
    Ok(Volume {
        dims,
        values,
        ijk_to_lps: m,
        scalar,
        segments: Vec::new(),
        says_labels: None,
        warnings,
        placement: format!("MetaImage Offset, ElementSpacing and TransformMatrix (LPS{orientation})"),
        format: Format::MetaImage,
    })
}

fn scalar_type(t: &str) -> Result<ScalarType, ErrorKind> {
    Ok(match t.trim().to_ascii_uppercase().as_str() {
        "MET_CHAR" => ScalarType::I8,
        "MET_UCHAR" => ScalarType::U8,
        "MET_SHORT" => ScalarType::I16,
        "MET_USHORT" => ScalarType::U16,
        "MET_INT" | "MET_LONG" => ScalarType::I32,
        "MET_UINT" | "MET_ULONG" => ScalarType::U32,
        "MET_LONG_LONG" => ScalarType::I64,
        "MET_ULONG_LONG" => ScalarType::U64,
        "MET_FLOAT" => ScalarType::F32,
        "MET_DOUBLE" => ScalarType::F64,
        t => {
            return Err(ErrorKind::Unsupported(format!("ElementType {t}: Vena reads scalar integer and float voxels")));
        }
    })
}

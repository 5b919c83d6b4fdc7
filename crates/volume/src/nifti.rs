//! NIfTI-1 and NIfTI-2 (`.nii`, `.nii.gz`, one file; either byte order). The placement follows the
//! standard's precedence as nibabel does: the sform when its code is set, else the qform (quaternion,
//! pixdim and qfac), else the voxel sizes alone; NIfTI's RAS is turned into LPS.
//!
//! Written here rather than taken from the `nifti` crate, so that the header is checked against
//! the file's length before the data is allocated, and gzip is streamed.

use std::io::{BufRead, Read};

use glam::{DMat3, DMat4, DQuat, DVec3, DVec4};

use crate::error::{ErrorKind, header};
use crate::samples::{ScalarType, read_decoded};
use crate::{Format, Input, Volume, check_dims, ras_to_lps};

/// The fields of either header version that matter here.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    pub version: u8,
    pub big_endian: bool,
    pub dim: [i64; 8],
    pub datatype: i16,
    pub pixdim: [f64; 8],
    pub vox_offset: f64,
    pub scl_slope: f64,
    /// NIFTI_INTENT_LABEL (1002) says the values are labels.
    pub intent_code: i32,
    pub scl_inter: f64,
    pub qform_code: i32,
    pub sform_code: i32,
    pub quatern: [f64; 3],
    pub qoffset: [f64; 3],
    pub srow: [[f64; 4]; 3],
}

pub(crate) fn read(input: &Input<'_>) -> Result<Volume, ErrorKind> {
    let length = input.len()?;
    // Gzipped or not as its first bytes say, whatever its name (a plain .nii named .nii.gz and a
    // gzipped one named .nii are both met in practice).
    let mut raw = input.open()?;
    let gz = raw.fill_buf()?.starts_with(&[0x1f, 0x8b]);
    let mut reader: Box<dyn Read> = if gz { Box::new(flate2::read::MultiGzDecoder::new(raw)) } else { Box::new(raw) };
    let mut start = vec![0u8; 348];
    reader.read_exact(&mut start).map_err(|_| header("too short for a NIfTI header (348 bytes)"))?;
    let sizeof = |big: bool| {
        let b = [start[0], start[1], start[2], start[3]];
        if big { i32::from_be_bytes(b) } else { i32::from_le_bytes(b) }
    };
    if sizeof(false) == 540 || sizeof(true) == 540 {
        let mut rest = vec![0u8; 540 - 348];
        reader.read_exact(&mut rest).map_err(|_| header("too short for a NIfTI-2 header (540 bytes)"))?;
        start.extend_from_slice(&rest);
    }
    let h = parse_header(&start)?;
    let dims = check_dims(&h.dim[1..=(h.dim[0].clamp(1, 3) as usize)])?;
    let scalar = scalar_type(h.datatype)?;
    let header_len = start.len() as u64;
    if h.vox_offset < header_len as f64 || !h.vox_offset.is_finite() {
        return Err(header(format!("vox_offset {} is inside the header", h.vox_offset)));
    }
    let offset = h.vox_offset as u64;
    let bytes = dims.iter().product::<usize>() as u64 * scalar.size() as u64;
    if !gz && offset + bytes > length {
        return Err(ErrorKind::Truncated { got: length.saturating_sub(offset), expected: bytes });
    }
    // Extensions lie between the header and the data.
    std::io::copy(&mut (&mut reader).take(offset - header_len), &mut std::io::sink())?;
    let count = dims.iter().product::<usize>() as u64;
    let mut values = read_decoded(&mut reader, count, dims[0], scalar, h.big_endian)?;
    if gz {
        crate::samples::finish_gzip(&mut reader)?;
    }
    // A slope of 0 means no scaling (the standard); so does a NaN or infinite one, as nibabel
    // reads it, and a non-finite intercept counts as 0.
    let slope = Some(h.scl_slope).filter(|s| s.is_finite() && *s != 0.0);
    let inter = if h.scl_inter.is_finite() { h.scl_inter } else { 0.0 };
    if let Some(slope) = slope
        && (slope != 1.0 || inter != 0.0)
    {
        values = values.scaled(slope as f32, inter as f32);
    }
    let scaled = slope.is_some_and(|s| s.fract() != 0.0 || inter.fract() != 0.0);
    let (ras, placement) = placement(&h);
    Ok(Volume {
        dims,
        values,
        ijk_to_lps: ras_to_lps(ras),
        scalar: if scaled { ScalarType::F32 } else { scalar },
        segments: Vec::new(),
        warnings: Vec::new(),
        says_labels: (h.intent_code == NIFTI_INTENT_LABEL).then(|| "its NIfTI intent is NIFTI_INTENT_LABEL".to_owned()),
        placement: format!("NIfTI-{} {placement}, RAS turned to LPS", h.version),
        format: Format::Nifti,
    })
}

/// The intent code of a label map.
const NIFTI_INTENT_LABEL: i32 = 1002;

pub fn parse_header(b: &[u8]) -> Result<Header, ErrorKind> {
    let i32_at = |at: usize, big: bool| {
        let a = [b[at], b[at + 1], b[at + 2], b[at + 3]];
        if big { i32::from_be_bytes(a) } else { i32::from_le_bytes(a) }
    };
    let (version, big) = match (i32_at(0, false), i32_at(0, true)) {
        (348, _) => (1, false),
        (_, 348) => (1, true),
        (540, _) => (2, false),
        (_, 540) => (2, true),
        (n, _) => return Err(header(format!("not a NIfTI file (header size {n}, not 348 or 540)"))),
    };
    let i16_at = |at: usize| {
        let a = [b[at], b[at + 1]];
        if big { i16::from_be_bytes(a) } else { i16::from_le_bytes(a) }
    };
    let f32_at = |at: usize| f64::from(f32::from_bits(i32_at(at, big) as u32));
    let i64_at = |at: usize| {
        let a: [u8; 8] = b[at..at + 8].try_into().unwrap();
        if big { i64::from_be_bytes(a) } else { i64::from_le_bytes(a) }
    };
    let f64_at = |at: usize| f64::from_bits(i64_at(at) as u64);
    let h = if version == 1 {
        if &b[344..347] == b"ni1" {
            return Err(ErrorKind::Unsupported(
                "a NIfTI header with its data in a separate .img file: open a single-file .nii".into(),
            ));
        }
        if &b[344..347] != b"n+1" {
            return Err(header("not a NIfTI-1 file (no 'n+1' magic)"));
        }
        Header {
            version,
            big_endian: big,
            dim: std::array::from_fn(|k| i64::from(i16_at(40 + 2 * k))),
            datatype: i16_at(70),
            pixdim: std::array::from_fn(|k| f32_at(76 + 4 * k)),
            vox_offset: f32_at(108),
            scl_slope: f32_at(112),
            intent_code: i32::from(i16_at(68)),
            scl_inter: f32_at(116),
            qform_code: i32::from(i16_at(252)),
            sform_code: i32::from(i16_at(254)),
            quatern: [f32_at(256), f32_at(260), f32_at(264)],
            qoffset: [f32_at(268), f32_at(272), f32_at(276)],
            srow: std::array::from_fn(|r| std::array::from_fn(|c| f32_at(280 + 16 * r + 4 * c))),
        }
    } else {
        if &b[4..7] != b"n+2" {
            return Err(header("not a NIfTI-2 file (no 'n+2' magic)"));
        }
        Header {
            version,
            big_endian: big,
            dim: std::array::from_fn(|k| i64_at(16 + 8 * k)),
            datatype: i16_at(12),
            pixdim: std::array::from_fn(|k| f64_at(104 + 8 * k)),
            vox_offset: i64_at(168) as f64,
            scl_slope: f64_at(176),
            intent_code: i32_at(504, big),
            scl_inter: f64_at(184),
            qform_code: i32_at(344, big),
            sform_code: i32_at(348, big),
            quatern: [f64_at(352), f64_at(360), f64_at(368)],
            qoffset: [f64_at(376), f64_at(384), f64_at(392)],
            srow: std::array::from_fn(|r| std::array::from_fn(|c| f64_at(400 + 32 * r + 8 * c))),
        }
    };
    if !(1..=7).contains(&h.dim[0]) {
        return Err(header(format!("dim[0] is {}: it must be 1 to 7", h.dim[0])));
    }
    if h.dim[0] > 3 && h.dim[4..=(h.dim[0] as usize)].iter().any(|&d| d > 1) {
        return Err(ErrorKind::Unsupported(format!(
            "a {}-D image (dim {:?}): Vena opens 3-D volumes",
            h.dim[0],
            &h.dim[1..=(h.dim[0] as usize)]
        )));
    }
    Ok(h)
}

fn scalar_type(datatype: i16) -> Result<ScalarType, ErrorKind> {
    Ok(match datatype {
        2 => ScalarType::U8,
        4 => ScalarType::I16,
        8 => ScalarType::I32,
        16 => ScalarType::F32,
        64 => ScalarType::F64,
        256 => ScalarType::I8,
        512 => ScalarType::U16,
        768 => ScalarType::U32,
        1024 => ScalarType::I64,
        1280 => ScalarType::U64,
        d => {
            let what = match d {
                1 => "1-bit",
                32 | 1792 | 2048 => "complex",
                128 | 2304 => "RGB(A)",
                1536 => "128-bit float",
                _ => "unknown",
            };
            return Err(ErrorKind::Unsupported(format!(
                "NIfTI datatype {d} ({what}): Vena reads integer and float voxels"
            )));
        }
    })
}

/// The voxel → RAS matrix and which of the header's transforms gave it.
fn placement(h: &Header) -> (DMat4, &'static str) {
    if h.sform_code > 0 {
        let r = |k: usize| DVec4::new(h.srow[0][k], h.srow[1][k], h.srow[2][k], if k == 3 { 1.0 } else { 0.0 });
        return (DMat4::from_cols(r(0), r(1), r(2), r(3)), "sform");
    }
    let pix = |k: usize| if h.pixdim[k] > 0.0 { h.pixdim[k] } else { 1.0 };
    if h.qform_code > 0 {
        let [b, c, d] = h.quatern;
        let a = (1.0 - (b * b + c * c + d * d)).max(0.0).sqrt();
        let rotation = DMat3::from_quat(DQuat::from_xyzw(b, c, d, a).normalize());
        let qfac = if h.pixdim[0] < 0.0 { -1.0 } else { 1.0 };
        let scale = DMat3::from_diagonal(DVec3::new(pix(1), pix(2), qfac * pix(3)));
        let mut m = DMat4::from_mat3(rotation * scale);
        m.w_axis = DVec4::new(h.qoffset[0], h.qoffset[1], h.qoffset[2], 1.0);
        return (m, "qform");
    }
    (DMat4::from_scale(DVec3::new(pix(1), pix(2), pix(3))), "voxel sizes only (no qform or sform)")
}

//! Sample types and their decoding to f32, shared by the readers.

use std::io::Read;

use rayon::prelude::*;

use crate::error::ErrorKind;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl ScalarType {
    pub fn size(self) -> usize {
        match self {
            ScalarType::U8 | ScalarType::I8 => 1,
            ScalarType::U16 | ScalarType::I16 => 2,
            ScalarType::U32 | ScalarType::I32 | ScalarType::F32 => 4,
            ScalarType::U64 | ScalarType::I64 | ScalarType::F64 => 8,
        }
    }

    pub fn is_integer(self) -> bool {
        !matches!(self, ScalarType::F32 | ScalarType::F64)
    }

    pub fn name(self) -> &'static str {
        match self {
            ScalarType::U8 => "unsigned 8-bit",
            ScalarType::I8 => "signed 8-bit",
            ScalarType::U16 => "unsigned 16-bit",
            ScalarType::I16 => "signed 16-bit",
            ScalarType::U32 => "unsigned 32-bit",
            ScalarType::I32 => "signed 32-bit",
            ScalarType::U64 => "unsigned 64-bit",
            ScalarType::I64 => "signed 64-bit",
            ScalarType::F32 => "32-bit float",
            ScalarType::F64 => "64-bit float",
        }
    }
}

/// Decodes `count` samples of `ty` from `bytes` (exactly `count * size` long).
pub fn decode(bytes: &[u8], ty: ScalarType, big_endian: bool) -> Vec<f32> {
    let size = ty.size();
    macro_rules! each {
        ($t:ty) => {
            bytes
                .par_chunks_exact(size)
                .with_min_len(1 << 16)
                .map(|c| {
                    let a = c.try_into().unwrap();
                    (if big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f32
                })
                .collect()
        };
    }
    match ty {
        ScalarType::U8 => bytes.par_iter().with_min_len(1 << 16).map(|&b| f32::from(b)).collect(),
        ScalarType::I8 => bytes.par_iter().with_min_len(1 << 16).map(|&b| f32::from(b as i8)).collect(),
        ScalarType::U16 => each!(u16),
        ScalarType::I16 => each!(i16),
        ScalarType::U32 => each!(u32),
        ScalarType::I32 => each!(i32),
        ScalarType::U64 => each!(u64),
        ScalarType::I64 => each!(i64),
        ScalarType::F32 => each!(f32),
        ScalarType::F64 => each!(f64),
    }
}

/// Reads exactly `expected` bytes, growing the buffer only as data arrives (a header that claims
/// more than the file holds costs no large allocation).
pub fn read_exact_len(reader: &mut impl Read, expected: u64) -> Result<Vec<u8>, ErrorKind> {
    let mut out = Vec::with_capacity(expected.min(1 << 26) as usize);
    reader.take(expected).read_to_end(&mut out)?;
    if (out.len() as u64) < expected {
        return Err(ErrorKind::Truncated { got: out.len() as u64, expected });
    }
    Ok(out)
}

/// Reads a gzip stream on to its end after the data (at most 64 KiB more), so that its checksum
/// is checked: a damaged file is an error, not a volume of wrong values.
pub fn finish_gzip(gz: &mut impl Read) -> Result<(), ErrorKind> {
    let mut rest = [0u8; 1 << 14];
    let mut read = 0;
    while read < 1 << 16 {
        match gz.read(&mut rest) {
            Ok(0) => break,
            Ok(n) => read += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => {
                return Err(ErrorKind::Io(std::io::Error::new(e.kind(), format!("the gzip data is damaged: {e}"))));
            }
        }
    }
    Ok(())
}

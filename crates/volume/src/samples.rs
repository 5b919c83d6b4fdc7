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

/// Reads `count` samples of `ty` and decodes them as they come, 16 MiB of bytes at a time: the
/// file's bytes are never all held beside their values (a float64 volume took 12 bytes a voxel
/// at its peak, now 4). The values grow only as data arrives, so a header that claims more than
/// the file holds costs no large allocation.
pub fn read_decoded(
    reader: &mut impl Read,
    count: u64,
    ty: ScalarType,
    big_endian: bool,
) -> Result<Vec<f32>, ErrorKind> {
    let size = ty.size() as u64;
    let expected = count.saturating_mul(size);
    const BLOCK: u64 = 16 << 20;
    let block = BLOCK - BLOCK % size;
    let mut values: Vec<f32> = Vec::with_capacity(count.min(1 << 24) as usize);
    let mut got = 0u64;
    let mut buf = Vec::with_capacity(block.min(expected) as usize);
    while got < expected {
        buf.clear();
        let want = block.min(expected - got);
        reader.take(want).read_to_end(&mut buf)?;
        if buf.is_empty() {
            break;
        }
        let whole = buf.len() - buf.len() % size as usize;
        values.extend(decode(&buf[..whole], ty, big_endian));
        got += buf.len() as u64;
        if (buf.len() as u64) < want {
            break;
        }
    }
    if got < expected {
        return Err(ErrorKind::Truncated { got, expected });
    }
    Ok(values)
}

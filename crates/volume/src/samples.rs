//! Sample types, their decoding, and [`Samples`], the voxel values kept in the file's own type
//! where that is smaller than float32; shared by the readers.

use std::io::Read;
use std::ops::Range;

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

/// A volume's values. 8- and 16-bit samples stay as they are (1 or 2 bytes a voxel: a 1024³
/// uint8 volume takes 1 GB, not the 4 GB of float32); wider ones become float32, as before. A
/// file's linear scaling (NIfTI's scl_slope and scl_inter) is kept beside the samples and applied
/// as each value is read, so scaling does not widen them either.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    data: Data,
    slope: f32,
    inter: f32,
}

#[derive(Debug, Clone, PartialEq)]
enum Data {
    U8(Vec<u8>),
    I8(Vec<i8>),
    U16(Vec<u16>),
    I16(Vec<i16>),
    F32(Vec<f32>),
}

/// Runs `$body` with `$v` bound to the samples' vector, whatever its type (the body is compiled
/// once per type, so loops over values stay tight).
macro_rules! each_data {
    ($data:expr, $v:ident => $body:expr) => {
        match $data {
            Data::U8($v) => $body,
            Data::I8($v) => $body,
            Data::U16($v) => $body,
            Data::I16($v) => $body,
            Data::F32($v) => $body,
        }
    };
}

impl From<Vec<f32>> for Samples {
    fn from(values: Vec<f32>) -> Samples {
        Samples { data: Data::F32(values), slope: 1.0, inter: 0.0 }
    }
}

macro_rules! from_vec {
    ($($t:ty => $variant:ident),*) => {$(
        impl From<Vec<$t>> for Samples {
            fn from(values: Vec<$t>) -> Samples {
                Samples { data: Data::$variant(values), slope: 1.0, inter: 0.0 }
            }
        }
    )*};
}
from_vec!(u8 => U8, i8 => I8, u16 => U16, i16 => I16);

impl Samples {
    pub fn len(&self) -> usize {
        each_data!(&self.data, v => v.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bytes each voxel's value takes in memory.
    pub fn bytes_per_voxel(&self) -> usize {
        match self.data {
            Data::U8(_) | Data::I8(_) => 1,
            Data::U16(_) | Data::I16(_) => 2,
            Data::F32(_) => 4,
        }
    }

    /// The value of voxel `i` (after the file's scaling).
    pub fn get(&self, i: usize) -> f32 {
        let (a, b) = (self.slope, self.inter);
        each_data!(&self.data, v => v[i] as f32 * a + b)
    }

    /// Every value, as float32 (for tests and small volumes).
    pub fn to_vec(&self) -> Vec<f32> {
        self.par_map(|v| v)
    }

    /// `f` of every value, in order.
    pub fn par_map<T: Send>(&self, f: impl Fn(f32) -> T + Sync + Send) -> Vec<T> {
        let (a, b) = (self.slope, self.inter);
        each_data!(&self.data, v => v.par_iter().with_min_len(1 << 16).map(|&x| f(x as f32 * a + b)).collect())
    }

    /// Some value for which `f` holds, if one does.
    pub fn find_any(&self, f: impl Fn(f32) -> bool + Sync + Send) -> Option<f32> {
        let (a, b) = (self.slope, self.inter);
        each_data!(&self.data, v => v.par_iter().with_min_len(1 << 16).map(|&x| x as f32 * a + b).find_any(|&x| f(x)))
    }

    /// The values of `range`: borrowed where they are float32 already, else decoded into `buf`.
    pub fn slice_into<'a>(&'a self, range: Range<usize>, buf: &'a mut Vec<f32>) -> &'a [f32] {
        if let (Data::F32(v), 1.0, 0.0) = (&self.data, self.slope, self.inter) {
            return &v[range];
        }
        let (a, b) = (self.slope, self.inter);
        buf.clear();
        each_data!(&self.data, v => buf.extend(v[range].iter().map(|&x| x as f32 * a + b)));
        buf
    }

    /// `f` of each run of `chunk` values (the last may be shorter) and where it starts, in
    /// parallel: the values decoded a chunk at a time, never all at once.
    pub fn par_chunks<A: Send>(
        &self,
        chunk: usize,
        f: impl Fn(usize, &[f32]) -> A + Sync + Send,
    ) -> impl IndexedParallelIterator<Item = A> {
        let n = self.len();
        (0..n.div_ceil(chunk)).into_par_iter().map(move |c| {
            let mut buf = Vec::new();
            f(c * chunk, self.slice_into(c * chunk..((c + 1) * chunk).min(n), &mut buf))
        })
    }

    /// The same samples read as `value · slope + inter`; whole-number scaling of whole numbers
    /// (the common intercept of -1024 on a CT) keeps them whole.
    pub(crate) fn scaled(self, slope: f32, inter: f32) -> Samples {
        Samples { slope: self.slope * slope, inter: self.inter * slope + inter, ..self }
    }

    fn extend(&mut self, bytes: &[u8], ty: ScalarType, big_endian: bool) {
        let size = ty.size();
        macro_rules! native {
            ($v:expr, $t:ty) => {
                $v.extend(bytes.chunks_exact(size).map(|c| {
                    let a = c.try_into().unwrap();
                    if big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }
                }))
            };
        }
        match &mut self.data {
            Data::U8(v) => v.extend_from_slice(bytes),
            Data::I8(v) => v.extend(bytes.iter().map(|&b| b as i8)),
            Data::U16(v) => native!(v, u16),
            Data::I16(v) => native!(v, i16),
            Data::F32(v) => decode_into(bytes, ty, big_endian, v),
        }
    }

    /// Makes room for `more` values, growing by doubling (a header may claim more data than the
    /// file holds) but never past `total`, so a whole volume's values take no more than it.
    fn reserve(&mut self, more: usize, total: usize) {
        each_data!(&mut self.data, v => {
            if v.capacity() - v.len() < more {
                let want = (2 * v.capacity()).max(v.len() + more).min(total.max(v.len() + more));
                v.reserve_exact(want - v.len());
            }
        })
    }

    fn with_capacity(ty: ScalarType, n: usize) -> Samples {
        let data = match ty {
            ScalarType::U8 => Data::U8(Vec::with_capacity(n)),
            ScalarType::I8 => Data::I8(Vec::with_capacity(n)),
            ScalarType::U16 => Data::U16(Vec::with_capacity(n)),
            ScalarType::I16 => Data::I16(Vec::with_capacity(n)),
            _ => Data::F32(Vec::with_capacity(n)),
        };
        Samples { data, slope: 1.0, inter: 0.0 }
    }
}

/// Decodes the samples of `ty` in `bytes` (a whole number of them) onto the end of `out`, in
/// place (no block of values is made beside it).
fn decode_into(bytes: &[u8], ty: ScalarType, big_endian: bool, out: &mut Vec<f32>) {
    let size = ty.size();
    macro_rules! each {
        ($t:ty) => {
            out.par_extend(bytes.par_chunks_exact(size).with_min_len(1 << 16).map(|c| {
                let a = c.try_into().unwrap();
                (if big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f32
            }))
        };
    }
    match ty {
        ScalarType::U8 => out.par_extend(bytes.par_iter().with_min_len(1 << 16).map(|&b| f32::from(b))),
        ScalarType::I8 => out.par_extend(bytes.par_iter().with_min_len(1 << 16).map(|&b| f32::from(b as i8))),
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
/// at its peak, now 4; a uint8 one 1). The values grow only as data arrives, so a header that
/// claims more than the file holds costs no large allocation.
pub fn read_decoded(
    reader: &mut impl Read,
    count: u64,
    ty: ScalarType,
    big_endian: bool,
) -> Result<Samples, ErrorKind> {
    let size = ty.size() as u64;
    let expected = count.saturating_mul(size);
    const BLOCK: u64 = 16 << 20;
    let block = BLOCK - BLOCK % size;
    let mut values = Samples::with_capacity(ty, count.min(1 << 24) as usize);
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
        values.reserve(whole / size as usize, count as usize);
        values.extend(&buf[..whole], ty, big_endian);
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

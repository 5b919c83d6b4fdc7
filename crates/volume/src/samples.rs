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
/// row of voxels (along i) that holds one value throughout, as most of a label map's rows do, is
/// kept as that value alone, so a vessel in a large, mostly empty volume costs its own rows. A
/// file's linear scaling (NIfTI's scl_slope and scl_inter) is kept beside the samples and applied
/// as each value is read, so scaling does not widen them either.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    /// The rows that are not of one value, one after another.
    data: Data,
    /// Samples a row.
    nx: usize,
    rows: Vec<Row>,
    len: usize,
    slope: f32,
    inter: f32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Row {
    /// The k-th row of `data`.
    Packed(u32),
    /// Every sample of the row is this (the sample, before scaling).
    Same(f32),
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

macro_rules! from_vec {
    ($($t:ty => $variant:ident),*) => {$(
        /// The values as one row.
        impl From<Vec<$t>> for Samples {
            fn from(values: Vec<$t>) -> Samples {
                let len = values.len();
                let rows = if len == 0 { Vec::new() } else { vec![Row::Packed(0)] };
                Samples { data: Data::$variant(values), nx: len.max(1), rows, len, slope: 1.0, inter: 0.0 }
            }
        }
    )*};
}
from_vec!(u8 => U8, i8 => I8, u16 => U16, i16 => I16, f32 => F32);

impl Samples {
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The bytes each value of a row that is not of one value takes in memory.
    pub fn bytes_per_voxel(&self) -> usize {
        match self.data {
            Data::U8(_) | Data::I8(_) => 1,
            Data::U16(_) | Data::I16(_) => 2,
            Data::F32(_) => 4,
        }
    }

    /// The bytes the values take in memory, rows of one value and their list included.
    pub fn bytes(&self) -> usize {
        each_data!(&self.data, v => v.len()) * self.bytes_per_voxel() + self.rows.len() * size_of::<Row>()
    }

    /// The value of voxel `i` (after the file's scaling).
    pub fn get(&self, i: usize) -> f32 {
        let (a, b) = (self.slope, self.inter);
        match self.rows[i / self.nx] {
            Row::Same(v) => v * a + b,
            Row::Packed(k) => {
                let at = k as usize * self.nx + i % self.nx;
                each_data!(&self.data, v => v[at] as f32 * a + b)
            }
        }
    }

    /// Every value, as float32 (for tests and small volumes).
    pub fn to_vec(&self) -> Vec<f32> {
        self.par_chunks(self.nx.max(1 << 16), |_, values| values.to_vec()).flatten_iter().collect()
    }

    /// Some value for which `f` holds, if one does.
    pub fn find_any(&self, f: impl Fn(f32) -> bool + Sync + Send) -> Option<f32> {
        let (a, b) = (self.slope, self.inter);
        self.rows.par_iter().with_min_len(64).find_map_any(|row| match *row {
            Row::Same(v) => Some(v * a + b).filter(|&v| f(v)),
            Row::Packed(k) => {
                let at = k as usize * self.nx;
                each_data!(&self.data, v => v[at..at + self.nx].iter().map(|&x| x as f32 * a + b).find(|&x| f(x)))
            }
        })
    }

    /// The values of `range`: borrowed where they are float32 already and in one row, else
    /// decoded into `buf`.
    pub fn slice_into<'a>(&'a self, range: Range<usize>, buf: &'a mut Vec<f32>) -> &'a [f32] {
        let nx = self.nx;
        let (a, b) = (self.slope, self.inter);
        let row = range.start / nx;
        if let (Data::F32(v), 1.0, 0.0, Some(Row::Packed(k))) = (&self.data, a, b, self.rows.get(row))
            && (range.end - 1) / nx == row
        {
            let at = *k as usize * nx;
            return &v[at + range.start % nx..at + (range.end - 1) % nx + 1];
        }
        buf.clear();
        let mut i = range.start;
        while i < range.end {
            let (r, from) = (i / nx, i % nx);
            let to = (range.end - r * nx).min(nx);
            match self.rows[r] {
                Row::Same(v) => buf.extend(std::iter::repeat_n(v * a + b, to - from)),
                Row::Packed(k) => {
                    let at = k as usize * nx;
                    each_data!(&self.data, v => buf.extend(v[at + from..at + to].iter().map(|&x| x as f32 * a + b)))
                }
            }
            i = r * nx + to;
        }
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

    /// The same values seen as rows of `nx` (values made whole, from a list: no row is elided).
    pub(crate) fn in_rows(self, nx: usize) -> Samples {
        let nx = nx.max(1);
        let rows = (0..self.len.div_ceil(nx)).map(|k| Row::Packed(k as u32)).collect();
        Samples { nx, rows, ..self }
    }

    /// The same samples read as `value · slope + inter`; whole-number scaling of whole numbers
    /// (the common intercept of -1024 on a CT) keeps them whole.
    pub(crate) fn scaled(self, slope: f32, inter: f32) -> Samples {
        Samples { slope: self.slope * slope, inter: self.inter * slope + inter, ..self }
    }

    /// Appends whole rows of samples of `ty` (`bytes` holds a whole number of rows), each kept
    /// as one value if it holds one; `total` is the most samples there will be. Each run of rows
    /// that vary is decoded at once (in parallel, for float32).
    fn push_rows(&mut self, bytes: &[u8], ty: ScalarType, big_endian: bool, total: usize) {
        let row = self.nx * ty.size();
        let mut run = 0..0;
        for (r, samples) in bytes.chunks(row).enumerate() {
            let size = ty.size();
            self.len += samples.len() / size;
            // One value throughout: the row equals itself moved on by one sample (one memcmp).
            if samples[size..] == samples[..samples.len() - size] {
                self.push_packed(&bytes[run.start * row..run.end * row], ty, big_endian, total);
                run = r + 1..r + 1;
                self.rows.push(Row::Same(decode_one(&samples[..size], ty, big_endian)));
            } else {
                let k = each_data!(&self.data, v => v.len()) / self.nx + (run.end - run.start);
                self.rows.push(Row::Packed(k as u32));
                run.end = r + 1;
            }
        }
        self.push_packed(&bytes[run.start * row..run.end * row], ty, big_endian, total);
    }

    /// Appends whole rows that vary to the packed data.
    fn push_packed(&mut self, bytes: &[u8], ty: ScalarType, big_endian: bool, total: usize) {
        if bytes.is_empty() {
            return;
        }
        self.reserve(bytes.len() / ty.size(), total);
        match &mut self.data {
            Data::U8(v) => v.extend_from_slice(bytes),
            Data::I8(v) => extend_raw(v, bytes, big_endian),
            Data::U16(v) => extend_raw(v, bytes, big_endian),
            Data::I16(v) => extend_raw(v, bytes, big_endian),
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

    /// No samples yet, in rows of `nx`.
    fn empty(ty: ScalarType, nx: usize) -> Samples {
        let data = match ty {
            ScalarType::U8 => Data::U8(Vec::new()),
            ScalarType::I8 => Data::I8(Vec::new()),
            ScalarType::U16 => Data::U16(Vec::new()),
            ScalarType::I16 => Data::I16(Vec::new()),
            _ => Data::F32(Vec::new()),
        };
        Samples { data, nx: nx.max(1), rows: Vec::new(), len: 0, slope: 1.0, inter: 0.0 }
    }
}

/// A sample type as files store it, read from its bytes in either byte order.
trait Raw: Copy + Send + Sync {
    const SIZE: usize;
    fn read(bytes: &[u8], big_endian: bool) -> Self;
    fn value(self) -> f32;
}

macro_rules! raw {
    ($($t:ty),*) => {$(
        impl Raw for $t {
            const SIZE: usize = size_of::<$t>();
            fn read(bytes: &[u8], big_endian: bool) -> $t {
                let a = bytes.try_into().unwrap();
                if big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }
            }
            fn value(self) -> f32 {
                self as f32
            }
        }
    )*};
}
raw!(u8, i8, u16, i16, u32, i32, u64, i64, f32, f64);

/// Runs `$body` with `$t` the Rust type of the sample type `$ty`.
macro_rules! with_type {
    ($ty:expr, $t:ident => $body:expr) => {
        match $ty {
            ScalarType::U8 => {
                type $t = u8;
                $body
            }
            ScalarType::I8 => {
                type $t = i8;
                $body
            }
            ScalarType::U16 => {
                type $t = u16;
                $body
            }
            ScalarType::I16 => {
                type $t = i16;
                $body
            }
            ScalarType::U32 => {
                type $t = u32;
                $body
            }
            ScalarType::I32 => {
                type $t = i32;
                $body
            }
            ScalarType::U64 => {
                type $t = u64;
                $body
            }
            ScalarType::I64 => {
                type $t = i64;
                $body
            }
            ScalarType::F32 => {
                type $t = f32;
                $body
            }
            ScalarType::F64 => {
                type $t = f64;
                $body
            }
        }
    };
}

/// Decodes the samples of `ty` in `bytes` (a whole number of them) onto the end of `out`, in
/// place (no block of values is made beside it), in parallel.
fn decode_into(bytes: &[u8], ty: ScalarType, big_endian: bool, out: &mut Vec<f32>) {
    with_type!(ty, T => out.par_extend(
        bytes.par_chunks_exact(T::SIZE).with_min_len(1 << 16).map(|c| T::read(c, big_endian).value())
    ))
}

/// The value of one sample of `ty`.
fn decode_one(bytes: &[u8], ty: ScalarType, big_endian: bool) -> f32 {
    with_type!(ty, T => T::read(bytes, big_endian).value())
}

/// Appends the samples in `bytes` to `out` as they are.
fn extend_raw<T: Raw>(out: &mut Vec<T>, bytes: &[u8], big_endian: bool) {
    out.extend(bytes.chunks_exact(T::SIZE).map(|c| T::read(c, big_endian)));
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

/// Reads `count` samples of `ty` in rows of `nx` and decodes them as they come, 16 MiB of bytes
/// (whole rows) at a time: the file's bytes are never all held beside their values (a float64
/// volume took 12 bytes a voxel at its peak, now 4 at most; a uint8 one 1). The values grow only
/// as data arrives, so a header that claims more than the file holds costs no large allocation.
pub fn read_decoded(
    reader: &mut impl Read,
    count: u64,
    nx: usize,
    ty: ScalarType,
    big_endian: bool,
) -> Result<Samples, ErrorKind> {
    let size = ty.size() as u64;
    let expected = count.saturating_mul(size);
    let row = nx.max(1) as u64 * size;
    const BLOCK: u64 = 16 << 20;
    let block = (BLOCK / row).max(1) * row;
    let mut values = Samples::empty(ty, nx);
    let mut got = 0u64;
    let mut buf = Vec::with_capacity(block.min(expected) as usize);
    while got < expected {
        buf.clear();
        let want = block.min(expected - got);
        reader.take(want).read_to_end(&mut buf)?;
        if buf.is_empty() {
            break;
        }
        got += buf.len() as u64;
        if (buf.len() as u64) < want {
            break;
        }
        values.push_rows(&buf, ty, big_endian, count as usize);
    }
    if got < expected {
        return Err(ErrorKind::Truncated { got, expected });
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_of_one_value_read_as_the_others() {
        let bytes = [1u8, 1, 1, 1, 2, 3, 0, 0, 0];
        let s = read_decoded(&mut &bytes[..], 9, 3, ScalarType::U8, false).unwrap();
        assert_eq!(s.rows, vec![Row::Same(1.0), Row::Packed(0), Row::Same(0.0)]);
        assert_eq!(s.to_vec(), vec![1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
        let mut buf = Vec::new();
        assert_eq!(s.slice_into(2..7, &mut buf), &[1.0, 1.0, 2.0, 3.0, 0.0]);
        assert_eq!((s.get(4), s.get(8)), (2.0, 0.0));
        assert_eq!(s.find_any(|v| v > 2.5), Some(3.0));
        assert_eq!(s.bytes(), 3 + 3 * size_of::<Row>());
        let scaled = s.scaled(2.0, 1.0);
        assert_eq!(scaled.to_vec(), vec![3.0, 3.0, 3.0, 3.0, 5.0, 7.0, 1.0, 1.0, 1.0]);
        assert_eq!(scaled.find_any(|v| v == 1.0), Some(1.0));
        // Runs of rows that vary are decoded together, between rows of one value.
        let values: [i16; 15] = [1, 1, 1, 2, 3, 4, 5, 6, 7, 0, 0, 0, 8, 9, 8];
        let bytes = values.map(i16::to_be_bytes).concat();
        let s = read_decoded(&mut &bytes[..], 15, 3, ScalarType::I16, true).unwrap();
        assert_eq!(s.rows, vec![Row::Same(1.0), Row::Packed(0), Row::Packed(1), Row::Same(0.0), Row::Packed(2)]);
        assert_eq!(s.to_vec(), values.map(f32::from).to_vec());
        // Float32 in one row is borrowed; across rows it is copied.
        let f = Samples::from(vec![0.5f32, 1.5, 2.5, 3.5]).in_rows(2);
        assert_eq!(f.slice_into(2..4, &mut buf), &[2.5, 3.5]);
        assert_eq!(f.slice_into(1..3, &mut buf), &[1.5, 2.5]);
    }
}

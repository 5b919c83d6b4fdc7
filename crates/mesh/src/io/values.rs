//! Typed numbers as PLY and VTK store them, in text or binary, and a whitespace tokenizer.

use crate::error::{ErrorKind, ParseError, ParseResult};

/// A stored number type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Endian {
    Little,
    Big,
}

/// A `$t` of `$n` bytes from the front of `$b`, in byte order `$e`.
macro_rules! get {
    ($b:expr, $e:expr, $t:ty, $n:expr) => {{
        let mut a = [0u8; $n];
        a.copy_from_slice(&$b[..$n]);
        match $e {
            Endian::Little => <$t>::from_le_bytes(a),
            Endian::Big => <$t>::from_be_bytes(a),
        }
    }};
}

impl Scalar {
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    pub fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// PLY type names, old and new style.
    pub fn from_ply(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// VTK type names (legacy keywords and XML `type` attributes, case-insensitive).
    pub fn from_vtk(name: &[u8]) -> Option<Scalar> {
        let lower = name.to_ascii_lowercase();
        Some(match lower.as_slice() {
            b"bit" | b"char" | b"int8" | b"signed_char" => Scalar::I8,
            b"unsigned_char" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"unsigned_short" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"unsigned_int" | b"uint32" => Scalar::U32,
            b"long" | b"vtktypeint64" | b"vtkidtype" | b"int64" | b"idtype" => Scalar::I64,
            b"unsigned_long" | b"vtktypeuint64" | b"uint64" => Scalar::U64,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Reads one value from the front of `b` (which must hold at least `size()` bytes) as `f64`.
    #[inline]
    pub fn read_f64(self, b: &[u8], e: Endian) -> f64 {
        match self {
            Scalar::I8 => f64::from(b[0] as i8),
            Scalar::U8 => f64::from(b[0]),
            Scalar::I16 => f64::from(get!(b, e, i16, 2)),
            Scalar::U16 => f64::from(get!(b, e, u16, 2)),
            Scalar::I32 => f64::from(get!(b, e, i32, 4)),
            Scalar::U32 => f64::from(get!(b, e, u32, 4)),
            Scalar::I64 => get!(b, e, i64, 8) as f64,
            Scalar::U64 => get!(b, e, u64, 8) as f64,
            Scalar::F32 => f64::from(get!(b, e, f32, 4)),
            Scalar::F64 => get!(b, e, f64, 8),
        }
    }

    /// Reads one value as an integer; floats must be whole numbers.
    #[inline]
    pub fn read_i64(self, b: &[u8], e: Endian) -> Option<i64> {
        Some(match self {
            Scalar::I8 => i64::from(b[0] as i8),
            Scalar::U8 => i64::from(b[0]),
            Scalar::I16 => i64::from(get!(b, e, i16, 2)),
            Scalar::U16 => i64::from(get!(b, e, u16, 2)),
            Scalar::I32 => i64::from(get!(b, e, i32, 4)),
            Scalar::U32 => i64::from(get!(b, e, u32, 4)),
            Scalar::I64 => get!(b, e, i64, 8),
            Scalar::U64 => i64::try_from(get!(b, e, u64, 8)).ok()?,
            Scalar::F32 | Scalar::F64 => whole(self.read_f64(b, e))?,
        })
    }
}

/// `x` as an integer if it is one.
pub(crate) fn whole(x: f64) -> Option<i64> {
    (x.fract() == 0.0 && x.abs() < 9.0e18).then_some(x as i64)
}

/// Whitespace-separated tokens over text (or the text parts of a mixed text/binary file).
pub(crate) struct Tokens<'a> {
    pub data: &'a [u8],
    pub pos: usize,
}

impl<'a> Tokens<'a> {
    pub fn new(data: &'a [u8], pos: usize) -> Self {
        Tokens { data, pos }
    }

    /// Moves past white space; returns the new position.
    pub fn skip_space(&mut self) -> usize {
        while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        self.pos
    }

    /// The next token and its offset, or `None` at the end.
    pub fn next_token(&mut self) -> Option<(&'a [u8], usize)> {
        let d = self.data;
        while self.pos < d.len() && d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if self.pos >= d.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < d.len() && !d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some((&d[start..self.pos], start))
    }

    /// The next token, or an error naming what was expected.
    pub fn expect(&mut self, what: &str) -> ParseResult<(&'a [u8], usize)> {
        let at = self.pos;
        self.next_token().ok_or_else(|| ParseError::at(at, ErrorKind::Truncated(format!("expected {what}"))))
    }

    pub fn f64(&mut self, what: &str) -> ParseResult<f64> {
        let (t, at) = self.expect(what)?;
        fast_float2::parse::<f64, _>(t).map_err(|_| bad(t, at))
    }

    pub fn i64(&mut self, what: &str) -> ParseResult<i64> {
        let (t, at) = self.expect(what)?;
        parse_i64(t).ok_or_else(|| bad(t, at))
    }

    /// Skips the rest of the current line including its `\n`.
    pub fn skip_line(&mut self) {
        match memchr::memchr(b'\n', &self.data[self.pos.min(self.data.len())..]) {
            Some(p) => self.pos += p + 1,
            None => self.pos = self.data.len(),
        }
    }

    /// The rest of the current line, trimmed, consuming its `\n`.
    pub fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos.min(self.data.len());
        self.skip_line();
        let end = self.pos.min(self.data.len());
        self.data[start..end].trim_ascii()
    }
}

pub(crate) fn parse_i64(t: &[u8]) -> Option<i64> {
    let (neg, digits) = match t {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, t),
    };
    if digits.is_empty() || digits.len() > 18 || !digits.iter().all(u8::is_ascii_digit) {
        // Whole numbers written as floats ("3.0", "1e3") are accepted too.
        return fast_float2::parse::<f64, _>(t).ok().and_then(whole);
    }
    let v = digits.iter().fold(0i64, |v, d| v * 10 + i64::from(d - b'0'));
    Some(if neg { -v } else { v })
}

pub(crate) fn bad(t: &[u8], at: usize) -> ParseError {
    let token = String::from_utf8_lossy(&t[..t.len().min(40)]).into_owned();
    ParseError::at(at, ErrorKind::BadNumber { token })
}

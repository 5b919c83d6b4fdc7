//! Getting a file's bytes: memory-mapped when large, decoded from UTF-16 when it has a byte-order mark,
//! split into line-aligned chunks for parallel parsing.

use std::borrow::Cow;
use std::fs::File;
use std::ops::{Deref, Range};
use std::path::Path;

use crate::error::ErrorKind;
use crate::warning::Location;

/// Files below this size are read into memory: mapping costs more than it saves there.
const MAP_THRESHOLD: u64 = 1 << 20;

/// A file's contents, mapped or owned.
pub(crate) enum Source {
    Mapped(memmap2::Mmap),
    Owned(Vec<u8>),
}

impl Deref for Source {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Source::Mapped(m) => m,
            Source::Owned(v) => v,
        }
    }
}

impl Source {
    pub fn open(path: &Path) -> Result<Source, ErrorKind> {
        let meta = std::fs::metadata(path)?;
        if meta.is_dir() {
            return Err(ErrorKind::IsDirectory);
        }
        if !meta.is_file() {
            return Err(ErrorKind::NotAFile);
        }
        if meta.len() == 0 {
            return Err(ErrorKind::Empty);
        }
        if meta.len() < MAP_THRESHOLD {
            return Ok(Source::Owned(std::fs::read(path)?));
        }
        let file = File::open(path)?;
        // SAFETY: the map is read-only and private. If another process truncates the file while we
        // read it the process can get SIGBUS; every memory-mapping reader shares that risk, and the
        // speed of mapping (no copy of a 300 MB file) is the reason this reader exists.
        #[allow(unsafe_code)]
        let map = unsafe { memmap2::MmapOptions::new().map(&file)? };
        // Sequential reading lets the kernel read ahead; failure to advise only costs speed.
        let _ = map.advise(memmap2::Advice::Sequential);
        Ok(Source::Mapped(map))
    }

    /// Tells the kernel a parsed range is no longer needed, so a large file does not stay in this
    /// process's resident memory after its chunk is done.
    pub fn release(&self, range: Range<usize>) {
        if let Source::Mapped(map) = self {
            let page = 4096;
            let start = range.start.div_ceil(page) * page;
            let end = (range.end / page) * page;
            if end > start {
                // SAFETY: DontNeed on a read-only, file-backed private map only drops pages from this
                // process; a later read of the range faults them back in from the file unchanged.
                #[allow(unsafe_code)]
                let _ = unsafe { map.unchecked_advise_range(memmap2::UncheckedAdvice::DontNeed, start, end - start) };
            }
        }
    }
}

/// Text as the readers want it: UTF-8 (or ASCII-compatible) bytes with `\n` line ends.
/// UTF-16 files with a byte-order mark are decoded, a UTF-8 mark is skipped, and files that use
/// bare `\r` as the line end (classic Mac) get `\n` instead. Everything else is borrowed as it is.
pub(crate) fn decode_text(bytes: &[u8]) -> Cow<'_, [u8]> {
    let decoded: Cow<'_, [u8]> = match bytes {
        [0xFF, 0xFE, rest @ ..] => Cow::Owned(utf16_to_utf8(rest, u16::from_le_bytes)),
        [0xFE, 0xFF, rest @ ..] => Cow::Owned(utf16_to_utf8(rest, u16::from_be_bytes)),
        [0xEF, 0xBB, 0xBF, rest @ ..] => Cow::Borrowed(rest),
        _ => Cow::Borrowed(bytes),
    };
    let head = &decoded[..decoded.len().min(1 << 16)];
    if memchr::memchr(b'\n', head).is_none() && memchr::memchr(b'\r', head).is_some() {
        let mut owned = decoded.into_owned();
        for b in &mut owned {
            if *b == b'\r' {
                *b = b'\n';
            }
        }
        return Cow::Owned(owned);
    }
    decoded
}

fn utf16_to_utf8(bytes: &[u8], unit: fn([u8; 2]) -> u16) -> Vec<u8> {
    let units = bytes.chunks_exact(2).map(|c| unit([c[0], c[1]]));
    char::decode_utf16(units).map(|r| r.unwrap_or(char::REPLACEMENT_CHARACTER)).collect::<String>().into_bytes()
}

/// The 1-based line that holds byte `offset`.
pub(crate) fn line_of(data: &[u8], offset: u64) -> Location {
    let end = (offset as usize).min(data.len());
    Location::Line(1 + memchr::memchr_iter(b'\n', &data[..end]).count() as u64)
}

/// Splits text into about `parts` ranges that end at line ends, never inside a `\`-continued line.
pub(crate) fn line_chunks(data: &[u8], target_size: usize) -> Vec<Range<usize>> {
    let target_size = target_size.max(1 << 16);
    let mut chunks = Vec::with_capacity(data.len() / target_size + 1);
    let mut start = 0;
    while start < data.len() {
        let mut end = (start + target_size).min(data.len());
        while end < data.len() {
            match memchr::memchr(b'\n', &data[end..]) {
                None => end = data.len(),
                Some(p) => {
                    let nl = end + p;
                    end = nl + 1;
                    if !continues(&data[start..nl]) {
                        break;
                    }
                }
            }
        }
        chunks.push(start..end);
        start = end;
    }
    chunks
}

/// Whether a line (without its `\n`) ends in a `\` continuation mark.
pub(crate) fn continues(line: &[u8]) -> bool {
    let trimmed = line.trim_ascii_end();
    trimmed.last() == Some(&b'\\')
}

/// A chunk size that keeps every core busy and progress smooth without tiny chunks.
pub(crate) fn chunk_size(len: usize) -> usize {
    let threads = rayon::current_num_threads().max(1);
    (len / (threads * 8)).clamp(1 << 16, 8 << 20)
}

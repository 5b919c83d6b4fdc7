//! The library's file store: each model file under its BLAKE3 hash (`files/ab/abcdef…`), so a
//! file added twice is stored once. A copy is written to a temporary name, flushed and renamed,
//! so a stored file is always whole.

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::CaseError;

pub fn path_of(dir: &Path, hash: &str) -> PathBuf {
    dir.join("files").join(&hash[..2.min(hash.len())]).join(hash)
}

/// BLAKE3 of a file's bytes, hex, and its size: the file mapped and hashed on every core, since
/// each case opened checks its model this way.
pub fn hash_file(path: &Path) -> Result<(String, u64), CaseError> {
    let size = std::fs::metadata(path).map_err(CaseError::io(path))?.len();
    let mut hasher = blake3::Hasher::new();
    hasher.update_mmap_rayon(path).map_err(CaseError::io(path))?;
    Ok((hasher.finalize().to_hex().to_string(), size))
}

/// Reads `input` (named `name`) to its end, handing each block to `sink`; returns its hash and size.
fn hash_through(
    input: &mut File,
    name: &Path,
    mut sink: impl FnMut(&[u8]) -> Result<(), CaseError>,
) -> Result<(String, u64), CaseError> {
    let mut hasher = blake3::Hasher::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut size = 0u64;
    loop {
        let n = input.read(&mut buf).map_err(CaseError::io(name))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
        sink(&buf[..n])?;
        size += n as u64;
    }
    Ok((hasher.finalize().to_hex().to_string(), size))
}

/// Copies `src` into the store; returns its hash, its size and whether it was new.
pub fn store(dir: &Path, src: &Path) -> Result<(String, u64, bool), CaseError> {
    let mut input = File::open(src).map_err(CaseError::io(src))?;
    let tmp_dir = dir.join("files").join("incoming");
    std::fs::create_dir_all(&tmp_dir).map_err(CaseError::io(&tmp_dir))?;
    let tmp = tmp_dir.join(format!("{}-{}", std::process::id(), unique()));
    let result = (|| {
        let mut out = File::create(&tmp).map_err(CaseError::io(&tmp))?;
        let (hash, size) = hash_through(&mut input, src, |block| out.write_all(block).map_err(CaseError::io(&tmp)))?;
        out.sync_all().map_err(CaseError::io(&tmp))?;
        let dest = path_of(dir, &hash);
        if dest.exists() {
            std::fs::remove_file(&tmp).map_err(CaseError::io(&tmp))?;
            return Ok((hash, size, false));
        }
        let parent = dest.parent().unwrap_or(dir);
        std::fs::create_dir_all(parent).map_err(CaseError::io(parent))?;
        std::fs::rename(&tmp, &dest).map_err(CaseError::io(&dest))?;
        if let Ok(d) = File::open(parent) {
            let _ = d.sync_all();
        }
        Ok((hash, size, true))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Checks a stored file against its hash.
pub fn verify(dir: &Path, name: &str, hash: &str) -> Result<PathBuf, CaseError> {
    let path = path_of(dir, hash);
    let (found, _) = hash_file(&path)?;
    if found != hash {
        return Err(CaseError::Damaged { name: name.to_owned(), path, expected: hash.to_owned(), found });
    }
    Ok(path)
}

fn unique() -> u128 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    t ^ u128::from(N.fetch_add(1, Ordering::Relaxed)) << 100
}

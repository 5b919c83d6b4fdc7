//! The library's file store: each model file under its BLAKE3 hash (`files/ab/abcdef…`), so a
//! file added twice is stored once.
//!
//! Every file is read through one handle that was checked to be a regular file (so a FIFO or
//! `/dev/zero` is refused at once instead of hanging or filling memory), and read, never mapped
//! (a file another process truncates would kill a mapping reader with SIGBUS). A copy is hashed
//! while it is copied, from that one handle, so what is stored is exactly what was hashed; it is
//! written to `files/incoming`, flushed, and renamed into place only inside the transaction that
//! names it ([`Staged::install`]), so a stored file is always whole and a concurrent removal
//! cannot delete it between the two.

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::CaseError;
use crate::hooks;

pub fn path_of(dir: &Path, hash: &str) -> PathBuf {
    dir.join("files").join(&hash[..2.min(hash.len())]).join(hash)
}

pub fn incoming(dir: &Path) -> PathBuf {
    dir.join("files").join("incoming")
}

/// Opens `path` for reading if it is a regular file, as the handle itself says (no window
/// between a check and the open). With `follow == false` a symbolic link is refused too.
pub fn open_regular(path: &Path, follow: bool) -> Result<File, CaseError> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK: opening a FIFO must not wait for a writer; it is then refused below.
        let mut flags = libc::O_NONBLOCK;
        if !follow {
            flags |= libc::O_NOFOLLOW;
        }
        options.custom_flags(flags);
    }
    let file = options.open(path).map_err(|e| {
        #[cfg(unix)]
        if !follow && e.raw_os_error() == Some(libc::ELOOP) {
            return CaseError::Invalid(format!("{}: a symbolic link, which is not followed here", path.display()));
        }
        CaseError::Io { path: path.to_owned(), source: e }
    })?;
    let meta = file.metadata().map_err(CaseError::io(path))?;
    if !meta.is_file() {
        return Err(CaseError::Invalid(format!(
            "{}: not a regular file (a device, FIFO or directory is never read)",
            path.display()
        )));
    }
    Ok(file)
}

/// The block size the hash reads in: large enough for BLAKE3 to use every core on it.
const BLOCK: usize = 8 << 20;

/// Reads `input` (named `name`) to its end, handing each block to `sink`; returns its hash and
/// size. A file whose size changes while it is read (another process writing or truncating it)
/// is an error, not a hash of whatever was there. One thread reads the next block while this one
/// hashes the last (two buffers go back and forth), so reading costs little beyond hashing, as a
/// mapped file did.
fn hash_through(
    input: &mut File,
    name: &Path,
    mut sink: impl FnMut(&[u8]) -> Result<(), CaseError>,
) -> Result<(String, u64), CaseError> {
    let expected = input.metadata().map_err(CaseError::io(name))?.len();
    let mut hasher = blake3::Hasher::new();
    let mut size = 0u64;
    let (full_tx, full) = std::sync::mpsc::sync_channel::<std::io::Result<(Vec<u8>, usize)>>(1);
    let (empty, empty_rx) = std::sync::mpsc::channel::<Vec<u8>>();
    for _ in 0..2 {
        let _ = empty.send(vec![0u8; BLOCK]);
    }
    let mut reader: &File = input;
    std::thread::scope(|scope| -> Result<(), CaseError> {
        scope.spawn(move || {
            // Ends when the file does, on an error, or when the hashing side has gone.
            while let Ok(mut buf) = empty_rx.recv() {
                let mut filled = 0;
                let result = loop {
                    if filled == buf.len() {
                        break Ok(());
                    }
                    match reader.read(&mut buf[filled..]) {
                        Ok(0) => break Ok(()),
                        Ok(n) => filled += n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => break Err(e),
                    }
                };
                let last = filled == 0 || result.is_err();
                if full_tx.send(result.map(|()| (buf, filled))).is_err() || last {
                    return;
                }
            }
        });
        for block in full {
            let (buf, filled) = block.map_err(|source| CaseError::Io { path: name.to_owned(), source })?;
            if filled == 0 {
                break;
            }
            hasher.update_rayon(&buf[..filled]);
            sink(&buf[..filled])?;
            size += filled as u64;
            hooks::at("hashed-block");
            let _ = empty.send(buf);
        }
        Ok(())
    })?;
    let now = input.metadata().map_err(CaseError::io(name))?.len();
    if size != expected || now != expected {
        return Err(CaseError::Invalid(format!(
            "{}: the file changed while it was read ({expected} bytes when opened, {size} read, {now} now); \
             try again when nothing else writes to it",
            name.display()
        )));
    }
    Ok((hasher.finalize().to_hex().to_string(), size))
}

/// BLAKE3 of a regular file's bytes, hex, and its size.
pub fn hash_file(path: &Path) -> Result<(String, u64), CaseError> {
    let mut input = open_regular(path, true)?;
    hash_through(&mut input, path, |_| Ok(()))
}

/// A file copied into `files/incoming` and hashed, not yet in the store. Dropped without
/// [`Staged::install`], the copy is removed.
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    pub hash: String,
    pub size: u64,
}

/// Copies `src` into the library's incoming folder, hashing it on the way. `follow == false`
/// refuses a symbolic link (an import directory is not trusted).
pub fn stage(dir: &Path, src: &Path, follow: bool) -> Result<Staged, CaseError> {
    let mut input = open_regular(src, follow)?;
    let tmp_dir = incoming(dir);
    std::fs::create_dir_all(&tmp_dir).map_err(CaseError::io(&tmp_dir))?;
    let tmp = tmp_dir.join(format!("{}-{}", std::process::id(), unique()));
    let mut staged = Staged { tmp, hash: String::new(), size: 0 };
    let mut out = File::create(&staged.tmp).map_err(CaseError::io(&staged.tmp))?;
    let tmp = staged.tmp.clone();
    let (hash, size) = hash_through(&mut input, src, |block| out.write_all(block).map_err(CaseError::io(&tmp)))?;
    out.sync_all().map_err(CaseError::io(&tmp))?;
    staged.hash = hash;
    staged.size = size;
    Ok(staged)
}

impl Staged {
    /// Where the copy is until it is installed.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Puts the copy in the store under its hash. A stored file of that hash is replaced by
    /// these good bytes (which also repairs a damaged copy). Call it inside the transaction
    /// that names the file, so that a removal (which deletes unused files under the same write
    /// lock) cannot come between.
    pub fn install(mut self, dir: &Path) -> Result<(), CaseError> {
        let dest = path_of(dir, &self.hash);
        let parent = dest.parent().unwrap_or(dir).to_owned();
        std::fs::create_dir_all(&parent).map_err(CaseError::io(&parent))?;
        std::fs::rename(&self.tmp, &dest).map_err(CaseError::io(&dest))?;
        self.tmp = PathBuf::new();
        if let Ok(d) = File::open(&parent) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Copies `from` to `to` (which must not exist) and checks on the way that the bytes are the
/// ones of `hash`; a mismatch removes the copy and says so.
pub fn copy_verified(from: &Path, to: &Path, name: &str, hash: &str) -> Result<(), CaseError> {
    let mut input = open_regular(from, true)?;
    let mut out = std::fs::OpenOptions::new().write(true).create_new(true).open(to).map_err(CaseError::io(to))?;
    let result = hash_through(&mut input, from, |block| out.write_all(block).map_err(CaseError::io(to))).and_then(
        |(found, _)| {
            if found == hash {
                out.sync_all().map_err(CaseError::io(to))
            } else {
                Err(CaseError::Damaged {
                    name: name.to_owned(),
                    path: from.to_owned(),
                    expected: hash.to_owned(),
                    found,
                })
            }
        },
    );
    if result.is_err() {
        let _ = std::fs::remove_file(to);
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

/// The stored files' hashes (`files/ab/ab…`), for finding those no case uses.
pub fn stored_hashes(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(top) = std::fs::read_dir(dir.join("files")) else { return out };
    for sub in top.flatten() {
        let name = sub.file_name().to_string_lossy().into_owned();
        if name.len() != 2 || !sub.file_type().is_ok_and(|t| t.is_dir()) {
            continue;
        }
        let Ok(inner) = std::fs::read_dir(sub.path()) else { continue };
        out.extend(inner.flatten().map(|e| e.file_name().to_string_lossy().into_owned()));
    }
    out.sort();
    out
}

/// Partial copies in `files/incoming`: (path, bytes, whether the process that wrote it is gone).
pub fn partial_copies(dir: &Path) -> Vec<(PathBuf, u64, bool)> {
    let Ok(entries) = std::fs::read_dir(incoming(dir)) else { return Vec::new() };
    let mut out: Vec<(PathBuf, u64, bool)> = entries
        .flatten()
        .map(|e| {
            let size = e.metadata().map(|m| m.len()).unwrap_or(0);
            let name = e.file_name().to_string_lossy().into_owned();
            let pid = name.split('-').next().and_then(|p| p.parse::<u32>().ok());
            (e.path(), size, pid.is_none_or(|p| !process_alive(p)))
        })
        .collect();
    out.sort();
    out
}

fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    if cfg!(target_os = "linux") { Path::new("/proc").join(pid.to_string()).exists() } else { true }
}

fn unique() -> u128 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    t ^ u128::from(N.fetch_add(1, Ordering::Relaxed)) << 100
}

//! Checkpoint files (SPEC §8): written atomically, versioned, checksummed; found again
//! newest first, corrupted or incompatible ones skipped with the reason.
//!
//! # File layout (all integers little-endian)
//!
//! | bytes | field                                   |
//! |-------|-----------------------------------------|
//! | 8     | magic `QSANDCKP`                        |
//! | 4     | format version, u32 ([`FORMAT_VERSION`])|
//! | 8     | payload length, u64                     |
//! | 4     | CRC-32 (IEEE) of the payload, u32       |
//! | n     | payload                                 |
//!
//! The checksum is CRC-32 (crate `crc32fast`, already in the dependency tree through the PNG
//! encoder): the threat is corruption (a torn write, a flipped bit, a truncated copy), not
//! an adversary, and CRC-32 detects every burst of up to 32 bits and every odd number of
//! flipped bits, at memory speed; a bit flip in the header shows as a bad magic, version or
//! length (the length must match the file exactly).
//!
//! # Names
//!
//! `RUN_DIR/checkpoints/ckpt_<lbm_step:012>.qsck`; a write goes to a temporary file in the
//! same directory (`.ckpt_….qsck.tmp`, never listed), is fsynced, renamed over the final
//! name, and the directory is fsynced, so a crash leaves either the old file set or the new.
//!
//! # The payload
//!
//! Opaque here. The runner builds it with [`quicksand_report::codec::Encoder`]: the coupled
//! system's state (`CoupledSystem::save_state`), then its own fields (series cursors, the
//! motion clock...), and reads it back in the same order with a `Decoder`, ending with
//! `Decoder::finish`. Resuming uses [`latest_accepted`] with a closure that loads the
//! payload, so a checkpoint that decodes badly is skipped like a corrupted one and an
//! older valid one is used, with every skipped file reported.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

/// The first 8 bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"QSANDCKP";
/// The container and payload format this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
/// Header bytes before the payload.
pub const HEADER_LEN: usize = 8 + 4 + 8 + 4;
/// The folder of a run directory that holds the checkpoints.
pub const SUBDIR: &str = "checkpoints";
const EXT: &str = "qsck";

/// Why a checkpoint was refused or could not be written.
#[derive(Debug, Error)]
pub enum CheckpointError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("{}: not a checkpoint: {len} bytes, shorter than the {HEADER_LEN}-byte header", path.display())]
    TooShort { path: PathBuf, len: usize },
    #[error("{}: not a checkpoint: magic bytes {found:02x?}, expected {MAGIC:02x?} (\"QSANDCKP\")", path.display())]
    BadMagic { path: PathBuf, found: [u8; 8] },
    #[error("{}: incompatible checkpoint format version {found}; this build reads version {expected}", path.display())]
    Version {
        path: PathBuf,
        found: u32,
        expected: u32,
    },
    #[error("{}: corrupted (truncated or extended): header declares a {declared}-byte payload, the file holds {actual}", path.display())]
    Length {
        path: PathBuf,
        declared: u64,
        actual: u64,
    },
    #[error("{}: corrupted: payload checksum {computed:08x}, header says {stored:08x}", path.display())]
    Checksum {
        path: PathBuf,
        stored: u32,
        computed: u32,
    },
    /// The container is sound but its payload does not load (e.g. another configuration).
    #[error("{}: {reason}", path.display())]
    Rejected { path: PathBuf, reason: String },
    #[error("no valid checkpoint in {}{}", dir.display(), list_skipped(skipped))]
    NoValid { dir: PathBuf, skipped: Vec<Skipped> },
}

/// A checkpoint passed over, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    pub path: PathBuf,
    pub reason: String,
}

fn list_skipped(s: &[Skipped]) -> String {
    if s.is_empty() {
        return " (no checkpoint files)".to_string();
    }
    let mut out = String::from("; skipped:");
    for k in s {
        out.push_str(&format!("\n  {}: {}", k.path.display(), k.reason));
    }
    out
}

/// The newest usable checkpoint, and the newer ones that were skipped.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    pub path: PathBuf,
    /// LBM step in the file name.
    pub step: u64,
    pub payload: Vec<u8>,
    /// Newer checkpoints that were refused, newest first.
    pub skipped: Vec<Skipped>,
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The checkpoint folder of a run directory.
pub fn checkpoint_dir(run_dir: &Path) -> PathBuf {
    run_dir.join(SUBDIR)
}

/// `RUN_DIR/checkpoints/ckpt_<lbm_step:012>.qsck`.
pub fn checkpoint_path(run_dir: &Path, lbm_step: u64) -> PathBuf {
    checkpoint_dir(run_dir).join(format!("ckpt_{lbm_step:012}.{EXT}"))
}

/// The LBM step of a checkpoint file name (`ckpt_<digits>.qsck`), if it is one.
pub fn step_of(file_name: &str) -> Option<u64> {
    let digits = file_name.strip_prefix("ckpt_")?.strip_suffix(".qsck")?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// The header of a file holding `payload`.
fn header(payload: &[u8]) -> [u8; HEADER_LEN] {
    let mut h = [0u8; HEADER_LEN];
    h[0..8].copy_from_slice(&MAGIC);
    h[8..12].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    h[12..20].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    h[20..24].copy_from_slice(&crc32fast::hash(payload).to_le_bytes());
    h
}

/// Header + payload, as written to disk.
pub fn encode(payload: &[u8]) -> Vec<u8> {
    let mut b = Vec::with_capacity(HEADER_LEN + payload.len());
    b.extend_from_slice(&header(payload));
    b.extend_from_slice(payload);
    b
}

/// Checks a whole file's bytes (magic, version, length, checksum) and returns the payload.
/// Never panics, whatever `bytes` holds; `path` only names the file in errors.
pub fn decode<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a [u8], CheckpointError> {
    let path = || path.to_path_buf();
    if bytes.len() < HEADER_LEN {
        return Err(CheckpointError::TooShort {
            path: path(),
            len: bytes.len(),
        });
    }
    let (head, payload) = bytes.split_at(HEADER_LEN);
    let mut magic = [0u8; 8];
    magic.copy_from_slice(&head[0..8]);
    if magic != MAGIC {
        return Err(CheckpointError::BadMagic {
            path: path(),
            found: magic,
        });
    }
    let le4 = |s: &[u8]| u32::from_le_bytes([s[0], s[1], s[2], s[3]]);
    let version = le4(&head[8..12]);
    if version != FORMAT_VERSION {
        return Err(CheckpointError::Version {
            path: path(),
            found: version,
            expected: FORMAT_VERSION,
        });
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(&head[12..20]);
    let declared = u64::from_le_bytes(len);
    if declared != payload.len() as u64 {
        return Err(CheckpointError::Length {
            path: path(),
            declared,
            actual: payload.len() as u64,
        });
    }
    let stored = le4(&head[20..24]);
    let computed = crc32fast::hash(payload);
    if stored != computed {
        return Err(CheckpointError::Checksum {
            path: path(),
            stored,
            computed,
        });
    }
    Ok(payload)
}

/// Writes `payload` to `path` atomically: a temporary file in the same directory, fsync,
/// rename over `path`, fsync of the directory. The directory is created if needed.
pub fn write_atomic(path: &Path, payload: &[u8]) -> Result<(), CheckpointError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "checkpoint".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
        // Header and payload written in turn: a paper-size payload is not copied again.
        f.write_all(&header(payload)).map_err(io_err(&tmp))?;
        f.write_all(payload).map_err(io_err(&tmp))?;
        f.sync_all().map_err(io_err(&tmp))?;
        drop(f);
        fs::rename(&tmp, path).map_err(io_err(path))?;
        sync_dir(&dir)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(unix)]
fn sync_dir(dir: &Path) -> Result<(), CheckpointError> {
    File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io_err(dir))
}

#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> Result<(), CheckpointError> {
    // Directories cannot be opened for fsync here; the rename is what makes it atomic.
    Ok(())
}

/// Writes the checkpoint of LBM step `lbm_step` of `run_dir`; returns its path.
pub fn write_checkpoint(
    run_dir: &Path,
    lbm_step: u64,
    payload: &[u8],
) -> Result<PathBuf, CheckpointError> {
    let path = checkpoint_path(run_dir, lbm_step);
    write_atomic(&path, payload)?;
    Ok(path)
}

/// Reads `path` and returns its payload once magic, version, length and checksum agree.
pub fn read_verified(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    let bytes = fs::read(path).map_err(io_err(path))?;
    decode(path, &bytes)?;
    let mut bytes = bytes;
    bytes.drain(..HEADER_LEN);
    Ok(bytes)
}

/// The checkpoints of `run_dir` (by file name), newest (highest LBM step) first; none when
/// the folder does not exist.
pub fn list_checkpoints(run_dir: &Path) -> Result<Vec<(u64, PathBuf)>, CheckpointError> {
    let dir = checkpoint_dir(run_dir);
    let rd = match fs::read_dir(&dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io_err(&dir)(e)),
    };
    let mut v = Vec::new();
    for entry in rd {
        let entry = entry.map_err(io_err(&dir))?;
        let name = entry.file_name();
        if let Some(step) = name.to_str().and_then(step_of) {
            v.push((step, entry.path()));
        }
    }
    v.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| b.1.cmp(&a.1)));
    Ok(v)
}

/// The newest checkpoint of `run_dir` whose container is sound and that `accept` takes
/// (e.g. loads into the system: an `Err(reason)` skips it like a corrupted one). Fails with
/// [`CheckpointError::NoValid`], listing every file skipped and why, when none is.
pub fn latest_accepted(
    run_dir: &Path,
    mut accept: impl FnMut(&Path, &[u8]) -> Result<(), String>,
) -> Result<Found, CheckpointError> {
    let mut skipped = Vec::new();
    for (step, path) in list_checkpoints(run_dir)? {
        let reason = match read_verified(&path) {
            Ok(payload) => match accept(&path, &payload) {
                Ok(()) => {
                    return Ok(Found {
                        path,
                        step,
                        payload,
                        skipped,
                    })
                }
                Err(r) => r,
            },
            Err(e) => e.to_string(),
        };
        skipped.push(Skipped { path, reason });
    }
    Err(CheckpointError::NoValid {
        dir: checkpoint_dir(run_dir),
        skipped,
    })
}

/// The newest checkpoint of `run_dir` whose container is sound (see [`latest_accepted`]).
pub fn latest_valid(run_dir: &Path) -> Result<Found, CheckpointError> {
    latest_accepted(run_dir, |_, _| Ok(()))
}

/// Deletes all but the `keep` newest checkpoints of `run_dir` (at least one is kept).
pub fn prune(run_dir: &Path, keep: usize) -> Result<(), CheckpointError> {
    for (_, path) in list_checkpoints(run_dir)?.into_iter().skip(keep.max(1)) {
        fs::remove_file(&path).map_err(io_err(&path))?;
    }
    Ok(())
}

//! Checkpoint files: the complete state of a run, to stop and resume it exactly.
//!
//! A [`Checkpoint`] holds the resolved scene file it was made from, the step and time it was
//! taken at, a one-line description of the run's progress, and the encoded state parts that the
//! scene's schedule registered ([`scree_core::capture_state`]). On disk it is
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `SCREECKP` |
//! | 4 | format version, u32 little-endian ([`FORMAT_VERSION`]) |
//! | 8 | body length in bytes, u64 little-endian |
//! | body | the checkpoint, postcard-encoded (little-endian, platform- and backend-neutral) |
//! | 4 | CRC-32 (IEEE) of the version, the length and the body, u32 little-endian |
//!
//! A write ([`Checkpoint::write`]) links the checkpoint it replaces to `<name>.prev`, writes the
//! new one to a temporary sibling, syncs, and renames it into place: at every moment `<name>` is a
//! complete checkpoint, and `<name>.prev` holds the one before it. A reader refuses a file that
//! is not a checkpoint, has another format version, is truncated or fails its checksum, naming
//! the file and the problem.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// The first bytes of every checkpoint file.
const MAGIC: &[u8; 8] = b"SCREECKP";

/// Bytes before the body: magic, version, body length.
const HEADER: usize = 8 + 4 + 8;

/// Environment variable of the fault-injection hook used by scree's own tests: when set to k,
/// the checkpoint writer writes k bytes of the temporary file, syncs them and aborts the process,
/// as a kill during the write would.
pub const ABORT_AFTER_BYTES_VAR: &str = "SCREE_CHECKPOINT_ABORT_AFTER_BYTES";

/// The complete state of a run at the end of a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Version of scree that wrote it.
    pub scree_version: String,
    /// The resolved scene file (TOML) the run was built from.
    pub config: String,
    /// Steps completed.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// The run's progress in words (phase and steps), for messages.
    pub progress: String,
    /// Encoded state parts `(name, bytes)`, as [`scree_core::capture_state`] returns them.
    pub parts: Vec<(String, Vec<u8>)>,
}

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// The file does not start like a checkpoint.
    #[error("{path} is not a scree checkpoint (it does not start with `SCREECKP`)")]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The file has another format version.
    #[error(
        "{path} has checkpoint format version {found}; this scree reads version {FORMAT_VERSION}"
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its format version.
        found: u32,
    },
    /// The file is shorter than its header says.
    #[error("{path} is truncated: {found} bytes where the header announces {expected}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Length the header announces, bytes.
        expected: u64,
        /// Length found, bytes.
        found: u64,
    },
    /// The content does not match its checksum or cannot be decoded.
    #[error("{path} is corrupted: {what}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What did not match.
        what: String,
    },
}

impl Checkpoint {
    /// The file's bytes (see the crate documentation for the layout).
    pub fn to_bytes(&self) -> Vec<u8> {
        let body =
            postcard::to_stdvec(self).expect("checkpoints encode: every field is plain data");
        let mut bytes = Vec::with_capacity(HEADER + body.len() + 4);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&body);
        let crc = crc32fast::hash(&bytes[MAGIC.len()..]);
        bytes.extend_from_slice(&crc.to_le_bytes());
        bytes
    }

    /// Decodes the bytes of the file `path` (named in errors).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, CheckpointError> {
        let path = path.to_path_buf();
        if bytes.len() < MAGIC.len() && MAGIC.starts_with(bytes) {
            return Err(CheckpointError::Truncated {
                path,
                expected: HEADER as u64,
                found: bytes.len() as u64,
            });
        }
        if &bytes[..MAGIC.len()] != MAGIC {
            return Err(CheckpointError::NotACheckpoint { path });
        }
        let found_len = bytes.len() as u64;
        let truncated = |expected| CheckpointError::Truncated {
            path: path.clone(),
            expected,
            found: found_len,
        };
        let (Some(version), Some(body_len)) = (le_bytes::<4>(bytes, 8), le_bytes::<8>(bytes, 12))
        else {
            return Err(truncated(HEADER as u64));
        };
        let (version, body_len) = (u32::from_le_bytes(version), u64::from_le_bytes(body_len));
        if version != FORMAT_VERSION {
            return Err(CheckpointError::Version {
                path,
                found: version,
            });
        }
        let expected = (HEADER as u64).saturating_add(body_len).saturating_add(4);
        if found_len < expected {
            return Err(truncated(expected));
        }
        if found_len > expected {
            return Err(CheckpointError::Corrupt {
                path,
                what: format!("{} bytes follow the checksum", found_len - expected),
            });
        }
        let end = HEADER + body_len as usize;
        let stored = u32::from_le_bytes(le_bytes::<4>(bytes, end).expect("length checked above"));
        let computed = crc32fast::hash(&bytes[MAGIC.len()..end]);
        if stored != computed {
            return Err(CheckpointError::Corrupt {
                path,
                what: format!("checksum {computed:08x} where {stored:08x} was stored"),
            });
        }
        postcard::from_bytes(&bytes[HEADER..end]).map_err(|e| CheckpointError::Corrupt {
            path,
            what: format!("the body does not decode ({e})"),
        })
    }

    /// Reads the checkpoint file `path`.
    pub fn read(path: &Path) -> Result<Self, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Writes the checkpoint to `path` atomically, keeping the one it replaces as
    /// [`previous_path`]`(path)` (see the crate documentation). Returns the bytes written.
    pub fn write(&self, path: &Path) -> Result<u64, CheckpointError> {
        let bytes = self.to_bytes();
        let abort_after = std::env::var(ABORT_AFTER_BYTES_VAR)
            .ok()
            .and_then(|v| v.parse::<usize>().ok());
        scree_core::write_atomic_with(path, |tmp| {
            keep_previous(path)?;
            let mut f = std::fs::File::create(tmp)?;
            if let Some(k) = abort_after {
                f.write_all(&bytes[..k.min(bytes.len())])?;
                f.sync_all()?;
                std::process::abort();
            }
            f.write_all(&bytes)
        })
        .map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(bytes.len() as u64)
    }
}

/// The `N` bytes of `bytes` at `at`, if there are that many.
fn le_bytes<const N: usize>(bytes: &[u8], at: usize) -> Option<[u8; N]> {
    bytes.get(at..at + N)?.try_into().ok()
}

/// Where [`Checkpoint::write`] keeps the checkpoint it replaces: `<path>.prev`.
pub fn previous_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".prev");
    path.with_file_name(name)
}

/// Makes `<path>.prev` the current content of `path` (a hard link, or a copy where links are not
/// supported); nothing when `path` does not exist yet.
fn keep_previous(path: &Path) -> std::io::Result<()> {
    if !path.exists() {
        return Ok(());
    }
    let prev = previous_path(path);
    match std::fs::remove_file(&prev) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
        _ => {}
    }
    std::fs::hard_link(path, &prev).or_else(|_| std::fs::copy(path, &prev).map(|_| ()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(step: u64) -> Checkpoint {
        Checkpoint {
            scree_version: "0.1.0".into(),
            config: "seed = 1\n".into(),
            step,
            time: step as f64 * 1e-5,
            progress: format!("sampling, step {step}"),
            parts: vec![
                ("particles".into(), (0..=255u8).collect()),
                ("clock".into(), vec![1, 2, 3]),
            ],
        }
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("scree-ckpt-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn round_trip_keeps_the_previous_checkpoint() {
        let dir = temp_dir("round");
        let path = dir.join("checkpoint");
        sample(10).write(&path).unwrap();
        assert!(!previous_path(&path).exists());
        sample(20).write(&path).unwrap();
        assert_eq!(Checkpoint::read(&path).unwrap(), sample(20));
        assert_eq!(Checkpoint::read(&previous_path(&path)).unwrap(), sample(10));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn damaged_files_are_refused_with_the_file_and_the_problem() {
        let path = Path::new("run/checkpoint");
        let good = sample(5).to_bytes();
        let message = |bytes: &[u8]| Checkpoint::from_bytes(bytes, path).unwrap_err().to_string();
        assert!(
            message(b"PK\x03\x04 a zip file").contains("run/checkpoint is not a scree checkpoint")
        );
        let mut other_version = good.clone();
        other_version[8] = 9;
        assert!(message(&other_version).contains("format version 9; this scree reads version 1"));
        let m = message(&good[..good.len() - 10]);
        assert!(
            m.contains("truncated") && m.contains(&format!("{}", good.len())),
            "{m}"
        );
        assert!(message(&good[..10]).contains("truncated"));
        assert!(message(b"").contains("truncated: 0 bytes"));
        let mut flipped = good.clone();
        flipped[HEADER + 7] ^= 0x10;
        let m = message(&flipped);
        assert!(m.contains("corrupted: checksum"), "{m}");
        let mut longer = good.clone();
        longer.push(0);
        assert!(message(&longer).contains("1 bytes follow the checksum"));
    }
}

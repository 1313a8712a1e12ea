//! Files written atomically: every output of scree goes through [`write_atomic`] or
//! [`write_atomic_with`], so a reader (or a run killed mid-write) never sees a half-written file.
//!
//! The content goes to a temporary sibling (`name.tmp`, or `stem.tmp.ext` so that writers that
//! pick a format by extension still do), is flushed to disk (`fsync`), and is then renamed over
//! the target; the directory is synced too, so the rename survives a power cut on file systems
//! that need it. On failure the temporary file is removed and the target is left as it was.

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The temporary sibling of `path`: `dir/stem.tmp.ext` (`dir/name.tmp` without extension).
pub fn temporary_sibling(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!("{stem}.tmp.{}", ext.to_string_lossy()),
        None => format!("{stem}.tmp"),
    };
    path.with_file_name(name)
}

/// Writes `bytes` to `path` atomically (see the module documentation).
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |tmp| {
        let mut f = File::create(tmp)?;
        f.write_all(bytes)
    })
}

/// Lets `write` create the file at the temporary path it is given, then syncs it and renames it
/// over `path`; for writers that open the file themselves (images, VTK).
pub fn write_atomic_with(
    path: impl AsRef<Path>,
    write: impl FnOnce(&Path) -> io::Result<()>,
) -> io::Result<()> {
    let path = path.as_ref();
    let tmp = temporary_sibling(path);
    let result = write(&tmp)
        .and_then(|()| File::options().write(true).open(&tmp)?.sync_all())
        .and_then(|()| std::fs::rename(&tmp, path))
        .and_then(|()| sync_parent(path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Syncs the directory holding `path`, so that a rename into it is durable.
pub fn sync_parent(path: &Path) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    // Directories cannot be opened or synced on every platform and file system (some refuse
    // fsync on a directory); neither failure is an error of the write itself, which is complete.
    match File::open(dir) {
        Ok(d) => d.sync_all().or(Ok(())),
        Err(_) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_files_and_leaves_the_old_one_on_failure() {
        let dir = std::env::temp_dir().join(format!("scree-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("field.csv");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let failed = write_atomic_with(&path, |tmp| {
            std::fs::write(tmp, b"half")?;
            Err(io::Error::other("disk full"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert!(!temporary_sibling(&path).exists());
        assert_eq!(temporary_sibling(&path), dir.join("field.tmp.csv"));
        assert_eq!(
            temporary_sibling(&dir.join("checkpoint")),
            dir.join("checkpoint.tmp")
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}

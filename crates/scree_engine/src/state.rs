//! Particle state files: the settled states that `scree bench` caches.
//!
//! A file holds a key (the resolved config text it was made from, so a changed config never
//! reuses a stale state), the particle count and the four particle arrays as raw little-endian
//! bytes. Files are written to a temporary sibling and renamed, so a kill never leaves a torn
//! file behind.

use std::io::{self, Read, Write};
use std::path::Path;

use scree_core::{Particles, Vec4};

const MAGIC: &[u8; 16] = b"scree-particles1";

fn arrays(p: &Particles) -> [&[Vec4]; 3] {
    [&p.position, &p.velocity, &p.angular_velocity]
}

/// Writes `particles` with `key` to `path` atomically.
pub fn write_particles(path: &Path, key: &str, particles: &Particles) -> io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("tmp");
    {
        let mut f = io::BufWriter::new(std::fs::File::create(&tmp)?);
        f.write_all(MAGIC)?;
        f.write_all(&(key.len() as u64).to_le_bytes())?;
        f.write_all(key.as_bytes())?;
        f.write_all(&(particles.len() as u64).to_le_bytes())?;
        f.write_all(bytemuck::cast_slice(&particles.id))?;
        for a in arrays(particles) {
            f.write_all(bytemuck::cast_slice(a))?;
        }
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    }
    std::fs::rename(tmp, path)
}

/// Reads the particles of `path` if it exists, is a particle state file and was written with
/// `key`; `Ok(None)` otherwise, also for a foreign, truncated or corrupt file (it is then made
/// anew).
pub fn read_particles(path: &Path, key: &str) -> io::Result<Option<Particles>> {
    let Ok(file) = std::fs::File::open(path) else {
        return Ok(None);
    };
    let mut f = io::BufReader::new(file);
    match read_checked(&mut f, key) {
        Ok(p) => Ok(p),
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => Ok(None),
        Err(e) => Err(e),
    }
}

fn read_checked(f: &mut impl Read, key: &str) -> io::Result<Option<Particles>> {
    let mut magic = [0u8; 16];
    f.read_exact(&mut magic)?;
    let mut word = [0u8; 8];
    f.read_exact(&mut word)?;
    if &magic != MAGIC || u64::from_le_bytes(word) != key.len() as u64 {
        return Ok(None);
    }
    let mut stored = vec![0u8; key.len()];
    f.read_exact(&mut stored)?;
    if stored != key.as_bytes() {
        return Ok(None);
    }
    f.read_exact(&mut word)?;
    let n = usize::try_from(u64::from_le_bytes(word)).map_err(io::Error::other)?;
    Ok(Some(Particles {
        id: read_array(f, n)?,
        position: read_array(f, n)?,
        velocity: read_array(f, n)?,
        angular_velocity: read_array(f, n)?,
    }))
}

/// Reads `n` values of `T`, growing the buffer as the bytes arrive (a corrupt count then fails
/// with an end of file instead of a huge allocation).
fn read_array<T: bytemuck::Pod>(f: &mut impl Read, n: usize) -> io::Result<Vec<T>> {
    let bytes = n
        .checked_mul(std::mem::size_of::<T>())
        .ok_or_else(|| io::Error::other("particle count overflows"))?;
    let mut raw = Vec::new();
    f.take(bytes as u64).read_to_end(&mut raw)?;
    if raw.len() != bytes {
        return Err(io::ErrorKind::UnexpectedEof.into());
    }
    Ok(bytemuck::pod_collect_to_vec(&raw))
}

#[cfg(test)]
mod tests {
    use super::*;
    use scree_core::{ParticleInit, Vec3};

    #[test]
    fn round_trip_is_exact_and_the_key_guards_it() {
        let mut p = Particles::default();
        for k in 0..5 {
            p.push(ParticleInit {
                position: Vec3::new(k as f64 * 0.1, 1.0 / 3.0, -2.0),
                velocity: Vec3::new(0.1, 0.2, 0.3),
                angular_velocity: Vec3::new(1.0, -1.0, 0.5),
                radius: 0.0015,
                density: 2500.0,
            });
        }
        let dir = std::env::temp_dir().join(format!("scree-state-{}", std::process::id()));
        let path = dir.join("s.state");
        write_particles(&path, "key", &p).unwrap();
        assert_eq!(read_particles(&path, "key").unwrap(), Some(p));
        assert_eq!(read_particles(&path, "other").unwrap(), None);
        assert_eq!(read_particles(&dir.join("missing"), "key").unwrap(), None);
        // A truncated file and a foreign one are not states.
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 7]).unwrap();
        assert_eq!(read_particles(&path, "key").unwrap(), None);
        std::fs::write(&path, b"not a state file at all, but long enough").unwrap();
        assert_eq!(read_particles(&path, "key").unwrap(), None);
        std::fs::remove_dir_all(dir).unwrap();
    }
}

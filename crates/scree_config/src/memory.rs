//! The memory guard: a scene whose particles would not fit in the machine's memory is refused
//! when it is checked, before anything is allocated.

use scree_core::{ConfigError, ConfigResult, Real, format_number};

/// Neighbour pairs stored per particle (count): about 6 contacts and the pairs within the skin
/// per particle, each stored once, times the spare capacity of growing lists; a generous figure,
/// as the guard is for counts that are wrong by orders of magnitude.
pub const PAIRS_PER_PARTICLE: usize = 40;

/// Bytes stored per neighbour pair, B: `i`, `j` and the previous-pair index (3 × 4 B), the
/// periodic shift (24 B), the transposed index (4 B), the contact history of this and of the
/// last list (2 × 32 B) and the pair's force and torque arm (2 × 32 B).
pub const BYTES_PER_PAIR: usize = 3 * 4 + 24 + 4 + 2 * 32 + 2 * 32;

/// Bytes the engine stores per particle, B: the particle arrays (id 4 B; position, velocity and
/// angular velocity, 3 × 32 B) twice (a copy while the storage is re-sorted), force and torque
/// (2 × 32 B), [`PAIRS_PER_PARTICLE`] × [`BYTES_PER_PAIR`], and the cell list (about one cell per
/// particle: cell start, count and sorted index, 16 B). About 7 kB.
pub const BYTES_PER_PARTICLE: usize =
    2 * (4 + 3 * 32) + 2 * 32 + PAIRS_PER_PARTICLE * BYTES_PER_PAIR + 16;

/// Estimated memory of a simulation of `particles` spheres, B.
pub fn memory_estimate(particles: usize) -> Real {
    particles as Real * BYTES_PER_PARTICLE as Real
}

/// Memory available to a new process, B: `MemAvailable` of `/proc/meminfo` on Linux; `None`
/// where that cannot be read (other systems), and then no scene is refused for its memory.
pub fn available_memory() -> Option<Real> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: Real = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Refuses `particles` spheres (set by `key`) when their [`memory_estimate`] exceeds
/// `available` bytes (B; `None`: unknown, no check).
pub fn check_memory(key: &str, particles: usize, available: Option<Real>) -> ConfigResult<()> {
    let needed = memory_estimate(particles);
    match available {
        Some(free) if needed > free => Err(ConfigError::Invalid {
            key: key.to_string(),
            message: format!(
                "{} particles need about {} GB ({} kB each), more than the {} GB of memory \
                 available; use fewer or larger particles",
                format_number(particles as Real),
                format_number(needed / 1e9),
                format_number(BYTES_PER_PARTICLE as Real / 1e3),
                format_number(free / 1e9)
            ),
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_beyond_the_memory_are_refused_with_the_estimate() {
        assert!(check_memory("scene.particles", 1000, Some(1e9)).is_ok());
        assert!(check_memory("scene.particles", 10_000_000_000, None).is_ok());
        let e = check_memory("scene.particles", 10_000_000_000, Some(16e9)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "scene.particles: 1e10 particles need about 7e4 GB (7 kB each), more than the 16 GB \
             of memory available; use fewer or larger particles"
        );
        assert!(available_memory().is_none_or(|m| m > 0.0));
    }
}

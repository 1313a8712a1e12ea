//! Core types shared by every scree crate.
//!
//! - [`Real`], [`Vec3`], [`Vec4`]: the scalar and vector types of the CPU backend (f64). Every
//!   other crate names only these aliases, so an f32 build is a change here.
//! - [`Particles`]: the dense particle storage, one contiguous `#[repr(C)]` array per field, laid
//!   out so that each array can be copied byte for byte into a GPU storage buffer.
//! - [`Loads`]: per-particle force and torque accumulators written by the contact and wall sets.
//! - [`StepSystems`], [`StepSchedule`]: the step schedule and the record of
//!   which systems a scene installed (printed by `scree schedule`).
//! - [`register_state`], [`capture_state`], [`restore_state`]: the registry of what a checkpoint
//!   holds.
//! - [`write_atomic`]: the one way outputs are written, whole or not at all.
//! - [`ConfigError`]: the one error type of user input, naming key, value, allowed range and unit.
//! - [`format_number`]: the one formatter of numbers in messages (3 significant figures).

pub mod atomic_file;
mod awake;
mod clock;
mod error;
mod loads;
mod number;
mod particles;
mod schedule;
pub mod state;
pub mod tagged;

pub use atomic_file::{write_atomic, write_atomic_with};
pub use awake::KeepAwake;
pub use clock::{Gravity, SimClock};
pub use error::{ConfigError, ConfigResult, Location, allowed_range};
pub use loads::Loads;
pub use number::{format_lower_bound, format_number, format_vector};
pub use particles::{ParticleInit, Particles, gather, is_permutation};
pub use schedule::{ScheduleManifest, SetTimes, StepSchedule, StepSystems, short_type_name};
pub use state::{StateError, capture_state, register_state, register_state_check, restore_state};

/// Floating-point type of the CPU backend (f64). Units are SI wherever a value carries one.
pub type Real = f64;
/// Three-component vector of [`Real`] used in computations (m, m/s, N, …).
pub type Vec3 = glam::DVec3;
/// Four-component vector of [`Real`]: the storage type of per-particle arrays (xyz + one scalar),
/// 32 bytes with no padding, so arrays of it mirror to GPU storage buffers as they are.
pub type Vec4 = glam::DVec4;

/// Items per rayon task of a parallel loop over `len` items (for `par_chunks` or
/// `with_min_len`): the whole loop as one task below `serial_below` items, where waking a second
/// thread costs more than it saves, or on a pool of one thread, where a split only costs; else
/// tasks of at most `chunk` items, as many as a multiple of the pool's thread count and of equal
/// size (within one item), so that no thread is left with a short last task's worth of idle
/// time. Only for loops whose items do not depend on where the tasks start: the result must not
/// change with the split.
///
/// The loops then hand each task to rayon as an item of its own (`with_max_len(1)` on the
/// chunks, `with_max_len(task)` on single items): left to itself, rayon splits a loop into as
/// many pieces as there are threads and splits a piece again only when it is stolen, so that on
/// two threads a busy thread keeps a quarter of the loop in one piece no idle thread can take.
pub fn items_per_task(len: usize, serial_below: usize, chunk: usize) -> usize {
    let threads = rayon::current_num_threads().max(1);
    if len < serial_below || threads == 1 {
        return len.max(1);
    }
    let tasks = len.div_ceil(chunk.max(1)).next_multiple_of(threads);
    len.div_ceil(tasks)
}

/// π as a [`Real`].
pub const PI: Real = std::f64::consts::PI;

#[cfg(test)]
mod tests {
    use super::items_per_task;

    /// Task sizes for `len` items on a pool of `threads`: (items per task, tasks).
    fn split(threads: usize, len: usize) -> (usize, usize) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool");
        let size = pool.install(|| items_per_task(len, 4096, 1024));
        (size, len.div_ceil(size))
    }

    #[test]
    fn tasks_are_even_and_a_multiple_of_the_threads() {
        assert_eq!(
            items_per_task(1474, 4096, 1024),
            1474,
            "one task below the threshold"
        );
        // The base drum's 6832 particles: seven tasks of 1024 would leave one thread 688 items
        // short; eight of 854 give each of two threads the same.
        assert_eq!(split(2, 6832), (854, 8));
        assert_eq!(split(1, 6832), (6832, 1), "one task on one thread");
        assert_eq!(split(3, 6832), (760, 9));
        for threads in 2..=4 {
            for len in [4096, 5000, 8192, 22_061, 184_608] {
                let (size, tasks) = split(threads, len);
                assert!(size <= 1024, "{len} items: tasks of {size}");
                assert_eq!(
                    tasks % threads,
                    0,
                    "{len} items on {threads} threads: {tasks} tasks"
                );
                assert!(
                    size * tasks - len < tasks,
                    "{len} items: tasks within one item"
                );
            }
        }
    }
}
